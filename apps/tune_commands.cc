#include "tune_commands.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "output.h"
#include "plot.h"
#include "strnav/common/parallel_for.h"
#include "strnav/common/text_lines.h"
#include "strnav/vehicle/tuning.h"
#include "track_commands.h"
#include "tune_journal.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
namespace tn = vehicle::tuning;
using nlohmann::json;
using vehicle::ControllerConfig;
using vehicle::Profile;
using vehicle::ReferenceTrajectory;

struct TuneArgs {
  std::string controller = "agmpc";
  std::vector<std::string> train = {"lemniscate", "square"};
  std::string profile = "realistic";
  std::vector<double> speeds = {0.6, 1.1, 1.5};
  std::vector<std::string> params = {"Q", "R", "Rdelta", "horizon"};
  std::string method = "random";
  int budget = 200;
  uint64_t seed = 1;
  std::string space = DataFile("configs/tune_space.yaml");
  std::string config;  // empty: tracking_realistic.yaml for realistic, else the built-in
  std::string vehicle = DataFile("configs/vehicle.yaml");
  std::vector<std::string> validate = {"circle"};
  std::vector<double> validate_speeds = {0.8, 1.3};
  double smoothness_weight = 0.01;
  double failure_penalty_m = 1.0;
  int threads = 0;  // 0: the machine's cores
  bool resume = false;
  std::string out = "out/tune";
  std::string emit_jobs;
  std::vector<std::string> collect;
  int job = -1;
  std::string job_out;
};

// One closed-loop run of a set (training or validation).
struct RunSpec {
  std::string trajectory;
  double speed_mps = 0.0;
  ReferenceTrajectory reference;
  uint64_t noise_seed = 0;
};

struct RunOutcome {
  vehicle::LoopMetrics metrics;
  bool failed = false;
  std::string reason;
  vehicle::LoopResult loop;  // kept only when asked (plots)
};

// The fixed part of a tuning: profile, runs, base config, options.
struct Setup {
  TuneArgs args;
  Profile profile;
  ControllerConfig base;
  std::string base_file;  // the default config's file ("" for the built-in defaults)
  tn::SearchSpace space;
  tn::SearchOptions search;
  std::vector<RunSpec> train, validation;
  vehicle::ClosedLoopOptions loop;
  int threads = 1;
  json settings;  // what must not change for a resume or a collect
};

std::string Abs(const std::string& p) { return p.empty() ? p : fs::absolute(p).string(); }

bool IsBuiltinTrajectory(const std::string& t) {
  return t == "lemniscate" || t == "square" || t == "circle";
}

std::vector<RunSpec> MakeRuns(const std::vector<std::pair<std::string, double>>& pairs,
                              uint64_t first_seed) {
  std::vector<RunSpec> runs;
  for (const auto& pair : pairs) {
    RunSpec r;
    r.trajectory = pair.first;
    r.speed_mps = pair.second;
    // (C++17 lambdas cannot capture structured bindings, clang refuses them.)
    r.reference = AsInputError(
        [&] { return vehicle::MakeReference(pair.first, pair.second, kReferenceStep); });
    r.noise_seed = first_seed + runs.size();
    runs.push_back(std::move(r));
  }
  return runs;
}

