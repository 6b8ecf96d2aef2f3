#include "track_commands.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "output.h"
#include "plot.h"
#include "stats.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
using vehicle::ControllerConfig;
using vehicle::LoopResult;
using vehicle::Profile;
using vehicle::ReferenceTrajectory;

struct TrackArgs {
  std::string controller = "agmpc";
  std::string trajectory = "lemniscate";
  double speed_mps = 1.1;
  std::string profile = "ideal";
  std::string config;
  std::string vehicle = DataFile("configs/vehicle.yaml");
  std::string indexing;
  bool delay_compensation = false;
  double catch_up_mps = -1.0;  // < 0: off
  double crawl_mps = 0.0;      // 0: off
  uint64_t seed = 1;
  std::string out = "out/track";
};

}  // namespace

vehicle::ClosedLoopOptions LoopOptions(const std::string& vehicle_file, uint64_t seed) {
  vehicle::ClosedLoopOptions o;
  o.control_rate_hz =
      AsInputError([&] { return vehicle::LoadVehicleConfig(vehicle_file); }).control_rate_hz;
  o.sim_rate_hz = 20.0 * o.control_rate_hz;
  o.seed = seed;
  return o;
}

std::string PathPlotScript(const std::vector<std::pair<std::string, std::string>>& runs,
                           const std::string& title) {
  std::string s =
      "set terminal pngcairo size 900,800\nset output out\nset datafile separator ','\n"
      "set size ratio -1\nset key outside bottom center horizontal\nset grid\n"
      "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset title " +
      GnuplotQuote(title) + "\nplot " + GnuplotQuote(runs.front().second) +
      " skip 1 using 8:9 with lines lw 3 lc rgb '#999999' title 'reference'";
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  for (size_t i = 0; i < runs.size(); ++i) {
    s += ", " + GnuplotQuote(runs[i].second) + " skip 1 using 2:3 with lines lw 2 lc rgb '" +
         colors[i % 4] + "' title " + GnuplotQuote(runs[i].first);
  }
  return s + "\n";
}

