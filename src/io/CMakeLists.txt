add_library(panflow_io
  scene.cpp
  snapshot.cpp
  atomic_file.cpp
  csv.cpp
  png.cpp
  video.cpp
  sweep_io.cpp
  trajectory.cpp
  provenance.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp
)
# The built-in default scene (io::defaultScene): scenes/default.toml, embedded.
set(default_scene ${PROJECT_SOURCE_DIR}/scenes/default.toml)
file(READ ${default_scene} PANFLOW_DEFAULT_SCENE)
configure_file(default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${default_scene})
target_include_directories(panflow_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
target_link_libraries(panflow_io PUBLIC panflow_sim panflow_analysis panflow_dem panflow_version
  PRIVATE tomlplusplus::tomlplusplus PNG::PNG ZLIB::ZLIB PkgConfig::FFMPEG)