Setup MakeSetup(const TuneArgs& a) {
  Setup s;
  s.args = a;
  if (a.budget < 1)
    throw InputError("tune: --budget must be >= 1, got " + std::to_string(a.budget));
  if (!(a.smoothness_weight >= 0.0) || !std::isfinite(a.smoothness_weight)) {
    throw InputError("tune: --smoothness-weight must be >= 0");
  }
  if (!(a.failure_penalty_m > 0.0) || !std::isfinite(a.failure_penalty_m)) {
    throw InputError("tune: --failure-penalty must be > 0");
  }
  for (double v : a.speeds) {
    if (!(v > 0.0)) throw InputError(fmt::format("tune: --speeds: {} must be > 0", v));
  }
  for (double v : a.validate_speeds) {
    if (!(v > 0.0)) throw InputError(fmt::format("tune: --validate-speeds: {} must be > 0", v));
  }
  if (a.train.empty() || a.speeds.empty())
    throw InputError("tune: --train and --speeds need values");
  s.profile = LoadProfileByName(a.profile);
  s.base_file = !a.config.empty()          ? a.config
                : a.profile == "realistic" ? DataFile(kRealisticConfig)
                                           : "";
  s.base = MakeControllerConfig(a.vehicle, s.base_file, a.controller, s.profile, false);
  s.space = AsInputError([&] { return tn::LoadSearchSpace(a.space, a.params); });
  if (!tn::DropUnusedParameters(s.base, &s.space).empty()) {
    fmt::print(
        "note: q0 is not searched (mpc weighs the lateral and heading errors "
        "only; mpc_longitudinal_error: true in --config adds it)\n");
    if (s.space.parameters.empty()) throw InputError("tune: no parameter left to search");
  }
  s.search.method = a.method;
  s.search.budget = a.budget;
  s.search.seed = a.seed;
  s.search.start_unit = s.space.ToUnit(tn::ReadParameters(s.space, s.base));
  s.threads = ThreadsOrCores(a.threads);
  if (a.threads < 0) throw InputError("tune: --threads must be >= 0");
  if (a.controller == "agmpc_nlp" && s.threads > 1) {
    fmt::print(
        "note: agmpc_nlp evaluates on one thread (Ipopt/MUMPS is not known to be "
        "thread-safe); use --emit-jobs to run evaluations as separate processes\n");
    s.threads = 1;
  }
  const bool nlopt = a.method.rfind("nlopt:", 0) == 0;
  s.search.threads = nlopt ? 1 : s.threads;
  AsInputError([&] {
    tn::ValidateSearchOptions(s.space, s.search);
    return 0;
  });

  std::vector<std::pair<std::string, double>> train, held_out;
  std::vector<std::string> trajectories = a.train;
  for (const auto& t : a.validate) {
    if (std::find(trajectories.begin(), trajectories.end(), t) == trajectories.end()) {
      trajectories.push_back(t);
    }
  }
  std::vector<double> speeds = a.speeds;
  for (double v : a.validate_speeds) {
    if (std::find(speeds.begin(), speeds.end(), v) == speeds.end()) speeds.push_back(v);
  }
  for (const auto& t : a.train) {
    for (double v : a.speeds) train.push_back({t, v});
  }
  // Held out: every (trajectory, speed) pair of the union not used for training.
  for (const auto& t : trajectories) {
    for (double v : speeds) {
      if (std::find(train.begin(), train.end(), std::make_pair(t, v)) == train.end()) {
        held_out.push_back({t, v});
      }
    }
  }
  if (held_out.empty()) {
    throw InputError(
        "tune: no held-out run: give --validate trajectories or --validate-speeds "
        "not used for training");
  }
  s.train = MakeRuns(train, a.seed);
  s.validation = MakeRuns(held_out, a.seed + 1000);
  s.loop = LoopOptions(a.vehicle, a.seed);

  json space = json::array();
  for (const auto& p : s.space.parameters) {
    space.push_back({{"name", p.name},
                     {"lower", p.lower},
                     {"upper", p.upper},
                     {"scale", p.scale == tn::Scale::kLog ? "log" : "linear"},
                     {"integer", p.integer}});
  }
  std::vector<std::string> train_names;
  for (const auto& t : a.train) train_names.push_back(IsBuiltinTrajectory(t) ? t : Abs(t));
  s.settings = {
      {"controller", a.controller},
      {"profile", a.profile == "ideal" || a.profile == "realistic" ? a.profile : Abs(a.profile)},
      {"default_config", Abs(s.base_file)},
      {"train", train_names},
      {"speeds", a.speeds},
      {"space", space},
      {"method", a.method},
      {"seed", a.seed},
      {"default_parameters", tn::ReadParameters(s.space, s.base)},
      {"smoothness_weight", a.smoothness_weight},
      {"failure_penalty_m", a.failure_penalty_m},
      {"control_rate_hz", s.loop.control_rate_hz}};
  return s;
}

RunOutcome RunOne(const Setup& s, const ControllerConfig& c, const RunSpec& run, bool keep) {
  auto controller = vehicle::CreateController(c);
  vehicle::ClosedLoopOptions o = s.loop;
  o.seed = run.noise_seed;
  RunOutcome out;
  vehicle::LoopResult r =
      vehicle::RunClosedLoop(run.reference, *controller, s.profile, c.vehicle, o);
  out.metrics = r.metrics;
  if (!r.metrics.completed) {
    out.failed = true;
    out.reason = r.metrics.failure;
  } else if (r.metrics.bound_violations > 0) {
    out.failed = true;
    out.reason = fmt::format("{} commands outside the bounds", r.metrics.bound_violations);
  }
  if (keep) out.loop = std::move(r);
  return out;
}

