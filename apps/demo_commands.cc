#include "demo_commands.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mission_runner.h"
#include "output.h"
#include "stats.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/map_render.h"
#include "strnav/planning/queries.h"
#include "track_commands.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;

void AddMissionOptions(CLI::App* c, MissionArgs* a) {
  c->add_option("--controller", a->controller, "mpc | agmpc | agmpc_nlp")
      ->capture_default_str()
      ->check(CLI::IsMember(kControllerNames));
  c->add_option("--profile", a->profile, "ideal | realistic | a profile YAML")
      ->capture_default_str();
  c->add_option("--config", a->config, "Controller YAML (default: the realistic-profile one)");
  c->add_option("--vehicle", a->vehicle, "Vehicle YAML")->capture_default_str();
  c->add_option("--speed", a->speed_mps, "Cruise speed (m/s)")
      ->capture_default_str()
      ->check(Within(0.01, 100.0, "m/s"));
  c->add_option("--obstacles-per-leg", a->obstacles_per_leg, "Pedestrians crossing each leg")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
  c->add_option("--margin", a->margin_m, "Planned clearance beyond the half-width D_s (m)")
      ->capture_default_str()
      ->check(Within(0.0, 10.0, "m"));
  c->add_option("--localization", a->localization,
                "estimator (EKF + scan-to-map on the simulated sensors) | feedback (the "
                "profile's noisy true pose)")
      ->capture_default_str()
      ->check(CLI::IsMember({"estimator", "feedback"}));
  c->add_option("--scan-odometry-every", a->scan_odometry_every,
                "The estimator's scan odometry matches every k-th LiDAR scan to the k-th "
                "before it")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  c->add_option("--seed", a->seed, "Seed (noise, pedestrians, missions)")->capture_default_str();
}

std::string LocalizationLabel(const MissionSpec& m) {
  if (m.localization == Localization::kFeedback)
    return "the profile's feedback (true pose + noise)";
  return "dual layer: EKF (wheel odometry + IMU) + scan-to-map on the map";
}

}  // namespace

MissionSpec BaseSpec(const MissionArgs& a) {
  MissionSpec m;
  m.vehicle = LoadVehicleFile(a.vehicle);
  m.profile = LoadProfileByName(a.profile);
  std::string config = a.config;
  if (config.empty() && m.profile.name == "realistic") {
    config = DataFile(kRealisticConfig);
  }
  m.controller = MakeControllerConfig(a.vehicle, config, a.controller, m.profile, false);
  AsInputError([&] {  // fail early on a bad controller config or solver name
    vehicle::CreateController(m.controller);
    return 0;
  });
  if (!(a.speed_mps > 0.0) || a.speed_mps > m.vehicle.ackermann.max_speed_mps) {
    throw InputError("--speed must be in (0, max_speed_mps]");
  }
  m.speed_mps = a.speed_mps;
  m.obstacles_per_leg = a.obstacles_per_leg;
  m.margin_m = a.margin_m;
  m.localization =
      a.localization == "feedback" ? Localization::kFeedback : Localization::kEstimator;
  m.scan_odometry_every = a.scan_odometry_every;
  m.seed = a.seed;
  return m;
}

