add_executable(panflow main.cpp simulate.cpp sinks.cpp)
target_link_libraries(panflow PRIVATE panflow_sim panflow_analysis panflow_io CLI11::CLI11)
