#pragma once
// Asserting on imapsim::Error messages: the tests check that bad input is named, not just
// rejected.
#include <gtest/gtest.h>

#include <string>

#include "env/core/error.h"

namespace imapsim::testing {

// The message of the imapsim::Error that `fn` throws; records a test failure when it throws none.
template <typename Fn>
std::string error_of(Fn&& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no imapsim::Error was thrown";
  return {};
}

}  // namespace imapsim::testing

// EXPECT_HAS(message, "part"): the message contains the part (printed when it does not).
#define EXPECT_HAS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)