int RunDemo(const DemoArgs& a, const NavigatorFactory& navigator) {
  const planning::OccupancyGrid raw = LoadMapFile(a.map);
  MissionSpec m = BaseSpec(a);
  const vehicle::Profile& profile = m.profile;
  const std::vector<double> start = ParsePose(a.start, "start");
  for (const auto& g : a.goals) {
    const auto v = ParsePose(g, "goals");
    m.goals.push_back({v[0], v[1]});
  }
  if (m.goals.empty()) throw InputError("--goals: at least one goal");
  for (const std::string& f : a.faults) m.faults.push_back(ParseFault(f));
  for (const Fault& f : m.faults) {
    if (f.kind == FaultKind::kSolverFailure &&
        m.controller.controller == vehicle::ControllerKind::kAgmpcNlp)
      throw InputError("--fault solver_failure: needs a QP controller (mpc or agmpc)");
    if (f.kind == FaultKind::kBlockedGoal && f.goal > static_cast<int>(m.goals.size()))
      throw InputError(
          fmt::format("--fault blocked_goal@{}: there are {} goals", f.goal, m.goals.size()));
  }
  const navigation::NavigationMap map(raw, m.vehicle.half_width_m + a.margin_m);
  if (BlockedOn(map.inflated(), {start[0], start[1]})) {
    throw InputError(
        fmt::format("--start {}: inside an (inflated) obstacle or outside the map", a.start));
  }
  m.map = &map;
  m.start = {start[0], start[1], start.size() > 2 ? start[2] : 0.0};
  m.record_bag = a.record;
  m.navigator = navigator;
  MakeOutputDir(a.out);
  fmt::print("strnav demo: {} goals on {} ({} profile, {} at {:.1f} m/s, seed {})\n",
             m.goals.size(), a.map, profile.name, vehicle::ToString(m.controller.controller),
             a.speed_mps, a.seed);
  fmt::print("  localization: {}\n", LocalizationLabel(m));
  const MissionResult r = RunMission(m);

  nlohmann::json j;
  j["goals_total"] = r.goals;
  j["goals_reached"] = r.reached;
  j["collisions"] = r.collisions();
  j["collision_ticks"] = {{"map", r.map_contacts.ticks},
                          {"moving_obstacles", r.pedestrian_contacts.ticks}};
  // Figures with nothing to measure are null, not NaN or a sentinel.
  const auto measured = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
  };
  j["min_clearance_m"] = measured(r.min_clearance);
  j["min_obstacle_distance_m"] = measured(r.min_obstacle);
  j["rmse_crosstrack_m"] = measured(r.xt_rmse);
  j["localization_ate_m"] = measured(r.ate);
  j["localization"] = LocalizationLabel(m);
  j["localization_losses"] = r.localization_losses;
  j["solve_us"] = {
      {"median", Percentile(r.solve_us, 0.5)},
      {"p99", Percentile(r.solve_us, 0.99)},
      {"max", r.solve_us.empty() ? 0.0 : *std::max_element(r.solve_us.begin(), r.solve_us.end())}};
  j["controller"] = vehicle::ToString(m.controller.controller);
  j["profile"] = profile.name;
  j["detours"] = r.detours;
  j["waits"] = r.waits;
  j["maneuvers"] = r.maneuvers;
  j["protective_stops"] = r.protective_stops;
  j["fallbacks"] = r.fallbacks;
  j["sim_time_s"] = r.sim_time_s;
  j["wall_s"] = r.wall_s;
  j["realtime_factor"] = r.sim_time_s / r.wall_s;
  j["seed"] = a.seed;
  j["events"] = r.events;
  const std::string dir = a.out;
  WriteFileAtomic((fs::path(dir) / "timeseries.csv").string(), r.csv);
  estimation::WriteTum((fs::path(dir) / "truth.tum").string(), r.truth_tum);
  estimation::WriteTum((fs::path(dir) / "estimate.tum").string(), r.est_tum);
  planning::RenderMapPng((fs::path(dir) / "demo.png").string(), map.raw(), r.lines, &map.inflated(),
                         2);
  WriteJsonAtomic((fs::path(dir) / "summary.json").string(), j);
  if (r.ticks == 0) {
    fmt::print(
        "\nsummary: 0/{} goals reached: no goal could be planned, the robot did not move "
        "(nothing to measure)\nwrote {}/summary.json, timeseries.csv, truth.tum, estimate.tum, "
        "demo.png\n",
        r.goals, dir);
    return 1;
  }
  const auto shown = [](double v, const char* unit) {
    return std::isfinite(v) ? fmt::format("{:.3f} {}", v, unit) : std::string("n/a");
  };
  fmt::print(
      "\nsummary: {}/{} goals reached, collisions: map {} ticks, moving obstacles {} ticks; "
      "min clearance {} beyond the body, min distance to a pedestrian {}\n"
      "cross-track RMSE {}, localization ATE {}, {} detours, {} waits, {} fallbacks\n"
      "controller solve median {:.1f} us, p99 {:.1f} us; {:.1f} s simulated in {:.2f} s "
      "({:.0f}x realtime)\nwrote {}/summary.json, timeseries.csv, truth.tum, estimate.tum, "
      "demo.png\n",
      r.reached, r.goals, r.map_contacts.ticks, r.pedestrian_contacts.ticks,
      shown(r.min_clearance, "m"), shown(r.min_obstacle, "m"), shown(r.xt_rmse, "m"),
      shown(r.ate, "m"), r.detours, r.waits, r.fallbacks, Percentile(r.solve_us, 0.5, 0.0),
      Percentile(r.solve_us, 0.99, 0.0), r.sim_time_s, r.wall_s, r.sim_time_s / r.wall_s, dir);
  return r.success() ? 0 : 1;
}

