# imapsim_bench_planner: time per plan of ILF-MPC and IBR-MPC at the paper's settings and at a
# reduced one, with the machine's sgemm GFLOP/s measured in the same binary (planner_bench.cc).
add_executable(imapsim_bench_planner ${CMAKE_CURRENT_LIST_DIR}/planner_bench.cc)
target_link_libraries(imapsim_bench_planner PRIVATE imapsim_planners benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_planner)
