// KeyTable: types and defaults come from the struct, Read fills every member (nested, included, shared keys),
// and bad declarations are recorded instead of failing silently.
#include "src/core/config_keys.h"

#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

namespace bn {
namespace {

enum class Mode { kA, kB };

struct Inner {
  double r_m = 1.5;
  struct Deep {
    int n = 4;
  } deep;
};

struct Settings {
  int count = 3;
  uint64_t seed = 7;
  float ratio = 0.2f;
  double length_m = 1.25;
  bool on = true;
  std::string name = "x";
  std::vector<std::string> tags = {"p", "q"};
  std::vector<double> weights = {0.5};
  Mode mode = Mode::kB;
  bool tolerant = false;
  std::string detail;  // "" stands for "none"
  Inner inner;
  double copy_of_length_m = 0;
};

const KeyTable<Inner>& InnerKeys() {
  static const KeyTable<Inner> keys = KeyTable<Inner>("Inner")
                                          .Number("t.inner.r_m", &Inner::r_m, ConfigRange::Positive(), "radius")
                                          .Number("t.inner.n", Nested(&Inner::deep, &Inner::Deep::n),
                                                  ConfigRange::Closed(0, 10), "count inside")
                                          .Require([](const ConfigValues&) { return std::string(); });
  return keys;
}

KeyTable<Settings> SettingsKeys() {
  return KeyTable<Settings>("Settings")
      .Number("t.count", &Settings::count, ConfigRange::Closed(0, 100), "a count")
      .Number("t.seed", &Settings::seed, ConfigRange::Closed(0, 1e15), "a seed")
      .Number("t.ratio", &Settings::ratio, ConfigRange::Closed(0, 1), "a float")
      .Number("t.length_m", &Settings::length_m, ConfigRange::Any(), "a double")
      .Flag("t.on", &Settings::on, "a flag")
      .Text("t.name", &Settings::name, "a string")
      .TextList("t.tags", &Settings::tags, "strings")
      .NumberList("t.weights", &Settings::weights, ConfigRange::Closed(0, 1), "numbers")
      .Choice("t.mode", &Settings::mode, {{"a", Mode::kA}, {"b", Mode::kB}}, "an enum")
      .Choice("t.parse", &Settings::tolerant, {{"strict", false}, {"tolerant", true}}, "a bool by name")
      .Choice("t.detail", &Settings::detail, {{"none", ""}, {"low", "low"}}, "a string by name")
      .Include(&Settings::inner, InnerKeys())
      .Also("t.other_length_m", &Settings::copy_of_length_m);
}

// Values by key, as a loaded config holds them.
class Values : public ConfigValues {
 public:
  std::map<std::string, ConfigValue> values;
  const ConfigValue* Find(const std::string& path) const override {
    auto it = values.find(path);
    return it == values.end() ? nullptr : &it->second;
  }
  std::string Origin(const std::string&) const override { return "test"; }
  std::string ValueText(const std::string& path) const override { return ConfigValueText(*Find(path)); }
};

const KeyTable<Settings>::Entry* EntryOf(const KeyTable<Settings>& t, const std::string& path) {
  for (const auto& e : t.entries()) {
    if (e.key.path == path) return &e;
  }
  return nullptr;
}

TEST(KeyTable, TypesAndDefaultsComeFromTheStruct) {
  const KeyTable<Settings> t = SettingsKeys();
  ASSERT_EQ(t.error(), "");
  auto def = [&](const std::string& path) { return EntryOf(t, path)->key.default_value; };
  auto type = [&](const std::string& path) { return EntryOf(t, path)->key.type; };
  EXPECT_EQ(def("t.count"), ConfigValue(int64_t{3}));
  EXPECT_EQ(type("t.count"), ConfigType::kInt);
  EXPECT_EQ(def("t.seed"), ConfigValue(int64_t{7}));
  // A float member's default is the decimal it was written as, not the float's exact binary value.
  EXPECT_EQ(def("t.ratio"), ConfigValue(0.2));
  EXPECT_EQ(type("t.ratio"), ConfigType::kDouble);
  EXPECT_EQ(def("t.length_m"), ConfigValue(1.25));
  EXPECT_EQ(def("t.on"), ConfigValue(true));
  EXPECT_EQ(def("t.name"), ConfigValue(std::string("x")));
  EXPECT_EQ(def("t.tags"), ConfigValue(std::vector<std::string>{"p", "q"}));
  EXPECT_EQ(def("t.weights"), ConfigValue(std::vector<double>{0.5}));
  EXPECT_EQ(def("t.mode"), ConfigValue(std::string("b")));
  EXPECT_EQ(EntryOf(t, "t.mode")->key.allowed, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(def("t.parse"), ConfigValue(std::string("strict")));
  EXPECT_EQ(def("t.detail"), ConfigValue(std::string("none")));
  EXPECT_EQ(def("t.inner.n"), ConfigValue(int64_t{4}));
  EXPECT_EQ(EntryOf(t, "t.inner.r_m")->key.owner, "Inner");
  EXPECT_EQ(EntryOf(t, "t.count")->key.owner, "Settings");
  EXPECT_FALSE(EntryOf(t, "t.other_length_m")->declares);
  EXPECT_TRUE(EntryOf(t, "t.count")->declares);
  ASSERT_EQ(t.rules().size(), 1u);
  EXPECT_EQ(t.rules()[0].owner, "Inner");
}

TEST(KeyTable, ReadFillsEveryMember) {
  const KeyTable<Settings> t = SettingsKeys();
  Values v;
  v.values = {{"t.count", int64_t{9}},
              {"t.seed", int64_t{123456789012}},
              {"t.ratio", 0.75},
              {"t.length_m", 2.5},
              {"t.on", false},
              {"t.name", std::string("y")},
              {"t.tags", std::vector<std::string>{"r"}},
              {"t.weights", std::vector<double>{0.1, 0.9}},
              {"t.mode", std::string("a")},
              {"t.parse", std::string("tolerant")},
              {"t.detail", std::string("low")},
              {"t.inner.r_m", 0.5},
              {"t.inner.n", int64_t{8}},
              {"t.other_length_m", 6.0}};
  Settings s;
  t.Read(v, &s);
  EXPECT_EQ(s.count, 9);
  EXPECT_EQ(s.seed, 123456789012u);
  EXPECT_EQ(s.ratio, 0.75f);
  EXPECT_EQ(s.length_m, 2.5);
  EXPECT_FALSE(s.on);
  EXPECT_EQ(s.name, "y");
  EXPECT_EQ(s.tags, std::vector<std::string>{"r"});
  EXPECT_EQ(s.weights, (std::vector<double>{0.1, 0.9}));
  EXPECT_EQ(s.mode, Mode::kA);
  EXPECT_TRUE(s.tolerant);
  EXPECT_EQ(s.detail, "low");
  EXPECT_EQ(s.inner.r_m, 0.5);
  EXPECT_EQ(s.inner.deep.n, 8);
  EXPECT_EQ(s.copy_of_length_m, 6.0);
  // And back: every entry gives the member's value as the config writes it.
  for (const auto& e : t.entries()) EXPECT_EQ(e.value(s), v.values.at(e.key.path)) << e.key.path;
  // An integer key read into a double member (a shared key of another type) converts.
  v.values["t.other_length_m"] = int64_t{3};
  t.Read(v, &s);
  EXPECT_EQ(s.copy_of_length_m, 3.0);
}

TEST(KeyTable, IntegerMembersNeedAClosedRangeInsideTheirType) {
  struct Small {
    int32_t n = 0;
  };
  EXPECT_NE(KeyTable<Small>("Small").Number("s.n", &Small::n, ConfigRange::AtLeast(0), "").error().find("'s.n'"),
            std::string::npos);
  EXPECT_NE(KeyTable<Small>("Small").Number("s.n", &Small::n, ConfigRange::Closed(0, 1e10), "").error().find("s.n"),
            std::string::npos);
  EXPECT_EQ(KeyTable<Small>("Small").Number("s.n", &Small::n, ConfigRange::Closed(-5, 5), "").error(), "");
}

TEST(KeyTable, AChoiceWhoseDefaultHasNoNameIsAnError) {
  struct WithMode {
    Mode mode = Mode::kB;
  };
  const std::string error = KeyTable<WithMode>("WithMode").Choice("w.mode", &WithMode::mode, {{"a", Mode::kA}}, "").error();
  EXPECT_NE(error.find("WithMode"), std::string::npos) << error;
  EXPECT_NE(error.find("w.mode"), std::string::npos) << error;
}

TEST(KeyTable, DefaultOverridesTheStructsValue) {
  struct Url {
    std::string url = "https://example.org";
  };
  const auto t = KeyTable<Url>("Url").Text("u.url", &Url::url, "").Default(std::string("http://127.0.0.1:1"));
  EXPECT_EQ(t.entries()[0].key.default_value, ConfigValue(std::string("http://127.0.0.1:1")));
  EXPECT_NE(KeyTable<Url>("Url").Default(std::string("x")).error(), "");  // nothing to override yet
}

TEST(KeyTable, FloatsKeepTheirShortestDecimal) {
  EXPECT_EQ(FloatAsShortestDouble(0.2f), 0.2);
  EXPECT_EQ(FloatAsShortestDouble(0.88f), 0.88);
  EXPECT_EQ(FloatAsShortestDouble(1e-7f), 1e-7);
  EXPECT_EQ(FloatAsShortestDouble(30.f), 30.0);
  EXPECT_EQ(static_cast<float>(FloatAsShortestDouble(0.1f)), 0.1f);
}

}  // namespace
}  // namespace bn
