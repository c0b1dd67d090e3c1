add_library(panflow_analysis
  measures.cpp
  fields.cpp
  contours.cpp
  regime.cpp
  outcomes.cpp
  colour_maps.cpp
)
target_link_libraries(panflow_analysis PUBLIC panflow_sim)
