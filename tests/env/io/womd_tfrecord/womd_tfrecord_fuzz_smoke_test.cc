// Bounded, deterministic stand-in for the fuzz target in CI: seeded mutations (bit flips, byte
// overwrites, truncations, insertions) of a framed hand-built Scenario.
#include <gtest/gtest.h>

#include <random>

#include "tests/env/io/womd_tfrecord/tfrecord_test_util.h"
#include "tests/env/io/womd_tfrecord/womd_tfrecord_fuzz_body.h"

namespace imapsim {
namespace {

TEST(WomdTfRecordFuzzSmoke, MutatedRecordsNeverCrash) {
  const std::string proto = testing::serialize(testing::tiny_scenario_proto());
  const std::string seed = frame_tfrecord(proto) + frame_tfrecord(proto);
  std::mt19937_64 rng(20261213);
  int runs = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    // Mutate the framed file half the time, the bare proto otherwise (CRCs would reject most
    // mutations of the framed one before the parser sees them).
    std::string m = (iter % 2) ? seed : proto;
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !m.empty(); ++e) {
      const std::size_t pos = rng() % m.size();
      switch (rng() % 4) {
        case 0: m[pos] = static_cast<char>(m[pos] ^ (1 << (rng() % 8))); break;
        case 1: m[pos] = static_cast<char>(rng()); break;
        case 2: m.resize(pos); break;
        default: m.insert(pos, 1, static_cast<char>(rng())); break;
      }
    }
    testing::fuzz_womd_tfrecord_one(reinterpret_cast<const std::uint8_t*>(m.data()), m.size());
    ++runs;
  }
  EXPECT_EQ(runs, 3000);
}

}  // namespace
}  // namespace imapsim
