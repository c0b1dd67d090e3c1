# Engine benchmarks: plain C++ with std::chrono, prints Markdown tables.
# Run: panflow_bench [--quick] [--case a|b|c]... (see docs/benchmarks.md)
add_executable(panflow_bench bench.cpp)
target_link_libraries(panflow_bench PRIVATE panflow_sim)
# Only to read the commit from .git (no git process is started).
target_compile_definitions(panflow_bench PRIVATE PANFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Rendering and encoding: panflow_bench_render [--frames K]
add_executable(panflow_bench_render bench_render.cpp)
target_link_libraries(panflow_bench_render PRIVATE panflow_figures panflow_render panflow_io)

# One rendering case for callgrind and exact pixel comparison (see the file comment)
add_executable(panflow_profile_frame profile_frame.cpp)
target_link_libraries(panflow_profile_frame PRIVATE panflow_render panflow_io panflow_analysis)

# Luma PSNR of two videos, for comparing encoder settings
add_executable(panflow_video_psnr video_psnr.cpp)
target_link_libraries(panflow_video_psnr PRIVATE panflow_io)

# Encoder settings against CPU time per frame (with panflow_video_psnr for quality)
add_executable(panflow_video_encode video_encode.cpp)
target_link_libraries(panflow_video_encode PRIVATE panflow_io)
