#include "src/data/json_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "src/core/rng.h"

namespace bn {
namespace {

std::string Repr(double v) {
  std::string s;
  EXPECT_TRUE(AppendPythonFloat(&s, v));
  return s;
}

TEST(PythonFloat, MatchesPythonRepr) {
  // Expected strings are Python 3's repr() of the same doubles.
  EXPECT_EQ(Repr(0.0), "0.0");
  EXPECT_EQ(Repr(-0.0), "-0.0");
  EXPECT_EQ(Repr(0.25), "0.25");
  EXPECT_EQ(Repr(1e-05), "1e-05");
  EXPECT_EQ(Repr(0.0001), "0.0001");
  EXPECT_EQ(Repr(100000.0), "100000.0");
  EXPECT_EQ(Repr(1e16), "1e+16");
  EXPECT_EQ(Repr(1.5e16), "1.5e+16");
  EXPECT_EQ(Repr(123.456), "123.456");
  EXPECT_EQ(Repr(0.98217), "0.98217");
  EXPECT_EQ(Repr(4.29130), "4.2913");
  EXPECT_EQ(Repr(1e100), "1e+100");
  EXPECT_EQ(Repr(5e-324), "5e-324");
  EXPECT_EQ(Repr(1.7976931348623157e308), "1.7976931348623157e+308");
  EXPECT_EQ(Repr(9999999999999998.0), "9999999999999998.0");
  EXPECT_EQ(Repr(-7.3735), "-7.3735");
  EXPECT_EQ(Repr(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(Repr(1.0 / 3), "0.3333333333333333");
  EXPECT_EQ(Repr(2.5e-7), "2.5e-07");
  EXPECT_EQ(Repr(12345678901234567.0), "1.2345678901234568e+16");
  EXPECT_EQ(Repr(-1e-300), "-1e-300");
}

TEST(PythonFloat, RejectsNonFinite) {
  std::string s;
  EXPECT_FALSE(AppendPythonFloat(&s, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(AppendPythonFloat(&s, std::numeric_limits<double>::infinity()));
  EXPECT_TRUE(s.empty());
}

TEST(PythonFloat, RoundTripsRandomDoubles) {
  for (uint64_t i = 0; i < 20000; ++i) {
    CounterRng rng(12345, 0, i);
    // Random magnitudes over a wide exponent range, both signs.
    const double mantissa = rng.Uniform() * 2 - 1;
    const double v = mantissa * std::pow(10.0, static_cast<int>(rng.Uniform() * 60) - 30);
    const std::string s = Repr(v);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), v) << s;
    EXPECT_TRUE(s.find('.') != std::string::npos || s.find('e') != std::string::npos) << s;
  }
}

TEST(PythonFloat, RoundTripsRandomBitPatterns) {
  CounterRng rng(777, 1, 0);
  int tested = 0;
  while (tested < 20000) {
    const uint64_t bits = rng.NextU64();
    double v;
    std::memcpy(&v, &bits, sizeof(v));
    if (!std::isfinite(v)) continue;
    ++tested;
    const std::string s = Repr(v);
    const double back = std::strtod(s.c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&back, &v, sizeof(v)), 0) << s;
  }
}

TEST(JsonString, EscapesLikePythonEnsureAscii) {
  std::string s;
  ASSERT_TRUE(AppendJsonString(&s, "a\"b\\c\n\t\x01\x7f"));
  EXPECT_EQ(s, R"("a\"b\\c\n\t\u0001\u007f")");
  s.clear();
  ASSERT_TRUE(AppendJsonString(&s, "\xc3\xa9\xf0\x9f\x98\x80"));  // é and U+1F600
  EXPECT_EQ(s, R"("\u00e9\ud83d\ude00")");
}

TEST(JsonString, RejectsInvalidUtf8) {
  std::string s;
  EXPECT_FALSE(AppendJsonString(&s, "\xc3"));
  EXPECT_FALSE(AppendJsonString(&s, "\xff"));
  EXPECT_FALSE(AppendJsonString(&s, "\xed\xa0\x80"));  // a UTF-16 surrogate encoded in UTF-8
}

TEST(JsonWriter, UsesPythonSeparators) {
  JsonWriter w;
  w.BeginObject();
  w.Key("a");
  w.BeginArray();
  w.Int(1);
  w.Double(2.5);
  w.Null();
  w.Bool(true);
  w.EndArray();
  w.Key("b");
  w.BeginObject();
  w.EndObject();
  w.Key("c");
  w.Raw("[0, 1]");
  w.EndObject();
  ASSERT_TRUE(w.status().ok());
  // json.dumps({"a": [1, 2.5, None, True], "b": {}, "c": [0, 1]})
  EXPECT_EQ(w.text(), R"({"a": [1, 2.5, null, true], "b": {}, "c": [0, 1]})");
}

TEST(JsonWriter, NonFiniteNumberNamesTheKeyPath) {
  JsonWriter w;
  w.BeginObject();
  w.Key("info");
  w.BeginObject();
  w.Key("geodesic_distance");
  w.Double(std::numeric_limits<double>::infinity());
  w.EndObject();
  w.EndObject();
  ASSERT_FALSE(w.status().ok());
  EXPECT_NE(w.status().message().find("info.geodesic_distance"), std::string::npos) << w.status().message();
}

}  // namespace
}  // namespace bn
