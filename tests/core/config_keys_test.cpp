// KeyTable: types and defaults come from the struct, Read fills every member (nested, included, shared keys),
// bad declarations are recorded instead of failing silently, and Check holds a struct built in code to the
// declarations (each kind of bad value is named by its key).
#include "src/core/config_keys.h"

#include <gtest/gtest.h>

#include <cmath>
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
  static const KeyTable<Inner> keys =
      KeyTable<Inner>("Inner")
          .Number("t.inner.r_m", &Inner::r_m, ConfigRange::Positive(), "radius")
          .Number("t.inner.n", Nested(&Inner::deep, &Inner::Deep::n), ConfigRange::Closed(0, 10), "count inside")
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
  const std::string error =
      KeyTable<WithMode>("WithMode").Choice("w.mode", &WithMode::mode, {{"a", Mode::kA}}, "").error();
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

// ---- Check: a struct built in code against its table ----

struct Checked {
  int steps = 10;
  float ratio = 0.5f;
  double lo_m = 1, hi_m = 2;
  std::vector<double> weights = {0.5};
  Mode mode = Mode::kA;
  std::string detail;  // "" stands for "none"
  std::string method = "fpe";
  Inner inner;
  double shared_m = 0.25, shared_copy_m = 0.25;  // one key fills both
};

const KeyTable<Checked>& CheckedKeys() {
  static const KeyTable<Checked> keys = KeyTable<Checked>("Checked")
                                            .Number("c.steps", &Checked::steps, ConfigRange::Closed(1, 1000), "")
                                            .Number("c.ratio", &Checked::ratio, ConfigRange::OpenClosed(0, 1), "")
                                            .Number("c.lo_m", &Checked::lo_m, ConfigRange::AtLeast(0), "")
                                            .Number("c.hi_m", &Checked::hi_m, ConfigRange::AtLeast(0), "")
                                            .NumberList("c.weights", &Checked::weights, ConfigRange::Closed(0, 1), "")
                                            .Choice("c.mode", &Checked::mode, {{"a", Mode::kA}, {"b", Mode::kB}}, "")
                                            .Choice("c.detail", &Checked::detail, {{"none", ""}, {"low", "low"}}, "")
                                            .OneOf("c.method", &Checked::method, {"fpe", "shf"}, "")
                                            .Include(&Checked::inner, InnerKeys())
                                            .Number("c.shared_m", &Checked::shared_m, ConfigRange::Positive(), "")
                                            .Also("c.shared_m", &Checked::shared_copy_m)
                                            .Require([](const ConfigValues& c) -> std::string {
                                              if (c.get<double>("c.lo_m") < c.get<double>("c.hi_m")) return "";
                                              return "c.lo_m (" + c.ValueText("c.lo_m") + ", " + c.Origin("c.lo_m") +
                                                     ") must be below c.hi_m (" + c.ValueText("c.hi_m") + ", " +
                                                     c.Origin("c.hi_m") + ")";
                                            });
  return keys;
}

std::string CheckOf(void (*change)(Checked&)) {
  Checked c;
  change(c);
  return CheckedKeys().Check(c);
}

TEST(KeyTableCheck, DefaultsPass) {
  ASSERT_EQ(CheckedKeys().error(), "");
  EXPECT_EQ(CheckedKeys().Check(Checked{}), "");
  EXPECT_TRUE(CheckedKeys().Validate(Checked{}).ok());
}

TEST(KeyTableCheck, EachKindOfBadValueNamesItsKey) {
  EXPECT_EQ(CheckOf([](Checked& c) { c.steps = 0; }), "c.steps = 0 is out of range: must be in [1, 1000]");
  EXPECT_EQ(CheckOf([](Checked& c) { c.ratio = 0.f; }), "c.ratio = 0 is out of range: must be in (0, 1]");
  EXPECT_EQ(CheckOf([](Checked& c) { c.ratio = NAN; }), "c.ratio = nan is out of range: must be in (0, 1]");
  EXPECT_EQ(CheckOf([](Checked& c) {
              c.weights = {0.5, 1.5};
            }),
            "c.weights has an element 1.5 out of range: each must be in [0, 1]");
  EXPECT_EQ(CheckOf([](Checked& c) { c.mode = static_cast<Mode>(7); }),
            "c.mode holds a value none of its names stands for: expected one of a, b");
  // "" is the value of a name here, so a value outside the names is caught by value, not by an empty name.
  EXPECT_EQ(CheckOf([](Checked& c) { c.detail = "medium"; }),
            "c.detail holds a value none of its names stands for: expected one of none, low");
  EXPECT_EQ(CheckOf([](Checked& c) { c.method = "lfg"; }),
            "c.method holds a value none of its names stands for: expected one of fpe, shf");
  // Included tables' keys are checked in the outer struct.
  EXPECT_EQ(CheckOf([](Checked& c) { c.inner.deep.n = 11; }), "t.inner.n = 11 is out of range: must be in [0, 10]");
  EXPECT_EQ(CheckOf([](Checked& c) { c.shared_copy_m = 0.5; }),
            "c.shared_m = 0.5 in Checked differs from 0.25 elsewhere in Checked: one key fills both, they must be "
            "equal");
}

TEST(KeyTableCheck, RulesRunOverTheStructsValues) {
  // Origin says "default" for a value equal to the key's default, "set in code" otherwise.
  EXPECT_EQ(CheckOf([](Checked& c) { c.lo_m = 3; }), "c.lo_m (3.0, set in code) must be below c.hi_m (2.0, default)");
  // Ranges come first: a struct the rule would also reject reports the range.
  EXPECT_EQ(CheckOf([](Checked& c) {
              c.lo_m = -1;
              c.hi_m = -2;
            }),
            "c.lo_m = -1 is out of range: must be in [0, inf)");
  const Status s = CheckedKeys().Validate(
      [] {
        Checked c;
        c.steps = 0;
        return c;
      }(),
      "bench sensor");
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(), "bench sensor: c.steps = 0 is out of range: must be in [1, 1000]");
}

TEST(KeyTableCheck, AlsoTakesTheDeclarationFromItsTable) {
  struct Copy {
    int steps = 10;
  };
  const auto t = KeyTable<Copy>("Copy").Also("c.steps", &Copy::steps, CheckedKeys());
  ASSERT_EQ(t.error(), "");
  EXPECT_EQ(t.entries()[0].key.range.ToString(), "[1, 1000]");
  EXPECT_EQ(t.Check(Copy{}), "");
  EXPECT_EQ(t.Check(Copy{0}), "c.steps = 0 is out of range: must be in [1, 1000]");
  const std::string error = KeyTable<Copy>("Copy").Also("c.nothing", &Copy::steps, CheckedKeys()).error();
  EXPECT_NE(error.find("Checked does not declare it"), std::string::npos) << error;
}

TEST(KeyTableCheck, StructValuesMapEveryKey) {
  Checked c;
  c.steps = 20;
  const StructValues<Checked> v(CheckedKeys(), c);
  EXPECT_EQ(v.get<int>("c.steps"), 20);
  EXPECT_EQ(v.Origin("c.steps"), "set in code");
  EXPECT_EQ(v.Origin("c.ratio"), "default");
  EXPECT_EQ(v.ValueText("c.mode"), "a");
  EXPECT_EQ(v.get<int>("t.inner.n"), 4);
  EXPECT_EQ(v.Find("c.unknown"), nullptr);
}

}  // namespace
}  // namespace bn