// A config scored on a set of runs.
struct Score {
  double rmse_m = 0.0;      // mean cross-track RMSE (failures not penalized)
  double steer_rate = 0.0;  // mean steer_rate_rms_rad_s
  double objective = 0.0;   // rmse + penalties + smoothness term
  int failed = 0;
  json runs = json::array();
  std::vector<RunOutcome> outcomes;
};

Score ScoreRuns(const Setup& s, const ControllerConfig& c, const std::vector<RunSpec>& runs,
                int threads, bool keep) {
  Score sc;
  sc.outcomes.resize(runs.size());
  ParallelFor(static_cast<int>(runs.size()), threads,
              [&](int i) { sc.outcomes[i] = RunOne(s, c, runs[i], keep); });
  double penalized = 0.0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunOutcome& o = sc.outcomes[i];
    sc.rmse_m += o.metrics.rmse_crosstrack_m;
    sc.steer_rate += o.metrics.steer_rate_rms_rad_s;
    penalized += o.metrics.rmse_crosstrack_m + (o.failed ? s.args.failure_penalty_m : 0.0);
    sc.failed += o.failed;
    json r = {{"trajectory", runs[i].trajectory},
              {"speed_mps", runs[i].speed_mps},
              {"rmse_crosstrack_m", o.metrics.rmse_crosstrack_m},
              {"steer_rate_rms_rad_s", o.metrics.steer_rate_rms_rad_s},
              {"completed", o.metrics.completed},
              {"fallbacks", o.metrics.fallbacks}};
    if (o.failed) r["failure"] = o.reason;
    sc.runs.push_back(r);
  }
  const double n = static_cast<double>(runs.size());
  sc.rmse_m /= n;
  sc.steer_rate /= n;
  sc.objective = penalized / n + s.args.smoothness_weight * sc.steer_rate;
  return sc;
}

ControllerConfig ConfigAt(const Setup& s, const std::vector<double>& values) {
  ControllerConfig c = s.base;
  tn::ApplyParameters(s.space, values, &c);
  return c;
}

tn::ObjectiveValue Evaluate(const Setup& s, const std::vector<double>& values) {
  // Grid and random searches run evaluations in parallel; NLopt asks one point at a
  // time, so its runs are spread over the threads instead.
  const int inner = s.search.threads > 1 ? 1 : s.threads;
  const Score sc = ScoreRuns(s, ConfigAt(s, values), s.train, inner, false);
  const json detail = {{"train_rmse_m", sc.rmse_m},
                       {"steer_rate_rms_rad_s", sc.steer_rate},
                       {"failed_runs", sc.failed},
                       {"runs", sc.runs}};
  return {sc.objective, sc.failed > 0, detail.dump()};
}

std::string Duration(double s) {
  if (!std::isfinite(s)) return "?";
  return s < 90 ? fmt::format("{:.0f} s", s) : fmt::format("{:.1f} min", s / 60.0);
}

// The progress line: on a terminal one line rewritten, else every 5 % of the budget.
class Progress {
 public:
  explicit Progress(int total) : tty_(isatty(2) != 0), every_(std::max(1, total / 20)) {}
  void Update(const tn::Evaluation& e, const tn::SearchProgress& p) {
    const double eta = p.elapsed_s / p.new_done * (p.total - p.done);
    const std::string line = fmt::format(
        "[{:>4}/{}] best {:.5f} (#{}) | last {:.5f}{} | {} elapsed, ETA {}", p.done, p.total,
        p.best_value, p.best_index, e.result.value, e.result.failed ? " (failed)" : "",
        Duration(p.elapsed_s), Duration(std::max(0.0, eta)));
    if (tty_) {
      fmt::print(stderr, "\r{:<100}", line);
    } else if (p.done % every_ == 0 || p.done == p.total) {
      fmt::print(stderr, "{}\n", line);
    }
  }
  ~Progress() {
    if (tty_) fmt::print(stderr, "\n");
  }

 private:
  bool tty_;
  int every_;
};

void CheckSettings(const std::string& file, const json& saved, const json& now) {
  for (const auto& [key, value] : now.items()) {
    if (!saved.contains(key) || saved[key] != value) {
      throw InputError(
          fmt::format("{}: key '{}' was {}, now {}: not the same tuning (use "
                      "another --out, or the same options)",
                      file, key, saved.contains(key) ? saved[key].dump() : "absent", value.dump()));
    }
  }
}

