#include "demo_commands.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "output.h"
#include "stats.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/avoidance.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/map_render.h"
#include "strnav/planning/smoothing.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/tracking.h"
#include "track_commands.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;

std::string Source(const char* relative) {
  return (fs::path(STRNAV_SOURCE_DIR) / relative).string();
}

struct DemoArgs {
  std::string map = Source("data/maps/demo.yaml");
  std::string start = "16,9,0";
  std::vector<std::string> goals = {"44,10", "45,28", "15,30", "10,14"};
  std::string controller = "agmpc";
  std::string profile = "realistic";
  std::string config;  // default: data/configs/tracking_realistic.yaml for realistic
  std::string vehicle = Source("data/configs/vehicle.yaml");
  double speed_mps = 1.0;
  int obstacles_per_leg = 1;
  uint64_t seed = 1;
  std::string out = "out/demo";
};

std::vector<double> ParseNumbers(const std::string& text, const char* what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x)) {
      throw InputError(fmt::format("--{} '{}': expected x,y[,yaw] in metres", what, text));
    }
    v.push_back(x);
  }
  if (v.size() != 2 && v.size() != 3) {
    throw InputError(fmt::format("--{} '{}': expected x,y[,yaw] in metres", what, text));
  }
  return v;
}

// A pedestrian walking across the route at constant velocity: at the crossing point
// at t_cross.
// It is on the scene for kWalkerLife_s either side of the crossing.
constexpr double kWalkerLife_s = 8.0;
struct Walker {
  Vector2d cross_m, velocity_mps;
  double t_cross_s = 0.0, radius_m = 0.3;
  Vector2d At(double t) const { return cross_m + (t - t_cross_s) * velocity_mps; }
  bool Present(double t) const { return std::abs(t - t_cross_s) <= kWalkerLife_s; }
};

vehicle::ReferenceTrajectory ToTrajectory(const std::vector<planning::ReferencePoint>& ref,
                                          double t0, const std::string& name) {
  std::vector<vehicle::ReferenceState> s;
  s.reserve(ref.size());
  for (const auto& r : ref) {
    vehicle::ReferenceState q;
    q.t_s = t0 + r.t_s;
    q.x_m = r.x_m;
    q.y_m = r.y_m;
    q.yaw_rad = r.yaw_rad;
    q.v_mps = r.v_mps;
    q.omega_radps = r.omega_radps;
    s.push_back(q);
  }
  return vehicle::ReferenceTrajectory(std::move(s), name);
}

