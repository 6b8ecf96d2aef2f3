// The tuning engine on toy objectives (no simulator): the search-space parser, the
// unit-cube mappings, each method finding a known optimum, determinism across thread
// counts and resuming after an interruption.
#include "strnav/vehicle/tuning.h"

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "error_of.h"

namespace strnav::vehicle::tuning {
namespace {

const char* kSpace =
    "q: {lower: [0.5, 5, 0.1], upper: [50, 500, 10]}\n"
    "r: {lower: [0.01, 0.01], upper: [1, 1], scale: log}\n"
    "r_delta: {lower: [0.1, 1], upper: [10, 100]}\n"
    "dt_s: {lower: 0.1, upper: 0.3}\n"
    "horizon: {lower: 10, upper: 40}\n";

std::string SpaceError(const std::string& text, std::vector<std::string> groups = {"Q"}) {
  return test::ErrorOf(text, "strnav_space_bad.yaml",
                       [&](const std::string& p) { LoadSearchSpace(p, groups); });
}

TEST(SearchSpace, LoadsGroupsInTheRequestedOrder) {
  const auto p = std::filesystem::temp_directory_path() / "strnav_space_ok.yaml";
  std::ofstream(p) << kSpace;
  const SearchSpace s = LoadSearchSpace(p.string(), {"horizon", "Q", "Rdelta", "dt"});
  ASSERT_EQ(s.size(), 7);
  EXPECT_EQ(s.Names(), (std::vector<std::string>{"horizon", "q0", "q1", "q2", "r_delta0",
                                                 "r_delta1", "dt_s"}));
  EXPECT_TRUE(s.parameters[0].integer);
  EXPECT_EQ(s.parameters[0].scale, Scale::kLinear);
  EXPECT_EQ(s.parameters[1].scale, Scale::kLog);  // weights default to log
  EXPECT_DOUBLE_EQ(s.parameters[2].lower, 5.0);
  EXPECT_DOUBLE_EQ(s.parameters[2].upper, 500.0);
  EXPECT_EQ(s.parameters[6].scale, Scale::kLinear);
  // Config key names are accepted as group names too.
  EXPECT_EQ(LoadSearchSpace(p.string(), {"r_delta", "dt_s"}).size(), 3);
}

TEST(SearchSpace, RejectsBadSpecsNamingFileLineAndKey) {
  EXPECT_NE(SpaceError("q: {lower: [1, 2], upper: [3, 4, 5]}\n")
                .find("strnav_space_bad.yaml:1: q.lower: needs 3 numbers, got 2"),
            std::string::npos);
  EXPECT_NE(SpaceError("dt_s: {lower: 0.1, upper: 0.2}\nq: {lower: [1, 1, 1], upper: [2, 3, 4], "
                       "step: 1}\n")
                .find(":2: q.step: unknown key"),
            std::string::npos);
  EXPECT_NE(SpaceError("q: {lower: [1, 5, 1], upper: [2, 3, 4]}\n")
                .find("q.lower: entry 1: 5 must be below upper = 3"),
            std::string::npos);
  EXPECT_NE(SpaceError("q: {lower: [0, 1, 1], upper: [2, 3, 4]}\n")
                .find("q.lower: entry 0: 0 must be > 0 for scale: log"),
            std::string::npos);
  EXPECT_NE(SpaceError("q: {lower: [1, 1, 1], upper: [2, 3, 4], scale: cubic}\n")
                .find("q.scale: 'cubic' is not one of log|linear"),
            std::string::npos);
  EXPECT_NE(SpaceError("q: {upper: [2, 3, 4]}\n").find(":1: q.lower: is missing"),
            std::string::npos);
  // A key without a value: the tune_space_yaml fuzz target's finding (an empty list
  // read past its end, undefined behaviour).
  EXPECT_NE(
      SpaceError("r: {lower: [0.01, 0.01], upper: }\n", {"R"}).find(":1: r.upper: is missing"),
      std::string::npos);
  EXPECT_NE(SpaceError("dt_s: {lower: , upper: 0.3}\n", {"dt"}).find(":1: dt_s.lower: is missing"),
            std::string::npos);
  EXPECT_NE(SpaceError("horizon: {lower: 10.5, upper: 30}\n", {"horizon"})
                .find("horizon.lower: 10.5 must be an integer in [1, 500]"),
            std::string::npos);
  EXPECT_NE(SpaceError("dt_s: {lower: -0.1, upper: 0.3}\n", {"dt"}).find("dt_s.lower: must be > 0"),
            std::string::npos);
  EXPECT_NE(SpaceError("r: {lower: [0.1, 0.1], upper: [1, 1]}\ngains: 3\n", {"R"})
                .find(":2: gains: unknown key"),
            std::string::npos);
  EXPECT_NE(SpaceError("r: {lower: [0.1, 0.1], upper: [1, 1]}\n", {"R", "Q"})
                .find("q: missing (the bounds of --params Q)"),
            std::string::npos);
  EXPECT_NE(SpaceError("q: [1, 2]\n").find(":1: q: expected a mapping"), std::string::npos);
  EXPECT_THROW(LoadSearchSpace("/nonexistent.yaml", {"Q"}), std::runtime_error);
  EXPECT_THROW(LoadSearchSpace("/nonexistent.yaml", {"Kp"}), std::invalid_argument);
  EXPECT_THROW(LoadSearchSpace("/nonexistent.yaml", {"Q", "q"}), std::invalid_argument);
}

// The paper's mpc baseline does not weigh the longitudinal error: q0 is not searched
// for it (the agmpc e_x weight and the baseline with mpc_longitudinal_error keep it).
TEST(SearchSpace, UnusedParametersAreDropped) {
  const std::string path = std::string(STRNAV_SOURCE_DIR) + "/data/configs/tune_space.yaml";
  ControllerConfig c;
  for (const char* name : {"agmpc", "mpc"}) {
    for (bool longitudinal : {false, true}) {
      c.controller = ControllerKindFromName(name);
      c.mpc_longitudinal_error = longitudinal;
      SearchSpace s = LoadSearchSpace(path, {"Q", "R"});
      const std::vector<std::string> dropped = DropUnusedParameters(c, &s);
      const bool inert = c.controller == ControllerKind::kMpc && !longitudinal;
      EXPECT_EQ(dropped, inert ? std::vector<std::string>{"q0"} : std::vector<std::string>{})
          << name << " " << longitudinal;
      EXPECT_EQ(s.Names(), inert ? std::vector<std::string>({"q1", "q2", "r0", "r1"})
                                 : std::vector<std::string>({"q0", "q1", "q2", "r0", "r1"}));
    }
  }
}

TEST(SearchSpace, ShippedSpaceHoldsTheDefaultAndTunedConfigs) {
  const std::string path = std::string(STRNAV_SOURCE_DIR) + "/data/configs/tune_space.yaml";
  const SearchSpace s = LoadSearchSpace(path, {"Q", "R", "Rdelta", "dt", "horizon"});
  ASSERT_EQ(s.size(), 9);
  // The lateral-acceleration bound (off, 0, by default) is searched linearly.
  const SearchSpace a = LoadSearchSpace(path, {"alat"});
  ASSERT_EQ(a.size(), 1);
  EXPECT_EQ(a.parameters[0].name, "max_lateral_accel_mps2");
  EXPECT_EQ(a.parameters[0].scale, Scale::kLinear);
  EXPECT_GT(a.parameters[0].lower, 0.0);
  const std::string dir = std::string(STRNAV_SOURCE_DIR) + "/data/configs/";
  // The shipped defaults, and the tuned configs (found in this space; the calibrated ones
  // with the steering calibration on).
  EXPECT_GT(LoadControllerConfig(dir + "tuned/agmpc_calibrated/best.yaml").steer_calibration_s,
            0.0);
  EXPECT_EQ(LoadControllerConfig(dir + "tuned/agmpc/best.yaml").steer_calibration_s, 0.0);
  for (const ControllerConfig& c :
       {ControllerConfig{}, LoadControllerConfig(dir + "tracking_realistic.yaml"),
        LoadControllerConfig(dir + "tuned/mpc/best.yaml"),
        LoadControllerConfig(dir + "tuned/agmpc/best.yaml"),
        LoadControllerConfig(dir + "tuned/mpc_calibrated/best.yaml"),
        LoadControllerConfig(dir + "tuned/agmpc_calibrated/best.yaml")}) {
    const std::vector<double> v = ReadParameters(s, c);
    for (int i = 0; i < s.size(); ++i) {
      EXPECT_GE(v[i], s.parameters[i].lower) << s.parameters[i].name;
      EXPECT_LE(v[i], s.parameters[i].upper) << s.parameters[i].name;
    }
  }
}

TEST(Parameter, LogLinearAndIntegerMappings) {
  const Parameter log{"q0", 0.01, 100.0, Scale::kLog, false};
  EXPECT_NEAR(log.FromUnit(0.5), 1.0, 1e-12);  // the geometric mean
  EXPECT_NEAR(log.FromUnit(0.25), 0.1, 1e-12);
  EXPECT_NEAR(log.ToUnit(10.0), 0.75, 1e-12);
  EXPECT_DOUBLE_EQ(log.FromUnit(-1.0), 0.01);  // clamped
  EXPECT_DOUBLE_EQ(log.ToUnit(1e6), 1.0);
  const Parameter lin{"dt_s", 0.1, 0.3, Scale::kLinear, false};
  EXPECT_NEAR(lin.FromUnit(0.25), 0.15, 1e-12);
  EXPECT_NEAR(lin.ToUnit(0.2), 0.5, 1e-12);
  const Parameter hor{"horizon", 10, 40, Scale::kLinear, true};
  EXPECT_EQ(hor.FromUnit(0.5), 25.0);
  EXPECT_EQ(hor.FromUnit(0.51), 25.0);  // 25.3 rounds to 25
  EXPECT_EQ(hor.FromUnit(0.52), 26.0);  // 25.6 rounds to 26
}

TEST(Parameter, ApplyAndReadRoundTrip) {
  SearchSpace s;
  s.parameters = {{"q1", 1, 100, Scale::kLog, false},
                  {"r_delta0", 0.1, 10, Scale::kLog, false},
                  {"dt_s", 0.1, 0.3, Scale::kLinear, false},
                  {"horizon", 10, 40, Scale::kLinear, true},
                  {"max_lateral_accel_mps2", 1, 4, Scale::kLinear, false}};
  ControllerConfig c;
  ApplyParameters(s, {12.5, 0.7, 0.15, 31.0, 2.25}, &c);
  EXPECT_DOUBLE_EQ(c.q[1], 12.5);
  EXPECT_DOUBLE_EQ(c.r_delta[0], 0.7);
  EXPECT_DOUBLE_EQ(c.dt_s, 0.15);
  EXPECT_EQ(c.horizon, 31);
  EXPECT_DOUBLE_EQ(c.max_lateral_accel_mps2, 2.25);
  EXPECT_DOUBLE_EQ(c.q[0], ControllerConfig{}.q[0]);  // untouched
  EXPECT_EQ(ReadParameters(s, c), (std::vector<double>{12.5, 0.7, 0.15, 31.0, 2.25}));
  EXPECT_THROW(ApplyParameters(s, {1.0}, &c), std::invalid_argument);
}

// A toy objective with a known optimum: a = 1 (linear in [-2, 3]) and b = 1 (log in
// [0.01, 100]); f = (a - 1)^2 + (ln b)^2 / 4.
SearchSpace ToySpace() {
  SearchSpace s;
  s.parameters = {{"a", -2.0, 3.0, Scale::kLinear, false}, {"b", 0.01, 100.0, Scale::kLog, false}};
  return s;
}

ObjectiveValue Toy(const std::vector<double>& v, uint64_t, int) {
  return {std::pow(v[0] - 1.0, 2) + std::pow(std::log(v[1]), 2) / 4.0, false, ""};
}

struct MethodCase {
  std::string method;
  int budget;
  double tolerance;  // on a and on ln b
};

class EveryMethod : public ::testing::TestWithParam<MethodCase> {};

TEST_P(EveryMethod, FindsTheToyOptimum) {
  const MethodCase& m = GetParam();
  SearchOptions o;
  o.method = m.method;
  o.budget = m.budget;
  o.seed = 3;
  o.threads = 2;
  o.start_unit = {0.1, 0.9};  // NLopt starts away from the optimum
  const SearchResult r = RunSearch(ToySpace(), o, Toy);
  ASSERT_GE(r.best, 0);
  const Evaluation& best = r.evaluations[r.best];
  EXPECT_NEAR(best.values[0], 1.0, m.tolerance) << m.method;
  EXPECT_NEAR(std::log(best.values[1]), 0.0, m.tolerance) << m.method;
  EXPECT_LE(static_cast<int>(r.evaluations.size()), m.budget);
  for (size_t i = 0; i < r.evaluations.size(); ++i) EXPECT_EQ(r.evaluations[i].index, (int)i);
}

INSTANTIATE_TEST_SUITE_P(
    Tuning, EveryMethod,
    ::testing::Values(MethodCase{"grid", 121, 1e-9},  // 11 x 11 holds the optimum exactly
                      MethodCase{"random", 400, 0.15}, MethodCase{"nlopt:bobyqa", 200, 1e-3},
                      MethodCase{"nlopt:cobyla", 200, 1e-3},
                      MethodCase{"nlopt:neldermead", 200, 1e-3},
                      MethodCase{"nlopt:sbplx", 200, 1e-3}, MethodCase{"nlopt:crs2", 400, 0.02},
                      MethodCase{"nlopt:direct", 400, 0.02}),
    [](const auto& info) {
      std::string n = info.param.method;
      for (char& ch : n) ch = std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
      return n;
    });

// Deterministic but seed-dependent: the evaluation seed must be the one of its index.
ObjectiveValue NoisyToy(const std::vector<double>& v, uint64_t seed, int index) {
  ObjectiveValue f = Toy(v, seed, index);
  f.value += 1e-3 * static_cast<double>(seed % 1000);
  f.failed = index % 7 == 3;
  return f;
}

void ExpectSameEvaluations(const SearchResult& a, const SearchResult& b) {
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (size_t i = 0; i < a.evaluations.size(); ++i) {
    EXPECT_EQ(a.evaluations[i].index, b.evaluations[i].index);
    EXPECT_EQ(a.evaluations[i].unit, b.evaluations[i].unit);
    EXPECT_EQ(a.evaluations[i].seed, b.evaluations[i].seed);
    EXPECT_EQ(a.evaluations[i].result.value, b.evaluations[i].result.value);
  }
  EXPECT_EQ(a.best, b.best);
}

TEST(Tuning, ResultsDoNotDependOnTheNumberOfThreads) {
  for (const char* method : {"random", "grid"}) {
    SearchOptions o;
    o.method = method;
    o.budget = 64;
    o.seed = 11;
    o.threads = 1;
    const SearchResult one = RunSearch(ToySpace(), o, NoisyToy);
    o.threads = 4;
    const SearchResult four = RunSearch(ToySpace(), o, NoisyToy);
    ExpectSameEvaluations(one, four);
    EXPECT_EQ(one.evaluations.size(), 64u);
    EXPECT_EQ(one.evaluations[5].seed, EvaluationSeed(11, 5));
    // Another seed draws other random points.
    o.seed = 12;
    if (std::string(method) == "random") {
      EXPECT_NE(RunSearch(ToySpace(), o, NoisyToy).evaluations[0].unit, one.evaluations[0].unit);
    }
  }
}

TEST(Tuning, FailedEvaluationsAreNeverTheBestWhenOneSucceeded) {
  std::vector<Evaluation> e(3);
  for (int i = 0; i < 3; ++i) e[i].index = i;
  e[0].result = {0.5, true, ""};
  e[1].result = {0.9, false, ""};
  e[2].result = {0.7, false, ""};
  EXPECT_EQ(BestEvaluation(e), 2);
  e[1].result.failed = e[2].result.failed = true;
  EXPECT_EQ(BestEvaluation(e), 0);
  EXPECT_EQ(BestEvaluation({}), -1);
}

// Interrupt a search after `stop_after` new evaluations (the objective throws), keep
// what the callback reported, resume: the final result is the uninterrupted one.
void CheckResume(const std::string& method, int threads, int stop_after) {
  SearchOptions o;
  o.method = method;
  o.budget = 60;
  o.seed = 5;
  o.threads = threads;
  const SearchResult full = RunSearch(ToySpace(), o, NoisyToy);

  std::vector<Evaluation> saved;
  std::atomic<int> calls{0};
  auto interrupted = [&](const std::vector<double>& v, uint64_t seed, int index) {
    if (calls++ >= stop_after) throw std::runtime_error("interrupted");
    return NoisyToy(v, seed, index);
  };
  EXPECT_THROW(RunSearch(ToySpace(), o, interrupted, {},
                         [&](const Evaluation& e, const SearchProgress&) { saved.push_back(e); }),
               std::runtime_error);
  ASSERT_GE(static_cast<int>(saved.size()), stop_after - threads);
  ASSERT_LT(saved.size(), full.evaluations.size());

  int fresh = 0;
  const SearchResult resumed = RunSearch(
      ToySpace(), o, NoisyToy, saved, [&](const Evaluation&, const SearchProgress&) { ++fresh; });
  EXPECT_EQ(resumed.reused, static_cast<int>(saved.size())) << method;
  EXPECT_EQ(fresh + resumed.reused, static_cast<int>(full.evaluations.size())) << method;
  ExpectSameEvaluations(full, resumed);
}

TEST(Tuning, ResumeAfterAnInterruptionGivesTheUninterruptedResult) {
  CheckResume("random", 3, 17);
  CheckResume("grid", 2, 20);
  CheckResume("nlopt:bobyqa", 1, 23);
  CheckResume("nlopt:crs2", 1, 30);
}

TEST(Tuning, RecordsOfAnotherSearchAreRejected) {
  SearchOptions o;
  o.budget = 10;
  o.seed = 1;
  SearchResult a = RunSearch(ToySpace(), o, Toy);
  o.seed = 2;
  try {
    RunSearch(ToySpace(), o, Toy, a.evaluations);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("another search"), std::string::npos) << e.what();
  }
}

TEST(Tuning, InvalidOptionsNameTheOption) {
  auto error = [](SearchOptions o) {
    try {
      ValidateSearchOptions(ToySpace(), o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SearchOptions o;
  EXPECT_EQ(error(o), "");
  o.budget = 0;
  EXPECT_NE(error(o).find("search: budget: 0 is not"), std::string::npos);
  o = {};
  o.threads = 0;
  EXPECT_NE(error(o).find("search: threads: 0 is not"), std::string::npos);
  o = {};
  o.method = "annealing";
  EXPECT_NE(error(o).find("search: method: 'annealing' is not"), std::string::npos);
  o.method = "nlopt:slsqp";
  EXPECT_NE(error(o).find("needs gradients"), std::string::npos);
  o.method = "grid";
  o.budget = 3;
  EXPECT_NE(error(o).find("fewer than 2 points per axis"), std::string::npos);
  o = {};
  o.start_unit = {0.5};
  EXPECT_NE(error(o).find("start_unit"), std::string::npos);
  o = {};
  o.initial_step = 0;
  EXPECT_NE(error(o).find("initial_step"), std::string::npos);
  o = {};
  o.method = "nlopt:nosuch";
  EXPECT_THROW(RunSearch(ToySpace(), o, Toy), std::invalid_argument);
  o.method = "nlopt:bobyqa";
  EXPECT_THROW(PlannedPoints(ToySpace(), o), std::invalid_argument);
  EXPECT_EQ(GridPointsPerAxis(2, 121), 11);
  EXPECT_EQ(GridPointsPerAxis(4, 200), 3);
  EXPECT_EQ(GridPointsPerAxis(8, 200), 1);
}

}  // namespace
}  // namespace strnav::vehicle::tuning
