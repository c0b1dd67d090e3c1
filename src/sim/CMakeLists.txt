# The engine: knows nothing of files, scenes or pictures.
add_library(panflow_sim
  kinematics.cpp
  collisions.cpp
  boundary.cpp
  cell_grid.cpp
  engine.cpp
  initial.cpp
)
target_link_libraries(panflow_sim PUBLIC panflow_core)
