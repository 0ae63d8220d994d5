# imapsim_bench_env: engine step throughput (core step and Env::step with observations).
add_executable(imapsim_bench_env ${CMAKE_CURRENT_LIST_DIR}/env_step_bench.cc)
target_link_libraries(imapsim_bench_env PRIVATE imapsim_env benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_env)
