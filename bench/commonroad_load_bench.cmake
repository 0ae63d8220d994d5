# imapsim_bench_commonroad: CommonRoad XML scene loading in MB/s (commonroad_load_bench.cc).
add_executable(imapsim_bench_commonroad ${CMAKE_CURRENT_LIST_DIR}/commonroad_load_bench.cc)
target_link_libraries(imapsim_bench_commonroad PRIVATE imapsim_io imapsim_commonroad benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_commonroad)