namespace {

int RunTrack(const TrackArgs& a) {
  const Profile profile = LoadProfileByName(a.profile);
  // The realistic profile's controllers are tuned in their own file (as in tune and
  // bench tracking); the built-in defaults are the ideal profile's.
  const std::string config = !a.config.empty()          ? a.config
                             : a.profile == "realistic" ? DataFile(kRealisticConfig)
                                                        : "";
  ControllerConfig c =
      MakeControllerConfig(a.vehicle, config, a.controller, profile, a.delay_compensation);
  if (!a.indexing.empty()) {
    c = AsInputError([&] {
      return vehicle::ControllerConfigSchema().Parse("indexing: " + a.indexing, "--indexing", c);
    });
  }
  AsInputError([&] {
    vehicle::ValidateControllerConfig(c);
    return 0;
  });
  const ReferenceTrajectory ref = AsInputError(
      [&] { return vehicle::MakeReference(a.trajectory, a.speed_mps, kReferenceStep); });
  auto controller = AsInputError([&] { return vehicle::CreateController(c); });
  vehicle::ClosedLoopOptions lo = LoopOptions(a.vehicle, a.seed);
  lo.limits.catch_up_mps = a.catch_up_mps;
  lo.limits.crawl_mps = a.crawl_mps;
  const LoopResult r = vehicle::RunClosedLoop(ref, *controller, profile, c.vehicle, lo);
  MakeOutputDir(a.out);
  const std::string csv = (fs::path(a.out) / "track.csv").string();
  vehicle::WriteLoopCsv(csv, r);
  nlohmann::json j = LoopMetricsJson(r.metrics);
  const std::string name = vehicle::ToString(c.controller);
  j["controller"] = name;
  j["trajectory"] = ref.name();
  if (c.steer_calibration_s > 0.0) {
    const vehicle::SteerCalibration k = controller->steer_calibration();
    j["steer_calibration"] = {
        {"gain", k.gain}, {"offset_rad", k.offset_rad}, {"windows", k.windows}};
  }
  j["speed_mps"] = a.speed_mps;
  j["profile"] = profile.name;
  j["seed"] = a.seed;
  j["delay_compensation"] = c.delay_compensation;
  j["indexing"] = vehicle::ToString(c.indexing);
  j["catch_up_mps"] = lo.limits.catch_up_mps >= 0.0 ? nlohmann::json(lo.limits.catch_up_mps)
                                                    : nlohmann::json(nullptr);
  j["crawl_mps"] =
      lo.limits.crawl_mps > 0.0 ? nlohmann::json(lo.limits.crawl_mps) : nlohmann::json(nullptr);
  const std::string json = (fs::path(a.out) / "summary.json").string();
  WriteJsonAtomic(json, j);
  std::string note;
  const std::string png = (fs::path(a.out) / "track.png").string();
  const bool drew =
      RunGnuplot(PathPlotScript({{name, csv}}, fmt::format("{} on {} at {} m/s ({})", name,
                                                           ref.name(), a.speed_mps, profile.name)),
                 png, &note);
  const auto& m = r.metrics;
  fmt::print(
      "{} on {} at {:.2f} m/s, {} profile: cross-track RMSE {:.4f} m (max {:.4f}), position "
      "RMSE {:.4f} m, heading RMSE {:.4f} rad, steer rate RMS {:.3f} rad/s\n"
      "solve median {:.1f} us, p99 {:.1f} us, max {:.1f} us; fallbacks {}; {}\n"
      "wrote {}, {}{}\n",
      name, ref.name(), a.speed_mps, profile.name, m.rmse_crosstrack_m, m.max_crosstrack_m,
      m.rmse_position_m, m.rmse_heading_rad, m.steer_rate_rms_rad_s, m.solve.median_us,
      m.solve.p99_us, m.solve.max_us, m.fallbacks,
      m.completed ? "completed" : "NOT completed: " + m.failure, csv, json, drew ? ", " + png : "");
  if (!drew) fmt::print("note: {}\n", note);
  return m.completed ? 0 : 1;
}

struct BenchTrackingArgs {
  std::vector<std::string> controllers = kControllerNames;
  std::string vehicle = DataFile("configs/vehicle.yaml");
  std::string ideal_config;  // empty: the built-in defaults
  std::string realistic_config = DataFile(kRealisticConfig);
  bool ablation = true;
  uint64_t seed = 1;
  /// Noise seeds of each row with noisy feedback (seed, seed + 1, ...): the row's
  /// metrics are the medians over them (vehicle::RunClosedLoopSeeds).
  int seeds = 1;
  std::string json;
  std::string out = "out/bench_tracking";
  /// `strnav tune` output folders: DIR/best.yaml replaces realistic_config for the
  /// realistic rows of the controller it was tuned for.
  std::vector<std::string> tuned;
};

}  // namespace

std::map<std::string, std::string> TunedConfigs(const std::vector<std::string>& dirs) {
  std::map<std::string, std::string> tuned;
  for (const std::string& dir : dirs) {
    const std::string file = (fs::path(dir) / "best.yaml").string();
    const std::string c = vehicle::ToString(
        AsInputError([&] { return vehicle::LoadControllerConfig(file); }).controller);
    if (!tuned.emplace(c, file).second) {
      throw InputError("--tuned gives two configs for '" + c + "'");
    }
  }
  return tuned;
}

void RequireControllerNames(const std::vector<std::string>& names, const std::string& command) {
  for (const auto& c : names) {
    if (std::find(kControllerNames.begin(), kControllerNames.end(), c) == kControllerNames.end()) {
      throw InputError(command + ": unknown controller '" + c + "'");
    }
  }
}

