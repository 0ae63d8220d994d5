// Deterministic mutation fuzzing of the WOMD JSON loader: thousands of damaged variants of a
// small valid scene must each give a sound Scenario or an imapsim::Error, never another
// exception or a crash (run it under -DIMAPSIM_SANITIZE=ON too). The open-ended libFuzzer
// version of the same check is json_loader_fuzz.cc.
#include <gtest/gtest.h>

#include <array>
#include <random>
#include <string>

#include "tests/env/io/loader_fuzz_check.h"
#include "tests/env/io/womd_test_scene.h"

namespace imapsim {
namespace {

// Tokens that stress numbers, types, structure and string decoding.
constexpr std::array<std::string_view, 24> kInsertions = {
    "NaN", "Infinity", "-Infinity", "1e400", "-1e999", "1e308", "3.7", "-0", "1e-400",
    "99999999999999999999", "\"str\"", "null", "true", "[", "]", "{", "}", ",", ":", "\"",
    "\\ud800", "\xff", "\xc3\xa9", "{\"x\":1}"};

std::string mutate(std::string text, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const int edits = 1 + static_cast<int>(pick(3));
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = pick(text.size());
    switch (pick(6)) {
      case 0: text[at] = static_cast<char>(pick(256)); break;           // byte flip
      case 1: text.resize(at); break;                                    // truncation
      case 2: text.insert(at, kInsertions[pick(kInsertions.size())]); break;
      case 3: text.erase(at, 1 + pick(16)); break;                       // deletion
      case 4: {                                                          // replace a number
        const std::size_t digit = text.find_first_of("0123456789", at);
        if (digit != std::string::npos) text.replace(digit, 1, kInsertions[pick(10)]);
        break;
      }
      default: {                                                         // duplicate a span
        const std::size_t len = 1 + pick(32);
        text.insert(pick(text.size()), text.substr(at, len));
      }
    }
  }
  return text;
}

TEST(JsonLoaderMutation, EveryOutcomeIsAScenarioOrAnError) {
  const std::array<std::string, 3> bases = {testing::small_womd_scene(11).dump(),
                                            testing::small_womd_scene(12).dump(1),
                                            testing::small_womd_scene(11).dump(-1, ' ', true)};
  for (const auto& base : bases) ASSERT_EQ(testing::check_loader_on(base), "");
  std::mt19937_64 rng(20261213);
  int accepted = 0;
  constexpr int kMutations = 3000;
  for (int i = 0; i < kMutations; ++i) {
    const std::string text = mutate(bases[static_cast<std::size_t>(i) % bases.size()], rng);
    std::string problem;
    try {
      problem = testing::check_loader_on(text);
    } catch (const std::exception& e) {
      problem = std::string("unexpected exception: ") + e.what();
    } catch (...) {
      problem = "unexpected non-std exception";
    }
    ASSERT_EQ(problem, "") << "mutation " << i << ", input:\n" << text.substr(0, 2000);
    try {
      parse_womd_json(text, "fuzz.json");
      ++accepted;
    } catch (const Error&) {
    }
  }
  // Some mutations (inside invalid samples, in unknown numbers) keep the scene loadable; most not.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, kMutations);
}

}  // namespace
}  // namespace imapsim
