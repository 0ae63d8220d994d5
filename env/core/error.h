#pragma once
// Error reporting for imapsim.
//
// User input (files, configs, actions) that is wrong raises imapsim::Error with a message that
// names the file, field, agent and value. Broken programming contracts raise ContractError via
// IMAPSIM_CHECK, which is always on (also in Release) because a silent wrong episode is worse
// than a stop.
#include <sstream>
#include <stdexcept>
#include <string>

namespace imapsim {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ContractError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void fail_check(const char* condition, const char* file, int line, const std::string& message);

// Concatenates any streamable values; used by the macros below.
template <typename... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

}  // namespace imapsim

// Always-on contract check: IMAPSIM_CHECK(n > 0, "n was ", n).
#define IMAPSIM_CHECK(condition, ...)                                                      \
  do {                                                                                     \
    if (!(condition))                                                                      \
      ::imapsim::detail::fail_check(#condition, __FILE__, __LINE__,                        \
                                    ::imapsim::detail::concat("" __VA_OPT__(, ) __VA_ARGS__)); \
  } while (false)

// Throws imapsim::Error built from the streamed parts: IMAPSIM_FAIL(path, ": field 'x' missing").
#define IMAPSIM_FAIL(...) throw ::imapsim::Error(::imapsim::detail::concat(__VA_ARGS__))
