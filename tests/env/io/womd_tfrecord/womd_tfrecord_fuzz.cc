// libFuzzer target over the TFRecord framing and the Scenario proto parse
// (cmake -DIMAPSIM_FUZZ=ON with clang; run: womd_tfrecord_fuzz -max_total_time=60 CORPUS).
#include "tests/env/io/womd_tfrecord/womd_tfrecord_fuzz_body.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  imapsim::testing::fuzz_womd_tfrecord_one(data, size);
  return 0;
}
