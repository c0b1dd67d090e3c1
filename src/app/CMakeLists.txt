# Everything but main() in one object library, so that tests can drive a run
# in-process (tests/app); the executable is main() and these objects (an
# object library keeps the commands' self-registering objects, which a static
# library would drop).
add_library(panflow_app OBJECT command.cpp cli_options.cpp
  cmd_simulate.cpp cmd_run.cpp cmd_render.cpp cmd_export.cpp cmd_figure.cpp cmd_sweep.cpp
  cmd_chart.cpp cmd_stability.cpp cmd_sweep_point.cpp cmd_report.cpp
  simulate.cpp sinks.cpp movie.cpp render_snapshots.cpp figure_cmd.cpp
  export_cmd.cpp figure_files.cpp sweep.cpp sweep_outputs.cpp thumbnail.cpp method.cpp job_pool.cpp chart.cpp chart_settings.cpp stability.cpp fidelity.cpp interrupt.cpp run_budget.cpp
  report.cpp report_page.cpp strobe_clip.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/chart_data.cpp)
target_sources(panflow_app PRIVATE wall_watchdog.cpp saved_frames.cpp)
# The built-in chart (run.fidelity): scenes/default.chart.csv, embedded.
set(chart_csv ${PROJECT_SOURCE_DIR}/scenes/default.chart.csv)
file(READ ${chart_csv} PANFLOW_CHART_CSV)
configure_file(chart_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/chart_data.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${chart_csv})
target_link_libraries(panflow_app PUBLIC panflow_sim panflow_dem panflow_analysis panflow_io panflow_figures panflow_render CLI11::CLI11)
target_include_directories(panflow_app INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(panflow main.cpp)
target_link_libraries(panflow PRIVATE panflow_app)
# MPI sweeps (`mpirun -n K panflow sweep ...`) when OpenMPI (or another MPI)
# is installed; without it panflow sweeps on local worker processes only.
if(PANFLOW_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(PANFLOW_MPI AND MPI_CXX_FOUND)
  target_link_libraries(panflow_app PUBLIC MPI::MPI_CXX)
  target_compile_definitions(panflow_app PRIVATE PANFLOW_MPI)
  message(STATUS "panflow: MPI sweeps enabled (${MPI_CXX_LIBRARY_VERSION_STRING})")
else()
  message(STATUS "panflow: MPI not found; sweeps run on local processes only")
endif()