namespace {

// ---- strnav bench navigation -----------------------------------------------------

struct BenchNavArgs : MissionArgs {
  std::vector<std::string> maps = {DataFile("maps/demo.yaml")};
  int missions = 50;
  int goals_per_mission = 3;
  int only = -1;  ///< run only this mission (its random draws are made as in a full run)
  std::string json;
};

// The B7 keys (docs/benchmarks.md) over a set of missions. Cross-track error and ATE: the
// root mean square over the missions' RMSEs.
nlohmann::json Summary(int missions, int successes, int collisions,
                       const std::vector<double>& leg_times, const std::vector<double>& xts,
                       const std::vector<double>& ates, double sim_s, double wall_s) {
  auto rms = [](const std::vector<double>& v) {
    double s2 = 0.0;
    for (double x : v) s2 += x * x;
    return v.empty() ? 0.0 : std::sqrt(s2 / static_cast<double>(v.size()));
  };
  return {{"missions", missions},
          {"success_rate", missions > 0 ? static_cast<double>(successes) / missions : 0.0},
          {"collisions", collisions},
          {"mean_time_to_goal_s", Mean(leg_times)},
          {"median_time_to_goal_s", Percentile(leg_times, 0.5)},
          {"rmse_crosstrack_m", rms(xts)},
          {"localization_ate_m", rms(ates)},
          {"sim_time_s", sim_s},
          {"wall_s", wall_s},
          {"realtime_factor", wall_s > 0.0 ? sim_s / wall_s : 0.0}};
}

int RunBenchNavigation(const BenchNavArgs& a) {
  const MissionSpec base = BaseSpec(a);
  const vehicle::VehicleConfig& vc = base.vehicle;
  const vehicle::Profile& profile = base.profile;
  const vehicle::ControllerConfig& cc = base.controller;
  nlohmann::json out;
  out["missions_per_map"] = a.missions;
  out["goals_per_mission"] = a.goals_per_mission;
  out["seed"] = a.seed;
  out["controller"] = vehicle::ToString(cc.controller);
  out["profile"] = profile.name;
  bool all_ok = true;
  struct {
    int missions = 0, successes = 0, collisions = 0;
    std::vector<double> leg_times, xts, ates;
    double sim = 0.0, wall = 0.0;
  } all;
  fmt::print("{:<14} {:>8} {:>9} {:>10} {:>11} {:>10} {:>9} {:>8} {:>9}\n", "map", "missions",
             "success", "collisions", "goal_time_s", "xtrack_m", "ate_m", "detours", "realtime");
  for (const std::string& map_path : a.maps) {
    const navigation::NavigationMap map(LoadMapFile(map_path), vc.half_width_m + a.margin_m);
    const planning::OccupancyGrid& inflated = map.inflated();
    // Starts and goals: cells of the largest free region, at least 8 m apart in turn.
    const std::vector<planning::CellIndex> region = planning::LargestFreeRegion(inflated);
    if (region.empty()) throw InputError(map_path + ": no free region after inflation");
    std::mt19937_64 rng(a.seed);
    std::uniform_int_distribution<size_t> pick(0, region.size() - 1);
    std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
    // Coordinates rounded to what the failure report prints (mm, and 1e-6 rad for the
    // heading), so that its `strnav demo` command reproduces the mission exactly.
    auto snap = [](double v, double per_unit) { return std::round(v * per_unit) / per_unit; };
    auto world = [&](const planning::CellIndex& c) {
      Vector2d p;
      inflated.CellToWorld(c, &p.x(), &p.y());
      return Vector2d(snap(p.x(), 1e3), snap(p.y(), 1e3));
    };
    int successes = 0, collisions = 0, reached = 0, goals = 0;
    std::vector<double> leg_times, xts, ates;
    double sim = 0.0, wall = 0.0;
    int detours = 0;
    std::vector<std::string> failures;
    double worst_xt = -1.0, slowest_wall = -1.0;
    std::string worst_xt_mission;  // the mission with the largest cross-track RMSE
    std::string slowest_mission;   // the one with the longest wall time
    for (int k = 0; k < a.missions; ++k) {
      MissionSpec m = base;
      m.map = &map;
      m.seed = a.seed * 1000003ULL + static_cast<uint64_t>(k);
      m.verbose = false;
      m.record = false;
      Vector2d prev = world(region[pick(rng)]);
      m.start = {prev.x(), prev.y(), snap(yaw(rng), 1e6)};
      for (int g = 0; g < a.goals_per_mission; ++g) {
        Vector2d q = prev;
        for (int tries = 0; tries < 1000 && (q - prev).norm() < 8.0; ++tries) {
          q = world(region[pick(rng)]);
        }
        m.goals.push_back(q);
        prev = q;
      }
      if (a.only >= 0 && k != a.only) continue;
      fmt::print(stderr, "\r  {}: mission {}/{}", fs::path(map_path).stem().string(), k + 1,
                 a.missions);
      std::fflush(stderr);
      MissionResult r;
      try {
        r = RunMission(m);
      } catch (const std::exception& e) {  // a failed mission, reported, not the end of the run
        r.goals = static_cast<int>(m.goals.size());
        r.events.push_back(std::string("ERROR: ") + e.what());
      }
      successes += r.success();
      collisions += r.collisions();
      reached += r.reached;
      goals += r.goals;
      leg_times.insert(leg_times.end(), r.leg_times_s.begin(), r.leg_times_s.end());
      if (std::isfinite(r.xt_rmse)) xts.push_back(r.xt_rmse);
      if (std::isfinite(r.ate)) ates.push_back(r.ate);
      sim += r.sim_time_s;
      wall += r.wall_s;
      detours += r.detours;
      std::string goals_arg;
      for (const Vector2d& g : m.goals) goals_arg += fmt::format(" {:.3f},{:.3f}", g.x(), g.y());
      const std::string reproduce =
          fmt::format("strnav demo --map {} --start {:.3f},{:.3f},{:.6f} --goals{} --seed {}",
                      map_path, m.start.x_m, m.start.y_m, m.start.yaw_rad, goals_arg, m.seed);
      if (r.wall_s > slowest_wall) {
        slowest_wall = r.wall_s;
        slowest_mission =
            fmt::format("mission {}: {:.2f} s (reproduce: {})", k, r.wall_s, reproduce);
      }
      if (std::isfinite(r.xt_rmse) && r.xt_rmse > worst_xt) {
        worst_xt = r.xt_rmse;
        worst_xt_mission =
            fmt::format("mission {}: {:.3f} m (reproduce: {})", k, r.xt_rmse, reproduce);
      }
      if (!r.success()) {
        std::string why;
        for (const auto& e : r.events) {
          if (e.find("NOT") != std::string::npos || e.find("COLLISION") != std::string::npos ||
              e.find("ERROR") != std::string::npos || e.find("unreachable") != std::string::npos) {
            why += (why.empty() ? "" : "; ") + e;
          }
        }
        failures.push_back(fmt::format("mission {}: {} (reproduce: {})", k, why, reproduce));
      }
    }
    fmt::print(stderr, "\r{:40}\r", "");
    const int ran = a.only < 0 ? a.missions : (a.only < a.missions ? 1 : 0);
    all_ok = all_ok && successes == ran;
    const std::string name = fs::path(map_path).stem().string();
    nlohmann::json j = Summary(ran, successes, collisions, leg_times, xts, ates, sim, wall);
    j["map"] = map_path;
    j["goals"] = goals;
    j["goals_reached"] = reached;
    j["detours"] = detours;
    j["failures"] = failures;
    j["largest_crosstrack"] = worst_xt_mission;
    j["max_mission_wall_s"] = std::max(0.0, slowest_wall);
    j["slowest_mission"] = slowest_mission;
    out["maps"][name] = j;
    fmt::print("{:<14} {:>8} {:>8.1f}% {:>10} {:>11.1f} {:>10.3f} {:>9.3f} {:>8} {:>8.0f}x\n", name,
               ran, 100.0 * j["success_rate"].get<double>(), collisions, Mean(leg_times),
               j["rmse_crosstrack_m"].get<double>(), j["localization_ate_m"].get<double>(), detours,
               sim / wall);
    for (const auto& f : failures) fmt::print("  {}\n", f);
    if (!worst_xt_mission.empty()) fmt::print("  largest cross-track RMSE: {}\n", worst_xt_mission);
    if (!slowest_mission.empty()) fmt::print("  longest wall time: {}\n", slowest_mission);
    all.missions += ran;
    all.successes += successes;
    all.collisions += collisions;
    all.leg_times.insert(all.leg_times.end(), leg_times.begin(), leg_times.end());
    all.xts.insert(all.xts.end(), xts.begin(), xts.end());
    all.ates.insert(all.ates.end(), ates.begin(), ates.end());
    all.sim += sim;
    all.wall += wall;
  }
  const nlohmann::json total = Summary(all.missions, all.successes, all.collisions, all.leg_times,
                                       all.xts, all.ates, all.sim, all.wall);
  for (auto it = total.begin(); it != total.end(); ++it) out[it.key()] = it.value();
  if (!a.json.empty()) {
    WriteJsonAtomic(a.json, out);
    fmt::print("wrote {}\n", a.json);
  }
  return all_ok ? 0 : 1;
}

}  // namespace

