add_library(panflow_core INTERFACE)
target_include_directories(panflow_core INTERFACE ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(panflow_core INTERFACE Eigen3::Eigen)
