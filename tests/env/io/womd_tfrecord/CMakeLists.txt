# imapsim_womd_proto is linked only so that tests can build tiny Scenario protos inline.
imapsim_test(womd_tfrecord_test
  SOURCES crc32c_test.cc tfrecord_reader_test.cc womd_tfrecord_test.cc
          womd_tfrecord_fuzz_smoke_test.cc
  DEPS imapsim_womd_tfrecord imapsim_womd_proto)

# Equivalence with the JSON loader.
imapsim_test(womd_tfrecord_equivalence_test
  SOURCES womd_tfrecord_equivalence_test.cc
  DEPS imapsim_womd_tfrecord imapsim_io)

if(IMAPSIM_FUZZ)
  add_executable(womd_tfrecord_fuzz womd_tfrecord_fuzz.cc)
  target_link_libraries(womd_tfrecord_fuzz PRIVATE imapsim_womd_tfrecord)
  target_compile_options(womd_tfrecord_fuzz PRIVATE -fsanitize=fuzzer)
  target_link_options(womd_tfrecord_fuzz PRIVATE -fsanitize=fuzzer)
  imapsim_target_defaults(womd_tfrecord_fuzz)
endif()
