# imapsim_bench_render: frames/s of the OSMesa renderer and of render + H.264 (render_bench.cc).
add_executable(imapsim_bench_render ${CMAKE_CURRENT_LIST_DIR}/render_bench.cc)
target_link_libraries(imapsim_bench_render PRIVATE imapsim_render imapsim_io benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_render)