namespace {

struct Row {
  std::string profile, trajectory, controller, variant;
  double speed = 0.0;
  vehicle::LoopMetrics metrics;  ///< over the seeds (vehicle::SeedSweep::median)
  std::vector<double> rmse_crosstrack_per_seed;
  std::string csv;
  std::vector<double> solve_us;  ///< the first seed's (the box plot)
};

// The seeds a row of `profile` runs: noise-free feedback gives the same run for every
// seed, so it runs once.
int SeedsFor(const BenchTrackingArgs& a, const Profile& profile) {
  return profile.feedback.source == vehicle::FeedbackParams::Source::kNoisyTruth ? a.seeds : 1;
}

Row RunRow(const BenchTrackingArgs& a, const Profile& profile, const std::string& config_file,
           const std::string& trajectory, double speed, const std::string& controller,
           const std::string& variant, const std::string& out_dir) {
  ControllerConfig c = MakeControllerConfig(a.vehicle, config_file, controller, profile, false);
  // Ablation variants: "plain" is the paper's formulation (no delay compensation,
  // time indexing, no slip model); the others change one thing of the config.
  if (variant == "plain") {
    c.delay_compensation = false;
    c.indexing = vehicle::Indexing::kTime;
    c.slip_coefficient_s2pm = 0.0;
  } else if (variant == "delay_compensation") {
    c.delay_compensation = true;
    c.delay_s = profile.plant.delay_s;
    c.indexing = vehicle::Indexing::kTime;
  } else if (variant == "spatial") {
    c.delay_compensation = false;
    c.indexing = vehicle::Indexing::kSpatial;
  } else if (variant == "delay_compensation+spatial") {
    c.delay_compensation = true;
    c.delay_s = profile.plant.delay_s;
    c.indexing = vehicle::Indexing::kSpatial;
  } else if (variant == "euler") {
    c.discretization = vehicle::Discretization::kEuler;
  } else if (variant == "no_slip_model") {
    c.slip_coefficient_s2pm = 0.0;
  }
  const ReferenceTrajectory ref = vehicle::MakeReference(trajectory, speed, kReferenceStep);
  auto ctrl = vehicle::CreateController(c);
  const vehicle::SeedSweep sweep = vehicle::RunClosedLoopSeeds(
      ref, *ctrl, profile, c.vehicle, LoopOptions(a.vehicle, a.seed), SeedsFor(a, profile));
  const LoopResult& r = sweep.first;
  Row row{profile.name, trajectory, controller, variant, speed, sweep.median, {}, "", {}};
  for (const auto& m : sweep.per_seed) row.rmse_crosstrack_per_seed.push_back(m.rmse_crosstrack_m);
  row.csv =
      (fs::path(out_dir) / fmt::format("{}_{}_{:.1f}_{}{}.csv", profile.name, trajectory, speed,
                                       controller, variant.empty() ? "" : "_" + variant))
          .string();
  vehicle::WriteLoopCsv(row.csv, r);
  for (const auto& smp : r.samples) {
    if (smp.command.source == vehicle::CommandSource::kOptimal) {
      row.solve_us.push_back(smp.command.solve_time_s * 1e6);
    }
  }
  return row;
}

nlohmann::json RowJson(const Row& r) {
  nlohmann::json row = LoopMetricsJson(r.metrics);
  row["profile"] = r.profile;
  row["trajectory"] = r.trajectory;
  row["speed_mps"] = r.speed;
  row["controller"] = r.controller;
  if (!r.variant.empty()) row["variant"] = r.variant;
  row["seeds"] = r.rmse_crosstrack_per_seed.size();
  row["rmse_crosstrack_m_per_seed"] = r.rmse_crosstrack_per_seed;
  return row;
}

// The paired comparison of each controller with mpc on the rows run over several seeds
// (the same seed is the same noise realisation): JSON entries, and a table printed.
nlohmann::json PairedJson(const BenchTrackingArgs& a, const std::vector<Row>& rows) {
  nlohmann::json paired = nlohmann::json::array();
  bool header = false;
  for (const Row& base : rows) {
    if (base.controller != "mpc" || base.profile != "realistic") continue;
    for (const Row& r : rows) {
      if (r.controller == "mpc" || r.profile != base.profile || r.trajectory != base.trajectory ||
          r.speed != base.speed) {
        continue;
      }
      const vehicle::PairedRatios p =
          vehicle::CompareSeedBySeed(base.rmse_crosstrack_per_seed, r.rmse_crosstrack_per_seed);
      paired.push_back({{"profile", r.profile},
                        {"trajectory", r.trajectory},
                        {"speed_mps", r.speed},
                        {"controller", r.controller},
                        {"baseline", base.controller},
                        {"seeds", p.ratio_per_seed.size()},
                        {"first_seed", a.seed},
                        {"ratio_per_seed", p.ratio_per_seed},
                        {"ratio_median", p.median},
                        {"ratio_min", p.min},
                        {"ratio_max", p.max},
                        {"wins", p.wins},
                        {"completed", r.metrics.completed && base.metrics.completed}});
      if (a.seeds == 1) continue;
      if (!header) {
        fmt::print("\npaired over seeds {}..{} (cross-track RMSE controller / mpc, same noise):\n",
                   a.seed, a.seed + a.seeds - 1);
        fmt::print("{:<11} {:>5} {:<10} {:>9} {:>9} {:>9} {:>9} {:>6}\n", "trajectory", "speed",
                   "controller", "mpc_med", "ctrl_med", "ratio_med", "min", "max", "wins");
        header = true;
      }
      fmt::print("{:<11} {:>5.1f} {:<10} {:>9.4f} {:>9.4f} {:>9.3f} {:>9.3f} {:>9.3f} {:>3}/{}\n",
                 r.trajectory, r.speed, r.controller, base.metrics.rmse_crosstrack_m,
                 r.metrics.rmse_crosstrack_m, p.median, p.min, p.max, p.wins,
                 p.ratio_per_seed.size());
    }
  }
  return paired;
}

int RunBenchTracking(const BenchTrackingArgs& a) {
  if (a.seeds < 1 || a.seeds > vehicle::kMaxNoiseSeeds) {
    throw InputError(fmt::format("bench tracking: --seeds must be in [1, {}], got {}",
                                 vehicle::kMaxNoiseSeeds, a.seeds));
  }
  RequireControllerNames(a.controllers, "bench tracking");
  const std::map<std::string, std::string> tuned = TunedConfigs(a.tuned);
  MakeOutputDir(a.out);
  const Profile ideal = LoadProfileByName("ideal"), realistic = LoadProfileByName("realistic");
  struct Case {
    const Profile* profile;
    std::string config, trajectory;
    double speed;
  };
  std::vector<Case> cases;
  for (const char* tr : {"lemniscate", "square"})
    cases.push_back({&ideal, a.ideal_config, tr, 1.1});
  for (double sp : {0.6, 1.1, 1.5}) {
    for (const char* tr : {"lemniscate", "square"}) {
      cases.push_back({&realistic, a.realistic_config, tr, sp});
    }
  }
  std::vector<Row> rows;
  if (a.seeds > 1) {
    fmt::print(
        "realistic rows: medians over the noise seeds {}..{} (ideal rows: noise-free, run "
        "once)\n",
        a.seed, a.seed + a.seeds - 1);
  }
  fmt::print("{:<10} {:<11} {:>5} {:<10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {}\n", "profile",
             "trajectory", "speed", "controller", "xtrack_m", "pos_m", "head_rad", "max_xt_m",
             "steer_rs", "med_us", "p99_us", "completed");
  auto print_row = [](const Row& r) {
    const auto& m = r.metrics;
    fmt::print(
        "{:<10} {:<11} {:>5.1f} {:<10} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.3f} {:>9.1f} "
        "{:>9.1f} {}{}\n",
        r.profile, r.trajectory, r.speed, r.controller + (r.variant.empty() ? "" : "/" + r.variant),
        m.rmse_crosstrack_m, m.rmse_position_m, m.rmse_heading_rad, m.max_crosstrack_m,
        m.steer_rate_rms_rad_s, m.solve.median_us, m.solve.p99_us, m.completed ? "yes" : "NO",
        m.fallbacks ? fmt::format(" ({} fallbacks)", m.fallbacks) : "");
  };
  for (const Case& cs : cases) {
    std::vector<std::pair<std::string, std::string>> runs;
    for (const auto& c : a.controllers) {
      const auto t = tuned.find(c);
      const bool use_tuned = cs.profile == &realistic && t != tuned.end();
      rows.push_back(RunRow(a, *cs.profile, use_tuned ? t->second : cs.config, cs.trajectory,
                            cs.speed, c, "", a.out));
      print_row(rows.back());
      runs.push_back({c, rows.back().csv});
    }
    std::string note;
    const std::string png = (fs::path(a.out) / fmt::format("{}_{}_{:.1f}.png", cs.profile->name,
                                                           cs.trajectory, cs.speed))
                                .string();
    if (!RunGnuplot(PathPlotScript(runs, fmt::format("{} at {:.1f} m/s ({})", cs.trajectory,
                                                     cs.speed, cs.profile->name)),
                    png, &note)) {
      fmt::print("note: {}\n", note);
    }
  }
  nlohmann::json j;
  j["rows"] = nlohmann::json::array();
  std::string box_csv = "controller,solve_us\n";
  for (const Row& r : rows) {
    j["rows"].push_back(RowJson(r));
    for (double us : r.solve_us) box_csv += fmt::format("{},{:.2f}\n", r.controller, us);
  }
  j["paired"] = PairedJson(a, rows);
  // Solve-time box plot over every row (the paper's runtime figure).
  const std::string box_data = (fs::path(a.out) / "solve_times.csv").string();
  WriteFileAtomic(box_data, box_csv);
  std::string note;
  if (!RunGnuplot("set terminal pngcairo size 800,600\nset output out\nset datafile separator ','\n"
                  "set style data boxplot\nset style boxplot outliers pointtype 7\n"
                  "set style fill solid 0.4\nset logscale y\nset grid y\nset key off\n"
                  "set ylabel 'solve time per control step [us]'\nset title 'solver time (30 Hz "
                  "loop = 33333 us)'\nplot " +
                      GnuplotQuote(box_data) + " skip 1 using (1):2:(0.5):1\n",
                  (fs::path(a.out) / "solve_times.png").string(), &note)) {
    fmt::print("note: {}\n", note);
  }
  // Ablation: the paper's plain formulation against each addition.
  if (a.ablation) {
    fmt::print("\nablation (agmpc):\n");
    j["ablation"] = nlohmann::json::array();
    std::vector<Row> ab;
    for (const char* tr : {"lemniscate", "square"}) {
      for (const char* v : {"plain", "delay_compensation", "spatial", "delay_compensation+spatial",
                            "no_slip_model"}) {
        ab.push_back(RunRow(a, realistic, a.realistic_config, tr, 1.1, "agmpc", v, a.out));
      }
      for (const char* v : {"euler", "exact"}) {
        ab.push_back(RunRow(a, ideal, a.ideal_config, tr, 1.1, "agmpc", v, a.out));
      }
    }
    for (const Row& r : ab) {
      print_row(r);
      j["ablation"].push_back(RowJson(r));
    }
  }
  j["seed"] = a.seed;
  j["seeds"] = a.seeds;
  j["realistic_config"] = a.realistic_config;
  for (const auto& [c, file] : tuned) j["tuned"][c] = file;
  if (!a.json.empty()) {
    WriteJsonAtomic(a.json, j);
    fmt::print("wrote {}\n", a.json);
  }
  fmt::print("wrote the runs (CSV) and plots (PNG) to {}\n", a.out);
  return 0;
}

}  // namespace

