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
)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libavutil libswscale)
target_link_libraries(panflow_io PUBLIC panflow_sim panflow_analysis panflow_dem panflow_version
  PRIVATE tomlplusplus::tomlplusplus PNG::PNG ZLIB::ZLIB PkgConfig::FFMPEG)