std::string ShellQuote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_-./,:=+@") == std::string::npos) {
    return s;
  }
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string JoinNumbers(const std::vector<double>& v) {
  std::vector<std::string> parts;
  for (double x : v) parts.push_back(fmt::format("{}", x));
  return fmt::format("{}", fmt::join(parts, ","));
}

// The command that evaluates one point of the search into `result`.
std::string JobCommand(const Setup& s, int index, const std::string& result) {
  const TuneArgs& a = s.args;
  std::vector<std::string> train;
  for (const auto& t : a.train) train.push_back(IsBuiltinTrajectory(t) ? t : Abs(t));
  std::vector<std::string> argv = {
      fs::read_symlink("/proc/self/exe").string(),
      "tune",
      "--controller",
      a.controller,
      "--profile",
      a.profile == "ideal" || a.profile == "realistic" ? a.profile : Abs(a.profile),
      "--train",
      fmt::format("{}", fmt::join(train, ",")),
      "--speeds",
      JoinNumbers(a.speeds),
      "--params",
      fmt::format("{}", fmt::join(a.params, ",")),
      "--method",
      a.method,
      "--budget",
      std::to_string(a.budget),
      "--seed",
      std::to_string(a.seed),
      "--space",
      Abs(a.space),
      "--vehicle",
      Abs(a.vehicle),
      "--smoothness-weight",
      fmt::format("{}", a.smoothness_weight),
      "--failure-penalty",
      fmt::format("{}", a.failure_penalty_m),
      "--threads",
      "1",
      "--job",
      std::to_string(index),
      "--job-out",
      result};
  if (!a.config.empty()) {
    argv.push_back("--config");
    argv.push_back(Abs(a.config));
  }
  std::string cmd;
  for (const auto& w : argv) cmd += (cmd.empty() ? "" : " ") + ShellQuote(w);
  return cmd;
}

int EmitJobs(const Setup& s) {
  const auto points = AsInputError([&] { return tn::PlannedPoints(s.space, s.search); });
  const std::string results = Abs((fs::path(s.args.out) / "jobs").string());
  std::string lines;
  for (size_t i = 0; i < points.size(); ++i) {
    tn::Evaluation e;
    e.index = static_cast<int>(i);
    e.values = s.space.FromUnit(points[i]);
    json params;
    for (int k = 0; k < s.space.size(); ++k) params[s.space.parameters[k].name] = e.values[k];
    const std::string result = fmt::format("{}/eval_{:06d}.json", results, i);
    lines += json{{"index", i},
                  {"params", params},
                  {"result", result},
                  {"command", JobCommand(s, e.index, result)}}
                 .dump() +
             "\n";
  }
  WriteFileAtomic(s.args.emit_jobs, lines);
  fmt::print(
      "wrote {} jobs to {} (results go to {}/); merge them with the same options and "
      "--collect {}\n",
      points.size(), s.args.emit_jobs, results, results);
  return 0;
}

int RunJob(const Setup& s) {
  const auto points = AsInputError([&] { return tn::PlannedPoints(s.space, s.search); });
  if (s.args.job >= static_cast<int>(points.size())) {
    throw InputError(fmt::format("tune: --job {} is beyond the {} evaluations of this search",
                                 s.args.job, points.size()));
  }
  if (s.args.job_out.empty()) throw InputError("tune: --job needs --job-out FILE");
  tn::Evaluation e;
  e.index = s.args.job;
  e.unit = points[e.index];
  e.values = s.space.FromUnit(e.unit);
  e.seed = tn::EvaluationSeed(s.search.seed, e.index);
  const auto t0 = std::chrono::steady_clock::now();
  e.result = Evaluate(s, e.values);
  e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  json j = EvaluationJson(s.space, e);
  j["settings"] = s.settings;
  WriteJsonAtomic(s.args.job_out, j);
  fmt::print("evaluation {}: objective {:.5f}{}; wrote {}\n", e.index, e.result.value,
             e.result.failed ? " (failed)" : "", s.args.job_out);
  return 0;
}