// Arc length of the projection of p onto a polyline.
double ArcLengthOf(const std::vector<Vector2d>& path, const Vector2d& p) {
  double best = 1e18, s_best = 0.0, s = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Vector2d d = path[i + 1] - path[i];
    const double len2 = d.squaredNorm();
    const double w = len2 > 0 ? std::clamp((p - path[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const double dist = (path[i] + w * d - p).norm();
    if (dist < best) {
      best = dist;
      s_best = s + w * std::sqrt(len2);
    }
    s += std::sqrt(len2);
  }
  return s_best;
}

// The part of the polyline from arc length s on, starting at the point itself.
std::vector<Vector2d> From(const std::vector<Vector2d>& path, double s0) {
  std::vector<Vector2d> out;
  double s = 0.0;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (out.empty() && s + len >= s0) {
      const double w = len > 0 ? (s0 - s) / len : 0.0;
      out.push_back(path[i] + w * (path[i + 1] - path[i]));
    }
    if (!out.empty() && (path[i + 1] - out.back()).norm() > 1e-6) out.push_back(path[i + 1]);
    s += len;
  }
  if (out.size() < 2) out = {path.back() - 1e-3 * Vector2d::UnitX(), path.back()};
  return out;
}

int RunDemo(const DemoArgs& a) {
  const auto wall0 = std::chrono::steady_clock::now();
  const planning::OccupancyGrid raw = LoadMapFile(a.map);
  const vehicle::VehicleConfig vc = LoadVehicleFile(a.vehicle);
  const vehicle::Profile profile = LoadProfileByName(a.profile);
  std::string config = a.config;
  if (config.empty() && profile.name == "realistic") {
    config = Source("data/configs/tracking_realistic.yaml");
  }
  vehicle::ControllerConfig cc =
      MakeControllerConfig(a.vehicle, config, a.controller, profile, false);
  auto controller = vehicle::CreateController(cc);
  const std::vector<double> start = ParseNumbers(a.start, "start");
  std::vector<Vector2d> goals;
  for (const auto& g : a.goals) {
    const auto v = ParseNumbers(g, "goals");
    goals.push_back({v[0], v[1]});
  }
  if (goals.empty()) throw InputError("--goals: at least one goal");
  if (!(a.speed_mps > 0.0) || a.speed_mps > vc.ackermann.max_speed_mps) {
    throw InputError("--speed must be in (0, max_speed_mps]");
  }
  const double body_r = vc.half_width_m;  // D_s: the body lies within this of its centre
  const planning::OccupancyGrid inflated = planning::Inflate(raw, body_r);
  const planning::PathSmoother smoother(raw, inflated);
  planning::GridPlanner planner(inflated);
  planning::PlannerOptions po;
  po.kind = planning::PlannerKind::kImproved;
  auto blocked = [&](const Vector2d& p) {
    const auto c = inflated.WorldToCell(p.x(), p.y());
    return !c || inflated.IsBlocked(*c);
  };
  if (blocked({start[0], start[1]})) {
    throw InputError(
        fmt::format("--start {}: inside an (inflated) obstacle or outside the map", a.start));
  }

  const double control_dt = 1.0 / vc.control_rate_hz;
  const int steps_per_tick = 20;
  vehicle::Plant plant(profile.plant, cc.vehicle, control_dt / steps_per_tick);
  plant.Reset({start[0], start[1], start.size() > 2 ? start[2] : 0.0});
  controller->Reset();
  std::mt19937_64 rng(a.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const bool noisy = profile.feedback.source == vehicle::FeedbackParams::Source::kNoisyTruth;

  fs::create_directories(a.out);
  std::ostringstream csv;
  csv.precision(9);
  csv << "t,leg,x,y,yaw,x_meas,y_meas,yaw_meas,crosstrack,clearance,obstacle_distance,cmd_v,"
         "cmd_steer,source,solve_us\n";
  std::vector<estimation::StampedPose> truth_tum, est_tum;
  std::vector<planning::MapPolyline> lines;
  std::vector<Vector2d> driven;
  std::vector<Walker> walkers;
  std::vector<double> solve_us, xt2, ate2;
  std::vector<std::string> events;
  int reached = 0, static_hits = 0, dynamic_hits = 0, fallbacks = 0, detours = 0;
  double min_clearance = 1e9, min_obstacle = 1e9;
  double t = 0.0;
  int tick = 0;
  auto event = [&](const std::string& e) {
    events.push_back(fmt::format("t={:.1f}s {}", t, e));
    fmt::print("  [{:6.1f} s] {}\n", t, e);
  };
  fmt::print("strnav demo: {} goals on {} ({} profile, {} at {:.1f} m/s, seed {})\n", goals.size(),
             a.map, profile.name, cc.controller, a.speed_mps, a.seed);
  fmt::print(
      "  localization: the profile's feedback (true pose + noise); the EKF + scan-to-map\n"
      "  estimator is not in the loop yet\n");

  for (size_t leg = 0; leg < goals.size(); ++leg) {
    const vehicle::PlantState& st = plant.state();
    const Vector2d pos(st.pose.x_m, st.pose.y_m);
    // Plan from a point ahead of the robot: an Ackermann robot cannot turn on the spot,
    // and 2 m of straight leave the smoother room for a turn at the minimum radius.
    const Vector2d ahead =
        pos + 2.0 * Vector2d(std::cos(st.pose.yaw_rad), std::sin(st.pose.yaw_rad));
    const Vector2d plan_from = blocked(ahead) ? pos : ahead;
    const planning::PlanResult pr = planner.PlanWorld(plan_from, goals[leg], po);
    if (pr.status != planning::PlanStatus::kSolved) {
      event(fmt::format("goal {} ({:.1f}, {:.1f}) unreachable: {} -- skipped", leg + 1,
                        goals[leg].x(), goals[leg].y(), pr.message));
      continue;
    }
    std::vector<Vector2d> path = {pos};
    path.insert(path.end(), pr.points_m.begin(), pr.points_m.end());
    planning::SmootherOptions so;
    so.max_curvature_inv_m = 0.9 * std::tan(vc.ackermann.max_steer_rad) / vc.ackermann.wheelbase_m;
    so.clearance_m = body_r + 0.15;
    const planning::SmoothResult sr = smoother.Smooth(path, so);
    if (sr.smoothed) path = sr.points_m;
    lines.push_back({path, {30, 90, 220}, 2, leg == 0 ? "plan (improved A* + NLopt)" : ""});
    planning::ReferenceOptions ro;
    ro.max_speed_mps = a.speed_mps;
    ro.dt_s = 0.01;
    ro.start_speed_mps = std::min(st.v_mps, a.speed_mps);
    vehicle::ReferenceTrajectory ref =
        ToTrajectory(planning::MakeReference(path, ro), t, fmt::format("leg{}", leg + 1));
    const double length = ref.length_m();
    event(fmt::format("goal {} ({:.1f}, {:.1f}): planned {:.1f} m ({:.1f} ms), reference {:.1f} s",
                      leg + 1, goals[leg].x(), goals[leg].y(), length,
                      pr.summary.total_time_s * 1e3, ref.end_time_s() - t));
    // Pedestrians crossing this leg's route about when the robot gets there.
    for (int k = 0; k < a.obstacles_per_leg; ++k) {
      const double frac = (k + 1.0) / (a.obstacles_per_leg + 1.0) + 0.1 * (uni(rng) - 0.5);
      const double s_cross = frac * length;
      double t_cross = t;
      Vector2d p_cross = path.front(), tangent = Vector2d::UnitX();
      for (const auto& smp : ref.samples()) {
        if (smp.s_m >= s_cross) {
          t_cross = smp.t_s;
          p_cross = {smp.x_m, smp.y_m};
          tangent = {std::cos(smp.yaw_rad), std::sin(smp.yaw_rad)};
          break;
        }
      }
      const Vector2d normal(-tangent.y(), tangent.x());
      const double side = uni(rng) < 0.5 ? 1.0 : -1.0;
      walkers.push_back({p_cross, -side * 0.6 * normal, t_cross, 0.3});
    }
    std::vector<Vector2d> current_path = path;
    bool done = false;
    int hint = -1;
    while (!done) {
      const vehicle::PlantState& s = plant.state();
      const Vector2d p(s.pose.x_m, s.pose.y_m);
      // Local avoidance every 0.5 s (Eq. 8 detour), on the predicted walkers.
      if (tick % 15 == 0 && !walkers.empty()) {
        std::vector<planning::MovingObstacle> obs;
        for (const Walker& w : walkers) {
          if (w.Present(t) && (w.At(t) - p).norm() < 15.0)
            obs.push_back({w.At(t), w.velocity_mps, w.radius_m});
        }
        planning::AvoidanceOptions ao;
        ao.robot_radius_m = body_r;
        ao.speed_mps = std::max(0.3, s.v_mps);
        const double s_robot = ArcLengthOf(current_path, p);
        const planning::AvoidanceResult av =
            planning::AvoidMovingObstacles(current_path, s_robot, obs, &inflated, ao);
        if (av.replaced) {
          ++detours;
          current_path = av.path_m;
          planning::ReferenceOptions rr = ro;
          rr.start_speed_mps = std::min(s.v_mps, a.speed_mps);
          ref = ToTrajectory(
              planning::MakeReference(From(current_path, ArcLengthOf(current_path, p)), rr), t,
              ref.name());
          hint = -1;
          lines.push_back({av.path_m, {250, 150, 0}, 2, detours == 1 ? "Bezier detour" : ""});
          event(fmt::format("moving obstacle ahead: detour with offset {:+.1f} m", av.offset_m));
        } else if (av.blocked) {
          event("moving obstacle ahead, no detour found: " + av.message);
        }
      }
      vehicle::Pose2 meas = s.pose;
      if (noisy) {
        meas.x_m += profile.feedback.position_sigma_m * gauss(rng);
        meas.y_m += profile.feedback.position_sigma_m * gauss(rng);
        meas.yaw_rad += profile.feedback.yaw_sigma_rad * gauss(rng);
      }
      const vehicle::TrackingCommand cmd = controller->Compute(ref, {t, meas});
      if (cmd.source == vehicle::CommandSource::kOptimal) {
        solve_us.push_back(cmd.solve_time_s * 1e6);
      } else {
        ++fallbacks;
        if (fallbacks < 5) event("controller fallback: " + cmd.message);
      }
      // Checks: the body disc (centre L/2 ahead of the rear axle) against the map and
      // the walkers.
      const Vector2d centre = p + 0.5 * vc.ackermann.wheelbase_m *
                                      Vector2d(std::cos(s.pose.yaw_rad), std::sin(s.pose.yaw_rad));
      const double clearance = smoother.Clearance(centre);
      double obstacle = 1e9;
      for (const Walker& w : walkers) {
        if (w.Present(t)) obstacle = std::min(obstacle, (w.At(t) - centre).norm() - w.radius_m);
      }
      if (clearance < body_r) {
        if (static_hits == 0)
          event(fmt::format("COLLISION with the map (clearance {:.2f} m)", clearance));
        ++static_hits;
      }
      if (obstacle < body_r) {
        if (dynamic_hits == 0) event(fmt::format("COLLISION with a moving obstacle"));
        ++dynamic_hits;
      }
      min_clearance = std::min(min_clearance, clearance - body_r);
      min_obstacle = std::min(min_obstacle, obstacle - body_r);
      const vehicle::PathProjection proj = ref.Project(p.x(), p.y(), hint);
      hint = proj.segment;
      xt2.push_back(proj.distance_m * proj.distance_m);
      ate2.push_back(std::pow(meas.x_m - p.x(), 2) + std::pow(meas.y_m - p.y(), 2));
      csv << t << ',' << leg + 1 << ',' << p.x() << ',' << p.y() << ',' << s.pose.yaw_rad << ','
          << meas.x_m << ',' << meas.y_m << ',' << meas.yaw_rad << ',' << proj.distance_m << ','
          << clearance << ',' << obstacle << ',' << cmd.v_mps << ',' << cmd.steer_rad << ','
          << vehicle::ToString(cmd.source) << ',' << cmd.solve_time_s * 1e6 << '\n';
      auto stamped = [&](const vehicle::Pose2& q) {
        estimation::StampedPose sp;
        sp.t_s = t;
        sp.position = {q.x_m, q.y_m, 0.0};
        sp.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(q.yaw_rad, Eigen::Vector3d::UnitZ()));
        return sp;
      };
      if (tick % 3 == 0) {
        truth_tum.push_back(stamped(s.pose));
        est_tum.push_back(stamped(meas));
        driven.push_back(p);
      }
      for (int i = 0; i < steps_per_tick; ++i) plant.Step(cmd.v_mps, cmd.steer_rad);
      t += control_dt;
      ++tick;
      const Vector2d q(plant.state().pose.x_m, plant.state().pose.y_m);
      if ((q - goals[leg]).norm() < 0.5 && t >= ref.end_time_s() - 1.0) {
        ++reached;
        done = true;
        event(fmt::format("goal {} reached ({:.2f} m from it)", leg + 1, (q - goals[leg]).norm()));
      } else if (t > ref.end_time_s() + 15.0) {
        done = true;
        event(fmt::format("goal {} NOT reached ({:.2f} m from it when the time ran out)", leg + 1,
                          (q - goals[leg]).norm()));
      }
    }
  }

  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double xt_rmse = std::sqrt(Mean(xt2)), ate = std::sqrt(Mean(ate2));
  nlohmann::json j;
  j["goals"] = goals.size();
  j["goals_reached"] = reached;
  j["collisions"] = {{"map_ticks", static_hits}, {"moving_obstacle_ticks", dynamic_hits}};
  j["min_clearance_m"] = min_clearance;
  j["min_obstacle_distance_m"] = min_obstacle;
  j["crosstrack_rmse_m"] = xt_rmse;
  j["localization_ate_m"] = ate;
  j["localization"] = "profile feedback (true pose + noise); estimator not in the loop yet";
  j["solve_us"] = {
      {"median", Percentile(solve_us, 0.5)},
      {"p99", Percentile(solve_us, 0.99)},
      {"max", solve_us.empty() ? 0.0 : *std::max_element(solve_us.begin(), solve_us.end())}};
  j["controller"] = cc.controller;
  j["profile"] = profile.name;
  j["detours"] = detours;
  j["fallbacks"] = fallbacks;
  j["sim_time_s"] = t;
  j["wall_s"] = wall;
  j["realtime_factor"] = t / wall;
  j["seed"] = a.seed;
  j["events"] = events;
  const std::string dir = a.out;
  WriteFileAtomic((fs::path(dir) / "timeseries.csv").string(), csv.str());
  estimation::WriteTum((fs::path(dir) / "truth.tum").string(), truth_tum);
  estimation::WriteTum((fs::path(dir) / "estimate.tum").string(), est_tum);
  lines.push_back({driven, {220, 30, 30}, 2, "driven (true)"});
  for (const Walker& w : walkers) {
    lines.push_back({{w.At(w.t_cross_s - kWalkerLife_s), w.At(w.t_cross_s + kWalkerLife_s)},
                     {140, 140, 140},
                     1,
                     &w == &walkers.front() ? "pedestrians" : ""});
  }
  planning::RenderMapPng((fs::path(dir) / "demo.png").string(), raw, lines, &inflated, 2);
  WriteJsonAtomic((fs::path(dir) / "summary.json").string(), j);
  fmt::print(
      "\nsummary: {}/{} goals reached, collisions: map {} ticks, moving obstacles {} ticks; "
      "min clearance {:.2f} m beyond the body, min distance to a pedestrian {:.2f} m\n"
      "cross-track RMSE {:.3f} m, localization ATE {:.3f} m, {} detours, {} fallbacks\n"
      "controller solve median {:.1f} us, p99 {:.1f} us; {:.1f} s simulated in {:.2f} s "
      "({:.0f}x realtime)\nwrote {}/summary.json, timeseries.csv, truth.tum, estimate.tum, "
      "demo.png\n",
      reached, goals.size(), static_hits, dynamic_hits, min_clearance, min_obstacle, xt_rmse, ate,
      detours, fallbacks, Percentile(solve_us, 0.5), Percentile(solve_us, 0.99), t, wall, t / wall,
      dir);
  return reached == static_cast<int>(goals.size()) && static_hits == 0 && dynamic_hits == 0 ? 0 : 1;
}

}  // namespace