Profile LoadProfileByName(const std::string& name) {
  const std::string path =
      name == "ideal" || name == "realistic" ? DataFile("configs/profile_" + name + ".yaml") : name;
  return AsInputError([&] { return vehicle::LoadProfile(path); });
}

ControllerConfig MakeControllerConfig(const std::string& vehicle_file,
                                      const std::string& config_file, const std::string& controller,
                                      const Profile& profile, bool delay_compensation) {
  const vehicle::VehicleConfig v =
      AsInputError([&] { return vehicle::LoadVehicleConfig(vehicle_file); });
  ControllerConfig c;
  c.vehicle = v.ackermann;
  c.horizon = v.mpc_horizon;
  c.wall_clock_budget = false;  // simulations are reproducible (a config may say true)
  if (!config_file.empty()) {
    c = AsInputError([&] { return vehicle::LoadControllerConfig(config_file, c); });
  }
  if (!controller.empty()) {
    c.controller = AsInputError([&] { return vehicle::ControllerKindFromName(controller); });
  }
  if (delay_compensation) {
    c.delay_compensation = true;
    if (c.delay_s == 0.0) c.delay_s = profile.plant.delay_s;
  }
  return c;
}

nlohmann::json LoopMetricsJson(const vehicle::LoopMetrics& m) {
  return {{"rmse_crosstrack_m", m.rmse_crosstrack_m},
          {"rmse_position_m", m.rmse_position_m},
          {"rmse_heading_rad", m.rmse_heading_rad},
          {"max_crosstrack_m", m.max_crosstrack_m},
          {"steer_rate_rms_rad_s", m.steer_rate_rms_rad_s},
          {"solve_us",
           {{"median", m.solve.median_us},
            {"p99", m.solve.p99_us},
            {"max", m.solve.max_us},
            {"median_iterations", m.solve.median_iterations},
            {"mean_iterations", m.solve.mean_iterations}}},
          {"completed", m.completed},
          {"fallbacks", m.fallbacks},
          {"bound_violations", m.bound_violations},
          {"failure", m.failure},
          {"wall_s", m.wall_s}};
}

