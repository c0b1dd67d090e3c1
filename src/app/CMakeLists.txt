add_executable(panflow main.cpp simulate.cpp sinks.cpp movie.cpp render_snapshots.cpp figure_cmd.cpp)
target_link_libraries(panflow PRIVATE panflow_sim panflow_analysis panflow_io panflow_render CLI11::CLI11)
