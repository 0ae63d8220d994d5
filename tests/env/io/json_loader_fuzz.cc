// libFuzzer target for the WOMD JSON loader (built only with -DIMAPSIM_FUZZ=ON and clang):
//   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DIMAPSIM_FUZZ=ON -DIMAPSIM_SANITIZE=ON \
//       -DIMAPSIM_BUILD_BENCH=OFF
//   cmake --build build-fuzz --target json_loader_fuzz -j2
//   mkdir -p /tmp/json-corpus && cp tests/env/io/fuzz_corpus/* /tmp/json-corpus/
//   build-fuzz/tests/env/io/json_loader_fuzz -max_total_time=60 -max_len=8192 /tmp/json-corpus
// Property (loader_fuzz_check.h): a sound Scenario or an imapsim::Error, agreeing with
// nlohmann-json on JSON validity; anything else aborts and libFuzzer saves the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "tests/env/io/loader_fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string problem =
      imapsim::testing::check_loader_on(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!problem.empty()) {
    std::fprintf(stderr, "json_loader_fuzz: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
