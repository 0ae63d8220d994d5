// Deterministic mutation fuzzing of the WOMD JSON loader: thousands of damaged variants of a
// small valid scene must each give a sound Scenario or an imapsim::Error, never another
// exception or a crash (run it under -DIMAPSIM_SANITIZE=ON too). The open-ended libFuzzer
// version of the same check is json_loader_fuzz.cc.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <string>

#include "tests/env/io/loader_fuzz_check.h"
#include "tests/env/io/text_mutation.h"
#include "tests/env/io/womd_test_scene.h"

namespace imapsim {
namespace {

// Tokens that stress numbers, types, structure and string decoding.
constexpr std::array<std::string_view, 24> kInsertions = {
    "NaN", "Infinity", "-Infinity", "1e400", "-1e999", "1e308", "3.7", "-0", "1e-400",
    "99999999999999999999", "\"str\"", "null", "true", "[", "]", "{", "}", ",", ":", "\"",
    "\\ud800", "\xff", "\xc3\xa9", "{\"x\":1}"};

// The first ten tokens are the numbers written over digits.
const testing::MutationTokens kTokens{kInsertions, std::span(kInsertions).first(10), 16, 32};

TEST(JsonLoaderMutation, EveryOutcomeIsAScenarioOrAnError) {
  const std::array<std::string, 3> bases = {testing::small_womd_scene(11).dump(),
                                            testing::small_womd_scene(12).dump(1),
                                            testing::small_womd_scene(11).dump(-1, ' ', true)};
  for (const auto& base : bases) ASSERT_EQ(testing::check_loader_on(base), "");
  constexpr int kMutations = 3000;
  const auto run = testing::run_mutations(bases, 20261213, kMutations, kTokens, testing::check_loader_on, [](const std::string& text) {
    try {
      parse_womd_json(text, "fuzz.json");
      return true;
    } catch (const Error&) {
      return false;
    }
  });
  ASSERT_EQ(run.problem, "") << "mutation " << run.index << ", input:\n" << run.input.substr(0, 2000);
  // Some mutations (inside invalid samples, in unknown numbers) keep the scene loadable; most not.
  EXPECT_GT(run.accepted, 0);
  EXPECT_LT(run.accepted, kMutations);
}

}  // namespace
}  // namespace imapsim
