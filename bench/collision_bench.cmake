# imapsim_bench_collision: CollisionChecker update + pairs + offroad (agent-steps/s) on a
# synthetic road grid and a WOMD scene, and the Box2D range sensor (collision_bench.cc).
add_executable(imapsim_bench_collision ${CMAKE_CURRENT_LIST_DIR}/collision_bench.cc)
target_link_libraries(imapsim_bench_collision PRIVATE
  imapsim_collision imapsim_range_sensor imapsim_io benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_collision)
