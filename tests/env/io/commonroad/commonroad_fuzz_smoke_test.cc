// Bounded, deterministic stand-in for the fuzz target in CI: seeded mutations (byte flips,
// truncations, XML-significant insertions, deletions, duplicated spans) of the small test
// scene must each give a sound Scenario or an imapsim::Error naming the source, never another
// exception or a crash (run it under -DIMAPSIM_SANITIZE=ON too).
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "tests/env/io/commonroad/commonroad_fuzz_body.h"
#include "tests/env/io/commonroad/commonroad_test_doc.h"
#include "tests/env/io/text_mutation.h"

namespace imapsim {
namespace {

// Tokens that stress the XML syntax, the element structure and the numbers.
constexpr std::array<std::string_view, 26> kInsertions = {
    "<", ">", "</", "/>", "\"", "&amp;", "&#0;", "&bogus;", "<![CDATA[1]]>", "<!-- c -->",
    "<state>", "</state>", "<exact>7</exact>", "<point><x>1</x><y>2</y></point>", "<time>",
    "nan", "inf", "1e400", "-1e308", "99999999999999999999", "-", "+", "0x10", "\xff",
    "<!DOCTYPE x>", "<circle><radius>1</radius></circle>"};

// Tokens 15..23 are the numbers written over digits.
const testing::MutationTokens kTokens{kInsertions, std::span(kInsertions).subspan(15, 9), 24, 64};

TEST(CommonRoadFuzzSmoke, EveryOutcomeIsAScenarioOrAnError) {
  const std::array<std::string, 2> bases = {testing::commonroad_test_doc(12), testing::commonroad_test_doc(3)};
  for (const auto& base : bases) ASSERT_EQ(testing::check_commonroad_on(base), "");
  constexpr int kMutations = 3000;
  const auto run = testing::run_mutations(bases, 20261212, kMutations, kTokens, testing::check_commonroad_on, [](const std::string& text) {
    try {
      parse_commonroad_xml(text, "fuzz.xml");
      return true;
    } catch (const Error&) {
      return false;
    }
  });
  ASSERT_EQ(run.problem, "") << "mutation " << run.index << ", input:\n" << run.input.substr(0, 3000);
  // Some mutations (in skipped elements, in unused values) keep the scene loadable; most not.
  EXPECT_GT(run.accepted, 0);
  EXPECT_LT(run.accepted, kMutations);
  RecordProperty("accepted", run.accepted);
}

}  // namespace
}  // namespace imapsim