void AddDemoCommand(CLI::App& app, CLI::App& bench, Action* action) {
  auto b = std::make_shared<BenchNavArgs>();
  CLI::App* bn = bench.add_subcommand("navigation", "Random missions: plan, track, avoid");
  bn->add_option("--map", b->maps, "map_server YAML (repeatable; default: the demo map)")
      ->capture_default_str();
  bn->add_option("--missions", b->missions, "Missions per map")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  bn->add_option("--goals", b->goals_per_mission, "Goals per mission")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  bn->add_option("--only", b->only,
                 "Run only mission K (0-based) of each map, as drawn in the full run")
      ->check(CLI::NonNegativeNumber);
  AddMissionOptions(bn, b.get());
  bn->add_option("--json", b->json, "Write the figures as JSON");
  bn->callback([action, b] { *action = [b] { return RunBenchNavigation(*b); }; });

  auto a = std::make_shared<DemoArgs>();
  CLI::App* d = app.add_subcommand("demo", "The main job: plan and track a mission in simulation");
  AddDemoOptions(d, a.get());
  d->callback([action, a] { *action = [a] { return RunDemo(*a); }; });
}

void AddDemoOptions(CLI::App* d, DemoArgs* a) {
  d->add_option("--map", a->map, "map_server YAML")->capture_default_str();
  d->add_option("--start", a->start, "x,y[,yaw] start pose (m, rad)")->capture_default_str();
  d->add_option("--goals", a->goals, "Goals x,y (repeat or separate by spaces)")
      ->capture_default_str();
  AddMissionOptions(d, a);
  d->add_option("--out", a->out, "Output folder")->capture_default_str();
  d->add_option("--record", a->record,
                "Also write the simulated sensors and the true pose to this ROS1 bag (for "
                "`strnav localize`, `strnav eval ekf`)");
  d->add_option("--fault", a->faults,
                "Inject a fault (repeatable): lidar_dropout@T:D, odometry_freeze@T:D, "
                "imu_spike@T, kidnap@T, blocked_goal@K, solver_failure@T:D (T, D in s)");
}

}  // namespace strnav::app
