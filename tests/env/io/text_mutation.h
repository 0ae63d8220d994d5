#pragma once
// Seeded text mutations for the readers' bounded fuzz tests (json_loader_mutation_test.cc,
// commonroad/commonroad_fuzz_smoke_test.cc): one to three edits among byte overwrites,
// truncations, token insertions, deletions, a digit replaced by a hostile number, and a
// duplicated span. Each reader brings the tokens that stress its syntax.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <random>
#include <span>
#include <string>
#include <string_view>

namespace imapsim::testing {

struct MutationTokens {
  std::span<const std::string_view> insertions;  // inserted anywhere
  std::span<const std::string_view> numbers;     // written over a digit
  std::size_t max_erase = 16;                    // longest deletion
  std::size_t max_span = 32;                     // longest duplicated span
};

inline std::string mutate_text(std::string text, std::mt19937_64& rng, const MutationTokens& tokens) {
  auto pick = [&](std::size_t n) { return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng); };
  const int edits = 1 + static_cast<int>(pick(3));
  for (int e = 0; e < edits && !text.empty(); ++e) {
    const std::size_t at = pick(text.size());
    switch (pick(6)) {
      case 0: text[at] = static_cast<char>(pick(256)); break;  // byte overwrite
      case 1: text.resize(at); break;                           // truncation
      case 2: text.insert(at, tokens.insertions[pick(tokens.insertions.size())]); break;
      case 3: text.erase(at, 1 + pick(tokens.max_erase)); break;
      case 4: {
        const std::size_t digit = text.find_first_of("0123456789", at);
        if (digit != std::string::npos) text.replace(digit, 1, tokens.numbers[pick(tokens.numbers.size())]);
        break;
      }
      default: {  // two draws in a fixed order (argument evaluation order is unspecified)
        const std::size_t len = 1 + pick(tokens.max_span);
        text.insert(pick(text.size()), text.substr(at, len));
      }
    }
  }
  return text;
}

// What `count` seeded mutations of `bases` (taken in turn) gave: how many the reader accepted,
// and the first mutation that broke the property (index -1 when none did).
struct MutationRun {
  int accepted = 0;
  int index = -1;
  std::string problem, input;
};

// `check(text)` returns "" when the property holds (an exception escaping it is a problem too);
// `accepts(text)` is true when the reader loads the text. Stops at the first problem.
template <typename Check, typename Accepts>
MutationRun run_mutations(std::span<const std::string> bases, std::uint64_t seed, int count,
                          const MutationTokens& tokens, Check&& check, Accepts&& accepts) {
  std::mt19937_64 rng(seed);
  MutationRun run;
  for (int i = 0; i < count; ++i) {
    std::string text = mutate_text(bases[static_cast<std::size_t>(i) % bases.size()], rng, tokens);
    std::string problem;
    try {
      problem = check(text);
    } catch (const std::exception& e) {
      problem = std::string("unexpected exception: ") + e.what();
    } catch (...) {
      problem = "unexpected non-std exception";
    }
    if (!problem.empty()) return {run.accepted, i, problem, text};
    run.accepted += accepts(text) ? 1 : 0;
  }
  return run;
}

}  // namespace imapsim::testing
