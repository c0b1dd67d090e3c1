add_library(panflow_io
  scene.cpp
  snapshot.cpp
  atomic_file.cpp
  csv.cpp
)
target_link_libraries(panflow_io PUBLIC panflow_sim PRIVATE tomlplusplus::tomlplusplus)
