# imapsim_bench_native: reading speed (MB/s) of the WOMD TFRecord and Lyft zarr readers.
add_executable(imapsim_bench_native ${CMAKE_CURRENT_LIST_DIR}/native_readers_bench.cc)
target_link_libraries(imapsim_bench_native PRIVATE imapsim_womd_tfrecord imapsim_lyft_zarr benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_native)
