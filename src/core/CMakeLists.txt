add_library(panflow_core INTERFACE)
target_include_directories(panflow_core INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(panflow_core INTERFACE Eigen3::Eigen)

# panflow's version (`git describe` at build time) for --version and the
# provenance every output carries.
set(version_cpp ${CMAKE_CURRENT_BINARY_DIR}/version.cpp)
add_custom_target(panflow_version_file
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${version_cpp}
          -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
  BYPRODUCTS ${version_cpp}
  COMMENT "panflow version from git describe")
add_library(panflow_version STATIC ${version_cpp})
add_dependencies(panflow_version panflow_version_file)
target_link_libraries(panflow_version PUBLIC panflow_core)
