# Tests of env/io (the WOMD JSON loader, the scene folders of training and evaluation). The
# womd_tfrecord/, lyft_zarr/ and commonroad/ sub-folders are added by tests/CMakeLists.txt itself.
imapsim_test(env_io_test
  SOURCES scenario_loader_test.cc scenario_dir_test.cc scenario_summary_test.cc json_loader_mutation_test.cc
  DEPS imapsim_io nlohmann_json::nlohmann_json ZLIB::ZLIB)

# Real data: all 234 WOMD scenes of shared/data.
imapsim_test(env_io_womd_data_test
  SOURCES womd_data_test.cc
  DEPS imapsim_io nlohmann_json::nlohmann_json)

if(IMAPSIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "IMAPSIM_FUZZ needs clang (CXX=clang++)")
  endif()
  add_executable(json_loader_fuzz json_loader_fuzz.cc)
  target_link_libraries(json_loader_fuzz PRIVATE imapsim_io nlohmann_json::nlohmann_json)
  target_compile_options(json_loader_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(json_loader_fuzz PRIVATE -fsanitize=fuzzer)
  imapsim_target_defaults(json_loader_fuzz)
endif()
