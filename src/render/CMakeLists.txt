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
target_link_libraries(panflow_render PUBLIC panflow_sim panflow_analysis PRIVATE PkgConfig::OSMESA)