// Reads the job results in the --collect folders.
std::vector<tn::Evaluation> Collect(const Setup& s, std::vector<int>* missing) {
  const auto points = AsInputError([&] { return tn::PlannedPoints(s.space, s.search); });
  std::map<int, tn::Evaluation> found;
  for (const std::string& dir : s.args.collect) {
    if (!fs::is_directory(dir)) throw InputError("tune: --collect " + dir + ": not a folder");
    std::vector<fs::path> files;
    for (const auto& f : fs::directory_iterator(dir)) {
      if (f.path().extension() == ".json") files.push_back(f.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      AsInputError([&] { text::RequireRegularFile(f.string()); });
      std::ifstream in(f);
      json j;
      try {
        j = json::parse(in);
      } catch (const std::exception& e) {
        throw InputError(f.string() + ": not JSON: " + e.what());
      }
      if (!j.contains("settings")) throw InputError(f.string() + ": key 'settings' is missing");
      CheckSettings(f.string(), j["settings"], s.settings);
      tn::Evaluation e = AsInputError([&] { return EvaluationFromJson(j); });
      if (e.index < 0 || e.index >= static_cast<int>(points.size()) || e.unit != points[e.index]) {
        throw InputError(
            fmt::format("{}: key 'index' = {} is not a point of this search", f.string(), e.index));
      }
      found[e.index] = e;
    }
  }
  std::vector<tn::Evaluation> out;
  for (int i = 0; i < static_cast<int>(points.size()); ++i) {
    if (found.count(i)) {
      out.push_back(found[i]);
    } else {
      missing->push_back(i);
    }
  }
  if (out.empty()) throw InputError("tune: --collect found no result of this search");
  return out;
}

json ScoreJson(const Score& train, const Score& validation) {
  return {{"train_rmse_m", train.rmse_m},
          {"validation_rmse_m", validation.rmse_m},
          {"steer_rate_rms_rad_s", train.steer_rate},
          {"validation_steer_rate_rms_rad_s", validation.steer_rate},
          {"objective", train.objective},
          {"failed_runs", train.failed + validation.failed},
          {"train_runs", train.runs},
          {"validation_runs", validation.runs}};
}

json ParametersJson(const ControllerConfig& c) {
  return {{"q", c.q},
          {"r", c.r},
          {"r_delta", c.r_delta},
          {"dt_s", c.dt_s},
          {"horizon", c.horizon},
          {"max_lateral_accel_mps2", c.max_lateral_accel_mps2}};
}

// Plots and CSVs: the objective over the evaluations, and default vs tuned paths.
void WritePlots(const Setup& s, const std::vector<tn::Evaluation>& evals, double default_objective,
                const Score& d_train, const Score& d_val, const Score& t_train,
                const Score& t_val) {
  const fs::path out(s.args.out);
  std::string csv = "index,objective,best_so_far,failed";
  for (const auto& n : s.space.Names()) csv += "," + n;
  csv += "\n";
  // best_so_far: the best value among the evaluations that did not fail (as
  // BestEvaluation picks); failed: 1 for an evaluation with a failed run (its value
  // includes the penalty).
  double best = std::numeric_limits<double>::infinity();
  int failed = 0;
  for (const auto& e : evals) {
    if (!e.result.failed) best = std::min(best, e.result.value);
    failed += e.result.failed;
    csv += fmt::format("{},{:.9g},{},{}", e.index, e.result.value,
                       std::isfinite(best) ? fmt::format("{:.9g}", best) : "nan",
                       e.result.failed ? 1 : 0);
    for (double v : e.values) csv += fmt::format(",{:.9g}", v);
    csv += "\n";
  }
  const std::string csv_path = (out / "evaluations.csv").string();
  WriteFileAtomic(csv_path, csv);
  std::string note;
  if (!RunGnuplot(fmt::format("set terminal pngcairo size 900,600\nset output out\n"
                              "set datafile separator ','\nset logscale y\nset grid\n"
                              "set key top right\nset xlabel 'evaluation'\n"
                              "set ylabel 'objective (m)'\nset title {}\nplot {} skip 1 using "
                              "1:($4 == 0 ? $2 : 1/0) with points pt 7 ps 0.6 lc rgb '#1f77b4' "
                              "title 'evaluation', '' skip 1 using 1:($4 != 0 ? $2 : 1/0) with "
                              "points pt 2 ps 1.2 lw 2 lc rgb '#ff7f0e' title {}, '' skip 1 "
                              "using 1:3 with steps lw 2 lc rgb '#d62728' title 'best so far', "
                              "{:.9g} with lines dt 2 lw 2 lc rgb '#555555' title "
                              "'default config'\n",
                              GnuplotQuote(fmt::format("{} tuning of {} ({}): {} evaluations, "
                                                       "{} failed",
                                                       s.args.method, s.args.controller,
                                                       s.profile.name, evals.size(), failed)),
                              GnuplotQuote(csv_path),
                              GnuplotQuote(fmt::format("failed run(s), penalized ({})", failed)),
                              default_objective),
                  (out / "objective.png").string(), &note)) {
    fmt::print("note: {}\n", note);
    return;
  }
  auto paths = [&](const std::vector<RunSpec>& runs, const Score& d, const Score& t,
                   const char* set) {
    for (size_t i = 0; i < runs.size(); ++i) {
      const std::string stem =
          fmt::format("{}_{:.1f}", fs::path(runs[i].trajectory).stem().string(), runs[i].speed_mps);
      const std::string dc = (out / "runs" / (stem + "_default.csv")).string();
      const std::string tc = (out / "runs" / (stem + "_tuned.csv")).string();
      vehicle::WriteLoopCsv(dc, d.outcomes[i].loop);
      vehicle::WriteLoopCsv(tc, t.outcomes[i].loop);
      std::string n;
      RunGnuplot(
          PathPlotScript(
              {{fmt::format("default ({:.4f} m)", d.outcomes[i].metrics.rmse_crosstrack_m), dc},
               {fmt::format("tuned ({:.4f} m)", t.outcomes[i].metrics.rmse_crosstrack_m), tc}},
              fmt::format("{} {} at {:.1f} m/s ({}, {} run)", s.args.controller, runs[i].trajectory,
                          runs[i].speed_mps, s.profile.name, set)),
          (out / ("paths_" + stem + ".png")).string(), &n);
    }
  };
  paths(s.train, d_train, t_train, "training");
  paths(s.validation, d_val, t_val, "held-out");
}

int Finish(const Setup& s, const std::vector<tn::Evaluation>& evals, const tn::SearchResult* r,
           double wall_s, const std::vector<int>& missing) {
  const int best = tn::BestEvaluation(evals);
  const tn::Evaluation& b = evals[best];
  const ControllerConfig tuned = ConfigAt(s, b.values);
  fmt::print("best: evaluation {} objective {:.5f}{}\n", b.index, b.result.value,
             b.result.failed ? " (every evaluation failed a run)" : "");
  fmt::print("validating the default and the tuned config on {} training and {} held-out runs\n",
             s.train.size(), s.validation.size());
  const Score d_train = ScoreRuns(s, s.base, s.train, s.threads, true);
  const Score d_val = ScoreRuns(s, s.base, s.validation, s.threads, true);
  const Score t_train = ScoreRuns(s, tuned, s.train, s.threads, true);
  const Score t_val = ScoreRuns(s, tuned, s.validation, s.threads, true);
  MakeOutputDir(s.args.out);
  const fs::path out(s.args.out);
  vehicle::SaveControllerConfig((out / "best.yaml").string(), tuned);
  int failed_evals = 0;
  for (const auto& e : evals) failed_evals += e.result.failed;
  auto gain = [](double before, double after) { return 100.0 * (before - after) / before; };
  json tuned_params;
  for (int i = 0; i < s.space.size(); ++i) tuned_params[s.space.parameters[i].name] = b.values[i];
  // An optimum on a bound of the search space may lie beyond it: say so.
  json at_bounds = json::object();
  const std::vector<double> unit = s.space.ToUnit(b.values);
  for (int i = 0; i < s.space.size(); ++i) {
    if (unit[i] <= 1e-3) at_bounds[s.space.parameters[i].name] = "lower";
    if (unit[i] >= 1.0 - 1e-3) at_bounds[s.space.parameters[i].name] = "upper";
  }
  json j = {{"default", ScoreJson(d_train, d_val)},
            {"tuned", ScoreJson(t_train, t_val)},
            {"evaluations", evals.size()},
            {"failed_evaluations", failed_evals},
            {"wall_s", wall_s},
            {"method", s.args.method},
            {"seed", s.args.seed},
            {"budget", s.args.budget},
            {"threads", s.threads},
            {"controller", s.args.controller},
            {"profile", s.profile.name},
            {"default_config", s.base_file.empty() ? "built-in" : s.base_file},
            {"best_index", b.index},
            {"best_objective", b.result.value},
            {"tuned_parameters", tuned_params},
            {"at_bounds", at_bounds},
            {"parameters", {{"default", ParametersJson(s.base)}, {"tuned", ParametersJson(tuned)}}},
            {"train_gain_percent", gain(d_train.rmse_m, t_train.rmse_m)},
            {"validation_gain_percent", gain(d_val.rmse_m, t_val.rmse_m)},
            {"settings", s.settings}};
  if (r != nullptr) {
    j["reused_evaluations"] = r->reused;
    if (!r->message.empty()) j["stop"] = r->message;
  }
  if (!missing.empty()) j["missing_evaluations"] = missing;
  WriteJsonAtomic((out / "report.json").string(), j);
  WritePlots(s, evals, d_train.objective, d_train, d_val, t_train, t_val);
  fmt::print("{:<8} {:>13} {:>18} {:>14} {:>10} {:>7}\n", "config", "train_rmse_m",
             "validation_rmse_m", "steer_rate_rs", "objective", "failed");
  for (const auto& [name, tr, va] :
       {std::tuple<const char*, const Score&, const Score&>{"default", d_train, d_val},
        {"tuned", t_train, t_val}}) {
    fmt::print("{:<8} {:>13.4f} {:>18.4f} {:>14.3f} {:>10.5f} {:>7}\n", name, tr.rmse_m, va.rmse_m,
               tr.steer_rate, tr.objective, tr.failed + va.failed);
  }
  fmt::print(
      "held-out cross-track RMSE {:+.1f} % (training {:+.1f} %); {} evaluations ({} failed) in "
      "{}\nwrote {}/best.yaml, report.json, evaluations.jsonl, evaluations.csv, objective.png, "
      "paths_*.png\n",
      -gain(d_val.rmse_m, t_val.rmse_m), -gain(d_train.rmse_m, t_train.rmse_m), evals.size(),
      failed_evals, Duration(wall_s), s.args.out);
  if (!at_bounds.empty()) {
    std::string list;
    for (const auto& [name, side] : at_bounds.items()) {
      list += (list.empty() ? "" : ", ") + name + " (" + side.get<std::string>() + ")";
    }
    fmt::print(
        "note: the tuned point is on the bounds of the search space in {}: a wider --space "
        "may do better\n",
        list);
  }
  return 0;
}

int RunTune(const TuneArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.emit_jobs.empty() && !a.collect.empty()) {
    throw InputError("tune: --emit-jobs and --collect exclude each other");
  }
  if (a.job >= 0 && (!a.emit_jobs.empty() || !a.collect.empty() || a.resume)) {
    throw InputError("tune: --job runs one evaluation: no --emit-jobs, --collect or --resume");
  }
  const Setup s = MakeSetup(a);
  if (a.job >= 0) return RunJob(s);
  if (!a.emit_jobs.empty()) return EmitJobs(s);
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  const fs::path out(a.out);
  if (!a.collect.empty()) {
    std::vector<int> missing;
    const std::vector<tn::Evaluation> evals = Collect(s, &missing);
    fmt::print("collected {} of {} evaluations", evals.size(), evals.size() + missing.size());
    if (!missing.empty()) fmt::print(" (missing: {})", fmt::join(missing, ", "));
    fmt::print("\n");
    std::string lines;
    for (const auto& e : evals) lines += EvaluationJson(s.space, e).dump() + "\n";
    MakeOutputDir(out);
    WriteFileAtomic((out / "evaluations.jsonl").string(), lines);
    return Finish(s, evals, nullptr, elapsed(), missing);
  }

  const std::string log = (out / "evaluations.jsonl").string();
  const std::string settings = (out / "settings.json").string();
  std::vector<tn::Evaluation> previous;
  if (fs::exists(log)) {
    if (!a.resume) {
      throw InputError(log + " exists: pass --resume to continue that tuning, or another --out");
    }
    AsInputError([&] { text::RequireRegularFile(settings); });
    std::ifstream in(settings);
    json saved;
    try {
      saved = json::parse(in);
    } catch (const std::exception& e) {
      throw InputError(settings +
                       ": cannot read the settings of the tuning to resume: " + e.what());
    }
    CheckSettings(settings, saved, s.settings);
    previous = ReadEvaluations(log);
    fmt::print("resuming: {} evaluations in {}\n", previous.size(), log);
  }
  MakeOutputDir(out);
  WriteJsonAtomic(settings, s.settings);
  std::ofstream append(log, std::ios::app);
  if (!append) throw std::runtime_error(log + ": cannot open for appending");
  fmt::print(
      "tuning {} on the {} profile: {} parameters ({}), {} training runs, method {}, "
      "budget {}, seed {}, {} thread(s)\n",
      a.controller, s.profile.name, s.space.size(), fmt::join(s.space.Names(), ", "),
      s.train.size(), a.method, a.budget, a.seed, s.threads);
  tn::SearchResult r;
  {
    Progress progress(a.budget);
    r = AsInputError([&] {
      return tn::RunSearch(
          s.space, s.search,
          [&s](const std::vector<double>& v, uint64_t, int) { return Evaluate(s, v); }, previous,
          [&](const tn::Evaluation& e, const tn::SearchProgress& p) {
            append << EvaluationJson(s.space, e).dump() << "\n" << std::flush;
            progress.Update(e, p);
          });
    });
  }
  if (!r.message.empty()) fmt::print("NLopt stopped: {}\n", r.message);
  return Finish(s, r.evaluations, &r, elapsed(), {});
}

}  // namespace

