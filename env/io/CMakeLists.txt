# Scene loaders. Third-party parsers/decoders stay inside their .cc files (zlib in gzip.cc).
imapsim_library(imapsim_io
  SOURCES scenario_loader.cc scenario_dir.cc scenario_summary.cc womd_json.cc json_reader.cc gzip.cc
  PUBLIC_DEPS imapsim_env_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json ZLIB::ZLIB imapsim_womd_tfrecord imapsim_lyft_zarr
               imapsim_commonroad)
if(IMAPSIM_FUZZ)
  # Coverage feedback for libFuzzer (tests/env/io/json_loader_fuzz.cc) inside the loader itself.
  target_compile_options(imapsim_io PRIVATE -fsanitize=fuzzer-no-link)
endif()