void AddDemoCommand(CLI::App& app, Action* action) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* d = app.add_subcommand("demo", "The main job: plan and track a mission in simulation");
  d->add_option("--map", a->map, "map_server YAML")->capture_default_str();
  d->add_option("--start", a->start, "x,y[,yaw] start pose (m, rad)")->capture_default_str();
  d->add_option("--goals", a->goals, "Goals x,y (repeat or separate by spaces)")
      ->capture_default_str();
  d->add_option("--controller", a->controller, "mpc | agmpc | agmpc_nlp")
      ->capture_default_str()
      ->check(CLI::IsMember({"mpc", "agmpc", "agmpc_nlp"}));
  d->add_option("--profile", a->profile, "ideal | realistic | a profile YAML")
      ->capture_default_str();
  d->add_option("--config", a->config, "Controller YAML (default: the realistic-profile one)");
  d->add_option("--vehicle", a->vehicle, "Vehicle YAML")->capture_default_str();
  d->add_option("--speed", a->speed_mps, "Cruise speed (m/s)")->capture_default_str();
  d->add_option("--obstacles-per-leg", a->obstacles_per_leg, "Pedestrians crossing each leg")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
  d->add_option("--seed", a->seed, "Seed (noise, pedestrians)")->capture_default_str();
  d->add_option("--out", a->out, "Output folder")->capture_default_str();
  d->callback([action, a] { *action = [a] { return RunDemo(*a); }; });
}

}  // namespace strnav::app
