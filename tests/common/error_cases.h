#pragma once
// Inputs that must be rejected: a check that a load failed with a message naming what is wrong, and a named case
// type for the table-driven tests of parsers (TEST_P over a list of bad inputs).
#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

#include "src/core/status.h"

namespace bn::testing {

// `s` is an error whose message holds every one of `needles`; each missing one is a failure of its own.
inline void ExpectErrorHas(const Status& s, const std::vector<std::string>& needles) {
  ASSERT_FALSE(s.ok()) << "expected an error naming '" << (needles.empty() ? "" : needles[0]) << "'";
  for (const std::string& needle : needles) {
    EXPECT_NE(s.message().find(needle), std::string::npos) << "no '" << needle << "' in: " << s.message();
  }
}

template <class T>
void ExpectErrorHas(const Result<T>& r, const std::vector<std::string>& needles) {
  ExpectErrorHas(r.status(), needles);
}

// One bad input of a parser: the test's name, the text, and what its error message must say.
struct ErrorCase {
  std::string name;
  std::string input;
  std::vector<std::string> message_has;
};

// Prints only the name, so a failing case shows which one it is rather than gtest's byte dump.
inline void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

// The name of a TEST_P instance: the case's own (INSTANTIATE_TEST_SUITE_P's last argument).
inline std::string ErrorCaseName(const ::testing::TestParamInfo<ErrorCase>& info) { return info.param.name; }

}  // namespace bn::testing