void AddTuneCommand(CLI::App& app, Action* action) {
  auto a = std::make_shared<TuneArgs>();
  CLI::App* t = app.add_subcommand(
      "tune", "Tune a tracking controller in closed-loop simulation (B6; docs/tuning.md)");
  t->add_option("--controller", a->controller, "mpc | agmpc | agmpc_nlp")
      ->capture_default_str()
      ->check(CLI::IsMember(kControllerNames));
  t->add_option("--train", a->train, "Training trajectories: lemniscate, square, circle, CSV")
      ->delimiter(',')
      ->capture_default_str();
  t->add_option("--profile", a->profile, "ideal | realistic | a profile YAML")
      ->capture_default_str();
  t->add_option("--speeds", a->speeds, "Training speeds (m/s)")
      ->delimiter(',')
      ->capture_default_str();
  t->add_option("--params", a->params, "Parameter groups: Q, R, Rdelta, dt, horizon, alat")
      ->delimiter(',')
      ->capture_default_str();
  t->add_option("--method", a->method,
                "grid | random | nlopt:<bobyqa|cobyla|neldermead|sbplx|crs2|direct|isres>")
      ->capture_default_str();
  t->add_option("--budget", a->budget, "Evaluations at most")->capture_default_str();
  t->add_option("--seed", a->seed, "Seed of the random points, NLopt and the feedback noise")
      ->capture_default_str();
  t->add_option("--space", a->space, "Search-space YAML (bounds per group)")->capture_default_str();
  t->add_option("--config", a->config,
                "Default controller YAML (default: data/configs/tracking_realistic.yaml for "
                "the realistic profile, the built-in defaults otherwise)");
  t->add_option("--vehicle", a->vehicle, "Vehicle YAML")->capture_default_str();
  t->add_option("--validate", a->validate, "Held-out trajectories")
      ->delimiter(',')
      ->capture_default_str();
  t->add_option("--validate-speeds", a->validate_speeds,
                "Held-out speeds (m/s; with the training trajectories too)")
      ->delimiter(',')
      ->capture_default_str();
  t->add_option("--smoothness-weight", a->smoothness_weight,
                "Objective weight of the mean steering-rate RMS (m per rad/s)")
      ->capture_default_str();
  t->add_option("--failure-penalty", a->failure_penalty_m,
                "Objective penalty per failed run (m, added to its RMSE)")
      ->capture_default_str();
  t->add_option("--threads", a->threads, "Threads (0: the machine's cores)")->capture_default_str();
  t->add_flag("--resume", a->resume, "Continue the tuning in --out from its evaluations.jsonl");
  t->add_option("--out", a->out, "Output folder")->capture_default_str();
  t->add_option("--emit-jobs", a->emit_jobs,
                "Write one command per evaluation (JSON lines) for a scheduler, then stop");
  t->add_option("--collect", a->collect, "Merge the job results in these folders into --out");
  t->add_option("--job", a->job, "Run only evaluation I of a grid/random search (for --emit-jobs)");
  t->add_option("--job-out", a->job_out, "Result JSON of --job");
  t->callback([action, a] { *action = [a] { return RunTune(*a); }; });
}

}  // namespace strnav::app
