#pragma once
// Inputs that must be rejected: a check that a load failed with a message naming what is wrong, and named case
// types for table-driven tests (TEST_P over a list of bad inputs, each instance named after its case).
#include <gtest/gtest.h>

#include <functional>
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

// The same, and its code is `code` unless that is kOk (a case that checks no code).
inline void ExpectErrorHas(const Status& s, StatusCode code, const std::vector<std::string>& needles) {
  ExpectErrorHas(s, needles);
  if (code != StatusCode::kOk) {
    EXPECT_EQ(s.code(), code) << s.ToString();
  }
}

template <class T>
void ExpectErrorHas(const Result<T>& r, const std::vector<std::string>& needles) {
  ExpectErrorHas(r.status(), needles);
}

template <class T>
void ExpectErrorHas(const Result<T>& r, StatusCode code, const std::vector<std::string>& needles) {
  ExpectErrorHas(r.status(), code, needles);
}

// One bad input of a parser: the test's name, the text, what its error message must say, and the status code
// where the case checks one.
struct ErrorCase {
  std::string name;
  std::string input;
  std::vector<std::string> message_has;
  StatusCode code = StatusCode::kOk;  // kOk: not checked
};

// One bad value of a T: the test's name, how it spoils a valid T, and what the error must name.
template <class T>
struct SpoiledCase {
  std::string name;
  std::function<void(T&)> spoil;
  std::string what;
};

// Both print only the name, so a failing case shows which one it is rather than gtest's byte dump.
inline void PrintTo(const ErrorCase& c, std::ostream* os) { *os << c.name; }

template <class T>
void PrintTo(const SpoiledCase<T>& c, std::ostream* os) {
  *os << c.name;
}

// The name of a TEST_P instance: its case's own (INSTANTIATE_TEST_SUITE_P's last argument), for any case type
// with a `name`.
template <class Case>
std::string CaseName(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

}  // namespace bn::testing
