# Time-stepped soft-sphere DEM, the second simulation method. Shares only the
# parameters, pan kinematics, cell grid and frames of panflow_sim; no render,
# io or GL.
add_library(panflow_dem
  contact.cpp
  engine.cpp
)
target_link_libraries(panflow_dem PUBLIC panflow_sim)
