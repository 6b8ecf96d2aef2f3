// The config mechanism on a constructed options struct: reading, the error format,
// validation, writing and description from one declaration.
#include "strnav/common/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace strnav::params {
namespace {

enum class Mode { kFast, kExact };
struct Inner {
  double gain = 2.0;
};
struct Options {
  double rate_hz = 10.0;
  int steps = 3;
  bool verbose = false;
  std::string solver = "active_set";
  Mode mode = Mode::kFast;
  std::array<double, 2> weights = {1.0, 0.5};
  Inner inner;
  double lo = 0.0, hi = 1.0;
};

const Schema<Inner>& InnerSchema() {
  static const auto s =
      Schema<Inner>("inner", "nested").Number("gain", &Inner::gain, "1/s", Above(0.0), "a gain");
  return s;
}

const Schema<Options>& OptionsSchema() {
  static const auto s =
      Schema<Options>("options", "a test struct")
          .Number("rate_hz", &Options::rate_hz, "Hz", AboveUpTo(0.0, 1000.0), "the rate")
          .Integer("steps", &Options::steps, 1, 100, "steps | per call")
          .Bool("verbose", &Options::verbose, "print more")
          .String("solver", &Options::solver, "a backend",
                  [](const std::string& v) { return v.empty() ? std::string("empty") : ""; })
          .Enum("mode", &Options::mode, {{Mode::kFast, "fast"}, {Mode::kExact, "exact"}}, "how")
          .Numbers("weights", &Options::weights, "", Between(0.0, 10.0), "two weights")
          .Nested("inner", &Options::inner, InnerSchema(), "the inner options")
          .Number("lo", &Options::lo, "m", Any(), "lower end")
          .Number("hi", &Options::hi, "m", Any(), "upper end")
          .Rule([](const Options& o) { return o.lo < o.hi ? std::string() : "hi: must be > lo"; });
  return s;
}

std::string LoadError(const std::string& text) {
  try {
    OptionsSchema().Parse(text, "t.yaml");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Params, ReadsEveryKindOfKeyOverTheDefaults) {
  const Options o = OptionsSchema().Parse(
      "rate_hz: 50\nsteps: 7\nverbose: true\nsolver: ipopt\nmode: exact\nweights: [3, 4]\n"
      "inner: {gain: 0.5}\n",
      "t.yaml");
  EXPECT_EQ(o.rate_hz, 50.0);
  EXPECT_EQ(o.steps, 7);
  EXPECT_TRUE(o.verbose);
  EXPECT_EQ(o.solver, "ipopt");
  EXPECT_EQ(o.mode, Mode::kExact);
  EXPECT_EQ(o.weights[1], 4.0);
  EXPECT_EQ(o.inner.gain, 0.5);
  EXPECT_EQ(o.hi, 1.0);  // not given: the default
  Options base;
  base.steps = 9;
  EXPECT_EQ(OptionsSchema().Parse("rate_hz: 5\n", "t.yaml", base).steps, 9);
  EXPECT_EQ(OptionsSchema().Parse("", "t.yaml").rate_hz, 10.0);  // empty: the defaults
}

TEST(Params, ErrorsAreFileLineKeyWhat) {
  EXPECT_EQ(LoadError("rate_hz: 5\nrat_hz: 1\n"), "t.yaml:2: rat_hz: unknown key");
  EXPECT_EQ(LoadError("rate_hz: 0\n"), "t.yaml:1: rate_hz: 0 is not > 0");
  EXPECT_EQ(LoadError("rate_hz: 2000\n"), "t.yaml:1: rate_hz: 2000 is not <= 1000");
  EXPECT_EQ(LoadError("rate_hz: .nan\n"), "t.yaml:1: rate_hz: .nan is not a finite number");
  EXPECT_EQ(LoadError("rate_hz: -.inf\n"), "t.yaml:1: rate_hz: -.inf is not a finite number");
  EXPECT_EQ(LoadError("rate_hz: fast\n"), "t.yaml:1: rate_hz: 'fast' is not a number");
  EXPECT_EQ(LoadError("rate_hz: [1]\n"), "t.yaml:1: rate_hz: expected a number, got a list");
  EXPECT_EQ(LoadError("steps: 2.5\n"), "t.yaml:1: steps: 2.5 is not an integer");
  EXPECT_EQ(LoadError("steps: 1e300\n"), "t.yaml:1: steps: 1e+300 is not <= 100");
  EXPECT_EQ(LoadError("verbose: 1\n"), "t.yaml:1: verbose: expected true or false, got '1'");
  EXPECT_EQ(LoadError("mode: slow\n"), "t.yaml:1: mode: 'slow' is not one of fast|exact");
  EXPECT_EQ(LoadError("solver: ''\n"), "t.yaml:1: solver: empty");
  EXPECT_EQ(LoadError("weights: [1]\n"), "t.yaml:1: weights: expected a list of 2 numbers");
  EXPECT_EQ(LoadError("weights: [1, 11]\n"), "t.yaml:1: weights: entry 1: 11 is not <= 10");
  EXPECT_EQ(LoadError("inner: 3\n"), "t.yaml:1: inner: expected a mapping");
  EXPECT_EQ(LoadError("inner:\n  gain: -1\n"), "t.yaml:2: inner.gain: -1 is not > 0");
  EXPECT_EQ(LoadError("inner:\n  gian: 1\n"), "t.yaml:2: inner.gian: unknown key");
  EXPECT_EQ(LoadError("steps: 2\nsteps: 3\n"), "t.yaml:2: steps: duplicate key");
  EXPECT_EQ(LoadError("lo: 2\n"), "t.yaml:1: hi: must be > lo");  // the rule, on the file
  EXPECT_EQ(LoadError("[1, 2]\n"), "t.yaml:1: the file: expected a mapping of keys");
  EXPECT_NE(LoadError("rate_hz: [1\n").find("t.yaml:"), std::string::npos);
}

TEST(Params, ValidateAppliesTheSameRules) {
  Options o;
  EXPECT_NO_THROW(OptionsSchema().Validate(o));
  auto error = [](const Options& v) {
    try {
      OptionsSchema().Validate(v);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  o.rate_hz = std::nan("");
  EXPECT_EQ(error(o), "options: rate_hz: nan is not a number");
  o = {};
  o.steps = 0;
  EXPECT_EQ(error(o), "options: steps: 0 is not >= 1");
  o = {};
  o.mode = static_cast<Mode>(9);
  EXPECT_EQ(error(o), "options: mode: not one of fast|exact");
  o = {};
  o.inner.gain = 0.0;
  EXPECT_EQ(error(o), "options: inner.gain: 0 is not > 0");
  o = {};
  o.hi = -1.0;
  EXPECT_EQ(error(o), "options: hi: must be > lo");
}

TEST(Params, WritesWhatItReadsBack) {
  Options o;
  o.rate_hz = 1.0 / 3.0;  // the shortest text that reads back exactly
  o.mode = Mode::kExact;
  o.solver = "say \"hi\"";
  o.inner.gain = 1e-12;
  const std::string yaml = OptionsSchema().Yaml(o);
  const Options back = OptionsSchema().Parse(yaml, "written");
  EXPECT_EQ(back.rate_hz, o.rate_hz);
  EXPECT_EQ(back.mode, Mode::kExact);
  EXPECT_EQ(back.solver, o.solver);
  EXPECT_EQ(back.inner.gain, 1e-12);
  EXPECT_EQ(OptionsSchema().Yaml(back), yaml);
}

TEST(Params, DescribesEveryKey) {
  const std::string d = OptionsSchema().Describe();
  EXPECT_NE(d.find("| `rate_hz` | number | Hz | 10 | (0, 1000] | the rate |"), std::string::npos)
      << d;
  EXPECT_NE(d.find("| `steps` | integer |  | 3 | [1, 100] | steps \\| per call |"),
            std::string::npos)
      << d;
  EXPECT_NE(d.find("| `mode` | enum |  | fast | fast, exact | how |"), std::string::npos) << d;
  EXPECT_NE(d.find("| `weights` | list |  | [1, 0.5] | 2 x [0, 10] | two weights |"),
            std::string::npos)
      << d;
  EXPECT_NE(d.find("## options.inner"), std::string::npos) << d;
  EXPECT_NE(d.find("| `gain` | number | 1/s | 2 | > 0 | a gain |"), std::string::npos) << d;
}

}  // namespace
}  // namespace strnav::params