void AddTrackCommands(CLI::App& app, CLI::App& bench, Action* action) {
  auto a = std::make_shared<TrackArgs>();
  CLI::App* t = app.add_subcommand("track", "Track a reference in the simulator (one closed loop)");
  t->add_option("--controller", a->controller, "mpc | agmpc | agmpc_nlp")
      ->capture_default_str()
      ->check(CLI::IsMember(kControllerNames));
  t->add_option("--trajectory", a->trajectory,
                "lemniscate | square | circle | CSV (t,x,y,yaw,v,omega)")
      ->capture_default_str();
  t->add_option("--speed", a->speed_mps, "Speed of the generated references (m/s)")
      ->capture_default_str()
      ->check(Within(0.01, 100.0, "m/s"));
  t->add_option("--profile", a->profile, "ideal | realistic | a profile YAML")
      ->capture_default_str();
  t->add_option("--config", a->config,
                "Controller YAML (weights, horizon, solver, ...); default: "
                "data/configs/tracking_realistic.yaml for --profile realistic, the built-in "
                "defaults otherwise");
  t->add_option("--vehicle", a->vehicle, "Vehicle YAML")->capture_default_str();
  t->add_flag("--delay-compensation", a->delay_compensation,
              "Predict over the profile's command delay before solving");
  t->add_option("--indexing", a->indexing, "time (the paper) | spatial")
      ->check(CLI::IsMember({"time", "spatial"}));
  t->add_option("--catch-up", a->catch_up_mps,
                "Command layer (off by default; the missions use 0.15): cap the commanded speed "
                "at the reference's speed where the robot is plus this (m/s)")
      ->check(CLI::NonNegativeNumber);
  t->add_option("--crawl", a->crawl_mps,
                "Command layer (off by default; the missions use 0.1): below this commanded "
                "speed steer by pure pursuit 1 m ahead on the path (m/s)")
      ->check(CLI::NonNegativeNumber);
  t->add_option("--seed", a->seed, "Seed of the feedback noise")->capture_default_str();
  t->add_option("--out", a->out, "Output folder (track.csv, summary.json, track.png)")
      ->capture_default_str();
  t->callback([action, a] { *action = [a] { return RunTrack(*a); }; });

  auto b = std::make_shared<BenchTrackingArgs>();
  CLI::App* bt =
      bench.add_subcommand("tracking", "B3: every profile, trajectory, speed, controller");
  bt->add_option("--controllers", b->controllers, "Controllers to run")
      ->delimiter(',')
      ->capture_default_str();
  bt->add_option("--vehicle", b->vehicle, "Vehicle YAML")->capture_default_str();
  bt->add_option("--ideal-config", b->ideal_config, "Controller YAML for the ideal rows");
  bt->add_option("--realistic-config", b->realistic_config,
                 "Controller YAML for the realistic rows")
      ->capture_default_str();
  bt->add_flag("--ablation,!--no-ablation", b->ablation,
               "Also run agmpc's ablation (delay compensation, spatial indexing, discretization)")
      ->capture_default_str();
  bt->add_option("--tuned", b->tuned,
                 "strnav tune output folders (DIR_mpc,DIR_agmpc): DIR/best.yaml for the "
                 "realistic rows of its controller")
      ->delimiter(',');
  bt->add_option("--seed", b->seed, "Seed of the feedback noise (the first one with --seeds)")
      ->capture_default_str();
  bt->add_option("--seeds", b->seeds,
                 "Noise seeds per realistic row (seed, seed+1, ..., seed+N-1; 1..1000): the row's "
                 "metrics are the medians over them, solve_us the statistics of all their solves "
                 "pooled, completed only if every seed completed; the JSON's 'paired' block has "
                 "each controller's per-seed cross-track ratio to mpc. The ideal rows are "
                 "noise-free and run once; CSVs and plots are the first seed's")
      ->capture_default_str();
  bt->add_option("--json", b->json, "Write the figures as JSON");
  bt->add_option("--out", b->out, "Folder for the runs (CSV) and plots (PNG)")
      ->capture_default_str();
  bt->callback([action, b] { *action = [b] { return RunBenchTracking(*b); }; });
}

}  // namespace strnav::app
