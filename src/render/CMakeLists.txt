# The renderer: frames in, images out. Sees frames and the pan's kinematics
# (M1), never the engine. GLSL sources in shaders/ are embedded at build time.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# shaders/*.glsl -> a generated C++ source with one string per file.
file(GLOB shader_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.glsl)
set(shader_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${shader_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${shader_cpp} -DFILES="${shader_files}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding shaders")

add_library(panflow_render
  context.cpp
  renderer.cpp
  colour.cpp
  ${shader_cpp}
)
# libOSMesa is opened with dlopen by the first GL context (context.cpp), not
# linked: its headers only, and its soname (libOSMesa.so.N) from the file.
target_include_directories(panflow_render PRIVATE ${OSMESA_INCLUDE_DIRS})
find_library(OSMESA_LIBRARY_FILE NAMES OSMesa HINTS ${OSMESA_LIBRARY_DIRS} REQUIRED)
get_filename_component(osmesa_real ${OSMESA_LIBRARY_FILE} REALPATH)
get_filename_component(osmesa_file ${osmesa_real} NAME)
string(REGEX REPLACE "^(lib[^.]+\\.so\\.[0-9]+).*$" "\\1" osmesa_soname ${osmesa_file})
if(NOT osmesa_soname MATCHES "\\.so\\.[0-9]+$")
  set(osmesa_soname libOSMesa.so)
endif()
target_compile_definitions(panflow_render PRIVATE PANFLOW_OSMESA_SONAME="${osmesa_soname}")
target_link_libraries(panflow_render PUBLIC panflow_sim panflow_analysis PRIVATE ${CMAKE_DL_LIBS})
