# native_readers_bench: reading speed (MB/s) of the WOMD TFRecord and Lyft zarr readers.
add_executable(native_readers_bench native_readers_bench.cc)
target_link_libraries(native_readers_bench PRIVATE imapsim_womd_tfrecord imapsim_lyft_zarr benchmark::benchmark)
target_compile_definitions(native_readers_bench PRIVATE IMAPSIM_SOURCE_DIR_DEFAULT="${PROJECT_SOURCE_DIR}")
imapsim_target_defaults(native_readers_bench)
