# Google Benchmark targets (the top level adds this folder only with IMAPSIM_BUILD_BENCH=ON).

# Every benchmark finds real data relative to the source tree (bench/bench_data.h).
add_compile_definitions(IMAPSIM_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")

# imapsim_bench_load: scene loading in MB/s of JSON text (scene_load_bench.cc).
add_executable(imapsim_bench_load scene_load_bench.cc)
target_link_libraries(imapsim_bench_load PRIVATE imapsim_io benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_load)

# Other benchmarks: each owner adds bench/<name>.cmake next to its .cc (for example
# bench/env_step_bench.cmake with its add_executable/target_link_libraries); every such fragment
# is included here, so no one needs to edit this file.
file(GLOB _imapsim_bench_fragments CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(fragment IN LISTS _imapsim_bench_fragments)
  include(${fragment})
endforeach()
