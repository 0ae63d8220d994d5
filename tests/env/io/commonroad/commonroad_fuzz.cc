// libFuzzer target for the CommonRoad reader (built only with -DIMAPSIM_FUZZ=ON and clang):
//   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DIMAPSIM_FUZZ=ON -DIMAPSIM_SANITIZE=ON \
//       -DIMAPSIM_BUILD_BENCH=OFF
//   cmake --build build-fuzz --target commonroad_fuzz -j2
//   mkdir -p /tmp/cr-corpus && zcat ../shared/data/commonroad/ngsim/US101/*10_1_T-1.xml.gz > /tmp/cr-corpus/us101.xml
//   build-fuzz/tests/env/io/commonroad/commonroad_fuzz -max_total_time=60 -max_len=65536 /tmp/cr-corpus
// Property (commonroad_fuzz_body.h): a sound Scenario or an imapsim::Error naming the source;
// anything else aborts and libFuzzer saves the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "tests/env/io/commonroad/commonroad_fuzz_body.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string problem =
      imapsim::testing::check_commonroad_on(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!problem.empty()) {
    std::fprintf(stderr, "commonroad_fuzz: %s\n", problem.c_str());
    std::abort();
  }
  return 0;
}
