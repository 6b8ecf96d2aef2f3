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

#include "mission_faults.h"
#include "output.h"
#include "stats.h"
#include "strnav/estimation/localizer.h"
#include "strnav/estimation/scan_to_map.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/avoidance.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/maneuver.h"
#include "strnav/planning/map_render.h"
#include "strnav/planning/queries.h"
#include "strnav/planning/scene_from_grid.h"
#include "strnav/planning/smoothing.h"
#include "strnav/vehicle/path_follower.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/simulator.h"
#include "strnav/vehicle/tracking.h"
#include "track_commands.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;

// The options `demo` and `bench navigation` share.
struct MissionArgs {
  std::string controller = "agmpc";
  std::string profile = "realistic";
  std::string config;  // default: data/configs/tracking_realistic.yaml for realistic
  std::string vehicle = SourceFile("data/configs/vehicle.yaml");
  double speed_mps = 1.0;
  int obstacles_per_leg = 1;
  double margin_m = 0.3;  // planned clearance beyond D_s (tracking error, off-tracking)
  std::string localization = "estimator";
  uint64_t seed = 1;
};

void AddMissionOptions(CLI::App* c, MissionArgs* a) {
  c->add_option("--controller", a->controller, "mpc | agmpc | agmpc_nlp")
      ->capture_default_str()
      ->check(CLI::IsMember({"mpc", "agmpc", "agmpc_nlp"}));
  c->add_option("--profile", a->profile, "ideal | realistic | a profile YAML")
      ->capture_default_str();
  c->add_option("--config", a->config, "Controller YAML (default: the realistic-profile one)");
  c->add_option("--vehicle", a->vehicle, "Vehicle YAML")->capture_default_str();
  c->add_option("--speed", a->speed_mps, "Cruise speed (m/s)")->capture_default_str();
  c->add_option("--obstacles-per-leg", a->obstacles_per_leg, "Pedestrians crossing each leg")
      ->capture_default_str()
      ->check(CLI::Range(0, 10));
  c->add_option("--margin", a->margin_m, "Planned clearance beyond the half-width D_s (m)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  c->add_option("--localization", a->localization,
                "estimator (EKF + scan-to-map on the simulated sensors) | feedback (the "
                "profile's noisy true pose)")
      ->capture_default_str()
      ->check(CLI::IsMember({"estimator", "feedback"}));
  c->add_option("--seed", a->seed, "Seed (noise, pedestrians, missions)")->capture_default_str();
}

struct DemoArgs : MissionArgs {
  std::string map = SourceFile("data/maps/demo.yaml");
  std::string start = "16,9,0";
  std::vector<std::string> goals = {"44,10", "45,28", "15,30", "10,14"};
  std::string out = "out/demo";
  std::vector<std::string> faults;
};

// A pedestrian walking across the route at constant velocity: at the crossing point
// at t_cross.
// It is on the scene for kWalkerLife_s either side of the planned crossing, walks at
// constant velocity, and, like a person, waits while the robot is right in front of
// it (it does not walk into a machine); when the robot stands still for a second it
// walks round it. The robot must avoid it otherwise. `moving_mps` is its actual
// velocity (zero while it waits): what the robot's tracker of obstacles sees.
constexpr double kWalkerLife_s = 8.0;
struct Walker {
  Vector2d position_m, velocity_mps;
  double t_cross_s = 0.0, radius_m = 0.3;
  Vector2d first_m, last_m;  // for the drawing
  Vector2d moving_mps = Vector2d::Zero();
  double robot_still_s = 0.0;
  bool Present(double t) const { return std::abs(t - t_cross_s) <= kWalkerLife_s; }
  void Step(double t, double dt, const Vector2d& robot_centre, double robot_radius,
            double robot_speed) {
    moving_mps.setZero();
    if (!Present(t)) return;
    const Vector2d d = robot_centre - position_m;
    const bool robot_ahead = d.norm() < radius_m + robot_radius + 0.6 && d.dot(velocity_mps) > 0.0;
    robot_still_s = std::abs(robot_speed) < 0.05 ? robot_still_s + dt : 0.0;
    if (!robot_ahead) {
      moving_mps = velocity_mps;
    } else if (robot_still_s > 1.0) {  // walk round the robot, on the side it was heading
      const Vector2d u = d.normalized();
      Vector2d tangent(-u.y(), u.x());
      if (tangent.dot(velocity_mps) < 0.0) tangent = -tangent;
      moving_mps = velocity_mps.norm() * (tangent - 0.3 * u).normalized();
    }
    position_m += dt * moving_mps;
    last_m = position_m;
  }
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

double Length(const std::vector<Vector2d>& path) {
  double s = 0.0;
  for (size_t i = 1; i < path.size(); ++i) s += (path[i] - path[i - 1]).norm();
  return s;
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

// The map layer's distance field is truncated here (m): farther points do not pull.
constexpr double kFieldTruncation_m = 1.0;

// What the controller and the planner take for the robot's pose.
enum class Localization {
  kEstimator,  ///< the dual-layer localizer on the simulated sensors
  kFeedback,   ///< the profile's feedback: the true pose with its noise
};

// The robot's sensors in the missions: wheel encoders (50 Hz), an IMU (200 Hz) and a
// 2D LiDAR (10 Hz, 360 degrees at 1 degree, 20 m, 1 cm noise) on the roof.
vehicle::SensorSuite MissionSensors() {
  vehicle::SensorSuite s;
  s.encoders.enabled = true;
  s.imu.enabled = true;
  s.lidar_2d.enabled = true;
  s.lidar_2d.rate_hz = 10.0;
  s.lidar_2d.mount.x_m = 0.3;
  s.lidar_2d.mount.z_m = 0.5;
  s.lidar_2d.max_range_m = 20.0;
  return s;
}

// One mission: the inputs (maps and the controller are shared, not copied).
struct MissionSpec {
  const planning::OccupancyGrid* raw = nullptr;
  const planning::OccupancyGrid* inflated = nullptr;
  const planning::PathSmoother* smoother = nullptr;
  vehicle::VehicleConfig vehicle;
  vehicle::ControllerConfig controller;
  vehicle::Profile profile;
  vehicle::Pose2 start;
  std::vector<Vector2d> goals;
  double speed_mps = 1.0;
  int obstacles_per_leg = 1;
  double margin_m = 0.3;  ///< the grid is inflated by D_s + this
  uint64_t seed = 1;
  Localization localization = Localization::kEstimator;
  /// The map layer's field (scan-to-map against it); nullptr: odometry only.
  const estimation::DistanceGrid* field = nullptr;
  std::vector<Fault> faults;
  bool verbose = true;  ///< print events as they happen
  bool record = true;   ///< keep the CSV, the TUM poses and the drawing
};

struct MissionResult {
  int goals = 0, reached = 0, static_hits = 0, dynamic_hits = 0, fallbacks = 0, detours = 0;
  int waits = 0, maneuvers = 0, protective_stops = 0;
  int localization_losses = 0;
  int contacts = 0;  ///< collisions: episodes of contact (with the map or a pedestrian)
  double min_clearance = 1e9, min_obstacle = 1e9;
  double xt_rmse = 0.0, ate = 0.0, sim_time_s = 0.0, wall_s = 0.0;
  std::vector<double> solve_us, leg_times_s;
  std::vector<std::string> events;
  std::string csv;
  std::vector<estimation::StampedPose> truth_tum, est_tum;
  std::vector<planning::MapPolyline> lines;
  bool success() const { return reached == goals && static_hits == 0 && dynamic_hits == 0; }
};

bool BlockedOn(const planning::OccupancyGrid& g, const Vector2d& p) {
  const auto c = g.WorldToCell(p.x(), p.y());
  return !c || g.IsBlocked(*c);
}

MissionResult RunMission(const MissionSpec& m) {
  const auto wall0 = std::chrono::steady_clock::now();
  MissionResult res;
  res.goals = static_cast<int>(m.goals.size());
  const vehicle::VehicleConfig& vc = m.vehicle;
  const vehicle::Profile& profile = m.profile;
  // Fault blocked_goal: an obstacle 1 m across on the goal, in the world and the map.
  std::unique_ptr<planning::OccupancyGrid> raw_own, inflated_own;
  std::unique_ptr<planning::PathSmoother> smoother_own;
  for (const Fault& f : m.faults) {
    if (f.kind != FaultKind::kBlockedGoal || f.goal > static_cast<int>(m.goals.size())) continue;
    if (!raw_own) raw_own = std::make_unique<planning::OccupancyGrid>(*m.raw);
    const Vector2d g = m.goals[static_cast<size_t>(f.goal - 1)];
    for (double dx = -0.5; dx <= 0.5; dx += 0.5 * raw_own->resolution_m()) {
      for (double dy = -0.5; dy <= 0.5; dy += 0.5 * raw_own->resolution_m()) {
        const auto c = raw_own->WorldToCell(g.x() + dx, g.y() + dy);
        if (c && dx * dx + dy * dy <= 0.25) raw_own->set(*c, planning::Cell::kOccupied);
      }
    }
  }
  if (raw_own) {
    inflated_own = std::make_unique<planning::OccupancyGrid>(
        planning::Inflate(*raw_own, vc.half_width_m + m.margin_m));
    smoother_own = std::make_unique<planning::PathSmoother>(*raw_own, *inflated_own);
  }
  const planning::OccupancyGrid& raw = raw_own ? *raw_own : *m.raw;
  const planning::OccupancyGrid& inflated = inflated_own ? *inflated_own : *m.inflated;
  const planning::PathSmoother& smoother = smoother_own ? *smoother_own : *m.smoother;
  vehicle::ControllerConfig controller_config = m.controller;
  const bool solver_faults = std::any_of(m.faults.begin(), m.faults.end(), [](const Fault& f) {
    return f.kind == FaultKind::kSolverFailure;
  });
  if (solver_faults) {
    RegisterFaultInjectionQp();
    controller_config.solver = "fault_injection";
  }
  auto controller = vehicle::CreateController(controller_config);
  const double body_r = vc.half_width_m;  // D_s: the body lies within this of its centre
  planning::GridPlanner planner(inflated);
  planning::PlannerOptions po;
  po.kind = planning::PlannerKind::kImproved;
  auto blocked = [&](const Vector2d& p) { return BlockedOn(inflated, p); };

  const double control_dt = 1.0 / vc.control_rate_hz;
  const int steps_per_tick = 20;
  // The simulator: the profile's plant at 600 Hz, the map's occupied cells as 2 m
  // columns for the LiDAR, wheel encoders, an IMU and a 2D LiDAR.
  vehicle::SimulatorConfig sc;
  sc.rate_hz = steps_per_tick / control_dt;
  sc.profile = profile;
  sc.nominal = m.controller.vehicle;
  sc.sensors = MissionSensors();
  vehicle::Scene scene;
  planning::AddGridToScene(raw, 2.0, &scene);
  vehicle::Simulator sim(sc, std::move(scene), m.seed);
  sim.Reset(m.start);
  // The localization the controller and the planner see: the dual-layer estimator on
  // the simulated sensors, or (MissionSpec::localization == kFeedback) the profile's
  // feedback pose (the truth with its noise).
  const vehicle::Mount& lidar_mount = sc.sensors.lidar_2d.mount;
  const opt::SE2 T_base_laser(lidar_mount.x_m, lidar_mount.y_m, lidar_mount.yaw_rad);
  // The map layer: scan-to-map (Ceres on the map's distance field, scan_to_map.h);
  // while localization is lost, with a wider search window to find the robot again.
  bool recovering = false;
  estimation::MapMatcher matcher;
  if (m.field) {
    matcher = [&m, &recovering](const std::vector<Vector2d>& points, const opt::SE2& prediction) {
      estimation::ScanToMapOptions o;
      if (recovering) {
        o.search_below_inliers = 1.0;
        o.search_window_m = 1.5;
        o.search_window_rad = 0.5;
        o.search_step_rad = 0.02;
        o.max_jump_m = 2.0;
      }
      const estimation::ScanToMapResult r =
          estimation::MatchScanToMap(*m.field, points, prediction, o);
      estimation::MapMatch out;
      out.usable = r.usable();
      out.T_map_scan = r.T_map_laser;
      out.covariance = r.covariance;
      out.inlier_fraction = r.inlier_fraction;
      out.status = estimation::ScanToMapStatusName(r.status);
      return out;
    };
  }
  estimation::LocalizerOptions lo;
  lo.lost_after_s = 1.0;  // five map periods without a usable match: stop
  estimation::DualLayerLocalizer localizer(opt::SE2(m.start.x_m, m.start.y_m, m.start.yaw_rad),
                                           matcher, lo);
  struct Listener : vehicle::SimulatorListener {
    estimation::DualLayerLocalizer* loc = nullptr;
    opt::SE2 T_base_laser;
    int scans = 0, usable = 0;
    bool drop_scans = false, freeze_odometry = false, imu_spike = false;  // faults
    void OnEncoders(const vehicle::EncoderMsg&, const vehicle::OdometryMsg& o) override {
      loc->AddOdometry(o.t_s, freeze_odometry ? 0.0 : o.v_mps,
                       freeze_odometry ? 0.0 : o.yaw_rate_radps);
    }
    void OnImu(const vehicle::ImuMsg& imu) override {
      loc->AddImu(imu.t_s, imu.gyro_radps.z() + (imu_spike ? 20.0 : 0.0));
      imu_spike = false;
    }
    double max_jump_m = 0.0;  // the largest map-layer correction of one match
    void OnScan(const vehicle::ScanMsg& scan) override {
      if (drop_scans) return;
      const opt::SE2 before = loc->T_map_base();
      const auto r = loc->AddScan(scan, T_base_laser);
      max_jump_m =
          std::max(max_jump_m, (loc->T_map_base().translation() - before.translation()).norm());
      scans += r.has_value();
      usable += r && r->usable;
    }
  } listener;
  listener.loc = &localizer;
  listener.T_base_laser = T_base_laser;
  const bool estimated = m.localization == Localization::kEstimator;
  if (estimated) sim.set_listener(&listener);
  struct PlantView {  // the mission reads the true state and steps through the simulator
    vehicle::Simulator* sim;
    const vehicle::PlantState& state() const { return sim->state(); }
    void Step(double v, double delta) { sim->Step(v, delta); }
  } plant{&sim};
  controller->Reset();
  std::mt19937_64 rng(m.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const bool noisy = profile.feedback.source == vehicle::FeedbackParams::Source::kNoisyTruth;

  std::ostringstream csv;
  csv.precision(9);
  csv << "t,leg,x,y,yaw,x_meas,y_meas,yaw_meas,crosstrack,clearance,obstacle_distance,cmd_v,"
         "cmd_steer,source,solve_us\n";
  std::vector<Vector2d> driven, estimate_path;
  std::vector<Walker> walkers;
  std::vector<double> xt2, ate2;
  std::vector<planning::MapPolyline>& lines = res.lines;
  const std::vector<Vector2d>& goals = m.goals;
  double last_meas_yaw = m.start.yaw_rad;
  vehicle::CommandSource last_source = vehicle::CommandSource::kOptimal;
  estimation::LocalizationStatus last_status = estimation::LocalizationStatus::kTracking;
  bool in_static_contact = false, in_dynamic_contact = false;
  double t = 0.0;
  int tick = 0;
  auto event = [&](const std::string& e) {
    res.events.push_back(fmt::format("t={:.1f}s {}", t, e));
    if (m.verbose) fmt::print("  [{:6.1f} s] {}\n", t, e);
  };
  const double wheelbase = vc.ackermann.wheelbase_m;
  auto body_centre = [&](const vehicle::Pose2& q) -> Vector2d {
    return Vector2d(q.x_m, q.y_m) +
           0.5 * wheelbase * Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
  };
  // Routes are smoothed to this share of the vehicle's maximum curvature: the realistic
  // plant (longer wheelbase, steering offset, slip) turns wider than the model, and the
  // tracker needs steering authority left to correct on the tightest turns.
  constexpr double kCurvatureShare = 0.75;
  // ... and slowed down in the turns to this lateral acceleration: less tyre slip, and
  // time for the lagged, rate-limited steering.
  constexpr double kLateralAccel_mps2 = 0.4;
  // The manoeuvre search keeps the body disc this far off the map's obstacles.
  constexpr double kManeuverClearance_m = 0.1;
  auto body_hits = [&](const vehicle::Pose2& q) {
    return smoother.Clearance(body_centre(q)) < body_r + kManeuverClearance_m;
  };
  // Manoeuvres are planned at 85 % of full lock: the plant's wheelbase error and
  // steering offset leave the follower no authority on a full-lock arc.
  vehicle::AckermannParams maneuver_vehicle = vc.ackermann;
  maneuver_vehicle.max_steer_rad *= 0.85;
  // A leg whose reference ends short of the goal (a wait or a detour left the robot
  // off its route) is planned again from where the robot stands, up to kRetries times.
  constexpr int kRetries = 2;
  int retries = 0;
  double leg_t_first = 0.0;
  size_t last_leg = goals.size();
  for (size_t leg = 0; leg < goals.size(); ++leg) {
    if (leg != last_leg) {
      last_leg = leg;
      retries = 0;
      leg_t_first = t;
    }
    bool retry = false;
    const vehicle::PlantState& st = plant.state();
    const Vector2d pos(st.pose.x_m, st.pose.y_m);
    // Where the route may start: the robot's position, or, when tracking error left it
    // in the inflated margin, the nearest free cell within 1.5 m.
    Vector2d free_from = pos;
    if (blocked(pos)) {
      double best = 1e18;
      const double res_m = inflated.resolution_m();
      for (double dx = -1.5; dx <= 1.5; dx += res_m) {
        for (double dy = -1.5; dy <= 1.5; dy += res_m) {
          const Vector2d q = pos + Vector2d(dx, dy);
          if (!blocked(q) && Vector2d(dx, dy).norm() < best) {
            best = Vector2d(dx, dy).norm();
            free_from = q;
          }
        }
      }
    }
    // Plan from a point ahead of the robot when the way ahead is free (2 m of straight
    // leave the smoother room for a turn at the minimum radius; else 1 m) and the plan
    // leaves within 60 degrees of the heading: the tracker drives on from where it is.
    planning::PlanResult pr;
    bool aligned = false;
    for (double ahead_m : {2.0, 1.0}) {
      if (blocked(pos) || aligned) break;
      const Vector2d ahead =
          pos + ahead_m * Vector2d(std::cos(st.pose.yaw_rad), std::sin(st.pose.yaw_rad));
      bool free = true;
      for (double f = 0.0; f <= 1.0 && free; f += 0.05) free = !blocked(pos + f * (ahead - pos));
      if (!free) continue;
      pr = planner.PlanWorld(ahead, goals[leg], po);
      if (pr.status != planning::PlanStatus::kSolved) break;
      const Vector2d d0 = pr.points_m.size() >= 2 ? Vector2d(pr.points_m[1] - pr.points_m[0])
                                                  : Vector2d(ahead - pos);
      aligned = std::abs(std::remainder(std::atan2(d0.y(), d0.x()) - st.pose.yaw_rad, 2 * M_PI)) <=
                M_PI / 3;
    }
    if (!aligned) pr = planner.PlanWorld(free_from, goals[leg], po);
    if (pr.status != planning::PlanStatus::kSolved) {
      event(fmt::format("goal {} ({:.1f}, {:.1f}) unreachable: {} -- skipped", leg + 1,
                        goals[leg].x(), goals[leg].y(), pr.message));
      continue;
    }
    // Otherwise a manoeuvre first (forward and reverse arcs, planning/maneuver.h) onto
    // the plan, a few metres along it and along its direction there.
    std::vector<vehicle::PathFollower> maneuver;
    double s_entry = 0.0;
    if (!aligned) {
      const double plan_length = Length(pr.points_m);
      for (double s_e : {2.5, 1.5, 4.0}) {
        s_e = std::min(s_e, 0.8 * plan_length);
        const std::vector<Vector2d> rest = From(pr.points_m, s_e);
        const Vector2d dir = rest[1] - rest[0];
        const vehicle::Pose2 entry{rest[0].x(), rest[0].y(), std::atan2(dir.y(), dir.x())};
        const planning::ManeuverResult mr =
            planning::PlanManeuver(st.pose, entry, maneuver_vehicle, body_hits);
        if (!mr.found) continue;
        for (const auto& seg : mr.segments)
          maneuver.emplace_back(vc.ackermann, seg.poses, seg.reverse);
        std::vector<Vector2d> drawn;
        for (const auto& seg : mr.segments)
          for (const auto& q : seg.poses) drawn.emplace_back(q.x_m, q.y_m);
        lines.push_back({drawn, {160, 60, 200}, 2, res.maneuvers == 0 ? "manoeuvre" : ""});
        ++res.maneuvers;
        s_entry = s_e;
        event(
            fmt::format("manoeuvre onto the route first: {:.1f} m in {} stretch{} ({} gear "
                        "change{}, {} expansions)",
                        mr.length_m, mr.segments.size(), mr.segments.size() > 1 ? "es" : "",
                        mr.gear_changes, mr.gear_changes == 1 ? "" : "s", mr.expansions));
        break;
      }
      if (maneuver.empty())
        event("no manoeuvre onto the route found: the tracker drives from here");
    }
    const planning::PlanResult plan = pr;
    const double t_leg0 = t;
    const size_t leg_index = leg;
    planning::ReferenceOptions ro;
    ro.max_speed_mps = m.speed_mps;
    ro.max_lateral_accel_mps2 = kLateralAccel_mps2;
    ro.dt_s = 0.01;
    vehicle::ReferenceTrajectory ref;
    std::vector<Vector2d> current_path;
    // The tracked leg from the robot's position: smoothed, timed, and with pedestrians
    // crossing it about when the robot gets there.
    auto start_tracking = [&]() {
      const vehicle::PlantState& s0 = plant.state();
      const Vector2d p0(s0.pose.x_m, s0.pose.y_m);
      std::vector<Vector2d> path = {p0};
      if (maneuver.empty()) {
        path.insert(path.end(), plan.points_m.begin(), plan.points_m.end());
      } else {
        const std::vector<Vector2d> rest = From(plan.points_m, s_entry);
        path.insert(path.end(), rest.begin() + 1, rest.end());
      }
      planning::SmootherOptions so;
      so.max_curvature_inv_m = kCurvatureShare * std::tan(vc.ackermann.max_steer_rad) / wheelbase;
      so.clearance_m = body_r + m.margin_m + 0.1;
      const planning::SmoothResult sr = smoother.Smooth(path, so);
      if (sr.smoothed) path = sr.points_m;
      lines.push_back({path, {30, 90, 220}, 2, leg_index == 0 ? "plan (improved A* + NLopt)" : ""});
      ro.start_speed_mps = std::clamp(s0.v_mps, 0.0, m.speed_mps);
      ref = ToTrajectory(planning::MakeReference(path, ro), t, fmt::format("leg{}", leg_index + 1));
      const double length = ref.length_m();
      event(
          fmt::format("goal {} ({:.1f}, {:.1f}): planned {:.1f} m ({:.1f} ms), reference {:.1f} s",
                      leg_index + 1, goals[leg_index].x(), goals[leg_index].y(), length,
                      plan.summary.total_time_s * 1e3, ref.end_time_s() - t));
      for (int k = 0; k < m.obstacles_per_leg; ++k) {
        const double frac = (k + 1.0) / (m.obstacles_per_leg + 1.0) + 0.1 * (uni(rng) - 0.5);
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
        const Vector2d vel = -side * 0.6 * normal;
        const Vector2d w0 = p_cross - kWalkerLife_s * vel;
        walkers.push_back({w0, vel, t_cross, 0.3, w0, w0});
      }
      current_path = path;
    };
    size_t stretch = 0;
    bool tracking = maneuver.empty();
    if (tracking) start_tracking();
    bool done = false, waiting = false, guarding = false;
    int hint = -1;
    // Stop on the spot and wait: the reference holds the current pose.
    auto hold_here = [&]() {
      const vehicle::Pose2& q = plant.state().pose;
      waiting = true;
      ++res.waits;
      std::vector<vehicle::ReferenceState> hold(2);
      hold[0].t_s = t;
      hold[1].t_s = t + 1e3;
      for (auto& h : hold) {
        h.x_m = q.x_m;
        h.y_m = q.y_m;
        h.yaw_rad = q.yaw_rad;
      }
      ref = vehicle::ReferenceTrajectory(hold, ref.name());
      hint = -1;
    };
    while (!done) {
      const vehicle::PlantState& s = plant.state();
      const Vector2d p(s.pose.x_m, s.pose.y_m);
      // Local avoidance every 0.5 s (Eq. 8 detour), on the predicted walkers.
      if (tracking && tick % 15 == 0 && !walkers.empty()) {
        std::vector<planning::MovingObstacle> obs;
        for (const Walker& w : walkers) {
          if (w.Present(t) && (w.position_m - p).norm() < 15.0)
            obs.push_back({w.position_m, w.moving_mps, w.radius_m});
        }
        planning::AvoidanceOptions ao;
        ao.robot_radius_m = body_r;
        ao.speed_mps = std::max(0.3, s.v_mps);
        const double s_robot = ArcLengthOf(current_path, p);
        const planning::AvoidanceResult av =
            planning::AvoidMovingObstacles(current_path, s_robot, obs, &inflated, ao);
        if (waiting && !av.blocked) {  // the way is clear again: go on along the path
          waiting = false;
          planning::ReferenceOptions rr = ro;
          rr.start_speed_mps = std::clamp(s.v_mps, 0.0, m.speed_mps);
          ref = ToTrajectory(
              planning::MakeReference(From(current_path, ArcLengthOf(current_path, p)), rr), t,
              ref.name());
          hint = -1;
          event("the way is clear: going on");
        } else if (av.replaced) {
          waiting = false;
          ++res.detours;
          current_path = av.path_m;
          planning::ReferenceOptions rr = ro;
          rr.start_speed_mps = std::clamp(s.v_mps, 0.0, m.speed_mps);
          ref = ToTrajectory(
              planning::MakeReference(From(current_path, ArcLengthOf(current_path, p)), rr), t,
              ref.name());
          hint = -1;
          lines.push_back({av.path_m, {250, 150, 0}, 2, res.detours == 1 ? "Bezier detour" : ""});
          event(fmt::format("moving obstacle ahead: detour with offset {:+.1f} m", av.offset_m));
        } else if (av.blocked && !waiting) {
          // No detour clears it: stop on the spot and wait (re-checked every 0.5 s).
          hold_here();
          event("moving obstacle ahead, no detour: stopping to wait (" + av.message + ")");
        }
      }
      vehicle::Pose2 meas = s.pose;
      if (estimated) {
        if (listener.max_jump_m > 0.3) {
          event(fmt::format("map layer: the pose corrected by {:.2f} m", listener.max_jump_m));
        }
        listener.max_jump_m = 0.0;
        localizer.Update(t);
        recovering = localizer.status() == estimation::LocalizationStatus::kLost;
        const opt::SE2 T = localizer.T_map_base();
        meas = {T.x(), T.y(), last_meas_yaw + std::remainder(T.angle() - last_meas_yaw, 2 * M_PI)};
        if (localizer.status() != last_status) {
          last_status = localizer.status();
          event(fmt::format("localization {}", estimation::ToString(last_status)));
          if (last_status == estimation::LocalizationStatus::kLost) ++res.localization_losses;
        }
      } else if (noisy) {
        meas.x_m += profile.feedback.position_sigma_m * gauss(rng);
        meas.y_m += profile.feedback.position_sigma_m * gauss(rng);
        meas.yaw_rad += profile.feedback.yaw_sigma_rad * gauss(rng);
      }
      last_meas_yaw = meas.yaw_rad;
      vehicle::TrackingCommand cmd;
      std::string source = "maneuver";
      if (!tracking) {
        const vehicle::PathFollower::Command fc = maneuver[stretch].Compute(meas, s.steer_rad);
        cmd.v_mps = fc.v_mps;
        cmd.steer_rad = fc.steer_rad;
        if (fc.done && std::abs(s.v_mps) < 0.05 && ++stretch == maneuver.size()) {
          tracking = true;  // on the route: the tracker takes over from here
          controller->Reset();
          start_tracking();
          hint = -1;
        }
      }
      if (tracking) {
        cmd = controller->Compute(ref, {t, meas});
        source = vehicle::ToString(cmd.source);
        if (cmd.source == vehicle::CommandSource::kOptimal) {
          res.solve_us.push_back(cmd.solve_time_s * 1e6);
        } else {
          ++res.fallbacks;
        }
        if (cmd.source != last_source) {  // each change of the command's source is told
          event(cmd.source == vehicle::CommandSource::kOptimal
                    ? std::string("controller solving again")
                    : fmt::format("controller fallback ({}): {}", vehicle::ToString(cmd.source),
                                  cmd.message));
          last_source = cmd.source;
        }
      }
      // Lost localization: stop where it stands (and wait for the map layer to recover).
      if (estimated && localizer.status() == estimation::LocalizationStatus::kLost) {
        cmd.v_mps = 0.0;
        if (tracking && !waiting) hold_here();
      }
      // Protective stop (the safety field of a real robot's scanner): a pedestrian close
      // in the direction of travel stops the robot, whatever the planner thinks.
      const Vector2d centre = body_centre(s.pose);
      const Vector2d travel = (cmd.v_mps >= 0.0 ? 1.0 : -1.0) *
                              Vector2d(std::cos(s.pose.yaw_rad), std::sin(s.pose.yaw_rad));
      bool guard = false;
      for (const Walker& w : walkers) {
        const Vector2d rel = w.position_m - centre;
        const double gap = rel.norm() - w.radius_m - body_r;
        guard =
            guard || (w.Present(t) && gap < 0.3 + 0.8 * std::abs(s.v_mps) && rel.dot(travel) > 0.0);
      }
      if (guard) {
        cmd.v_mps = 0.0;
        if (!guarding) {
          ++res.protective_stops;
          event("protective stop: a pedestrian close ahead");
        }
        if (tracking && !waiting) hold_here();
      }
      guarding = guard;
      // Checks: the body disc (centre L/2 ahead of the rear axle) against the map and
      // the walkers.
      const double clearance = smoother.Clearance(centre);
      double obstacle = 1e9;
      for (Walker& w : walkers) {
        if (w.Present(t))
          obstacle = std::min(obstacle, (w.position_m - centre).norm() - w.radius_m);
        w.Step(t, control_dt, centre, body_r, s.v_mps);
      }
      if (clearance < body_r) {
        if (res.static_hits == 0)
          event(fmt::format("COLLISION with the map (clearance {:.2f} m)", clearance));
        res.contacts += !in_static_contact;
        ++res.static_hits;
      }
      if (obstacle < body_r) {
        if (res.dynamic_hits == 0) event(fmt::format("COLLISION with a moving obstacle"));
        res.contacts += !in_dynamic_contact;
        ++res.dynamic_hits;
      }
      in_static_contact = clearance < body_r;
      in_dynamic_contact = obstacle < body_r;
      res.min_clearance = std::min(res.min_clearance, clearance - body_r);
      res.min_obstacle = std::min(res.min_obstacle, obstacle - body_r);
      // Cross-track error of the tracked legs (not of the manoeuvres).
      double crosstrack = maneuver.empty()
                              ? 0.0
                              : maneuver[std::min(stretch, maneuver.size() - 1)].CrossTrack(s.pose);
      if (tracking) {
        const vehicle::PathProjection proj = ref.Project(p.x(), p.y(), hint);
        hint = proj.segment;
        crosstrack = proj.distance_m;
        xt2.push_back(crosstrack * crosstrack);
      }
      ate2.push_back(std::pow(meas.x_m - p.x(), 2) + std::pow(meas.y_m - p.y(), 2));
      if (m.record)
        csv << t << ',' << leg + 1 << ',' << p.x() << ',' << p.y() << ',' << s.pose.yaw_rad << ','
            << meas.x_m << ',' << meas.y_m << ',' << meas.yaw_rad << ',' << crosstrack << ','
            << clearance << ',' << obstacle << ',' << cmd.v_mps << ',' << cmd.steer_rad << ','
            << source << ',' << cmd.solve_time_s * 1e6 << '\n';
      auto stamped = [&](const vehicle::Pose2& q) {
        estimation::StampedPose sp;
        sp.t_s = t;
        sp.position = {q.x_m, q.y_m, 0.0};
        sp.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(q.yaw_rad, Eigen::Vector3d::UnitZ()));
        return sp;
      };
      if (m.record && tick % 3 == 0) {
        res.truth_tum.push_back(stamped(s.pose));
        res.est_tum.push_back(stamped(meas));
        driven.push_back(p);
        estimate_path.emplace_back(meas.x_m, meas.y_m);
      }
      // Faults due in the coming tick.
      listener.drop_scans = listener.freeze_odometry = false;
      QpFailureSwitch() = false;
      for (const Fault& f : m.faults) {
        const bool starts =
            f.t_s >= t && f.t_s < t + control_dt && f.kind != FaultKind::kBlockedGoal;
        if (starts) {
          event(fmt::format("FAULT {}{}", FaultName(f.kind),
                            f.duration_s > 0 ? fmt::format(" for {:.1f} s", f.duration_s) : ""));
        }
        const bool on = f.Active(t + control_dt) || starts;
        switch (f.kind) {
          case FaultKind::kLidarDropout:
            listener.drop_scans = listener.drop_scans || on;
            break;
          case FaultKind::kOdometryFreeze:
            listener.freeze_odometry = listener.freeze_odometry || on;
            break;
          case FaultKind::kSolverFailure:
            QpFailureSwitch() = QpFailureSwitch() || f.Active(t);
            break;
          case FaultKind::kImuSpike:
            listener.imu_spike = listener.imu_spike || starts;
            break;
          case FaultKind::kKidnap:
            if (starts) {  // 1 m to the left, or to the right if the left is not free
              const vehicle::Pose2 q = plant.state().pose;
              const Vector2d left(-std::sin(q.yaw_rad), std::cos(q.yaw_rad));
              vehicle::Pose2 to = q;
              for (double side : {1.0, -1.0}) {
                to = {q.x_m + side * left.x(), q.y_m + side * left.y(), q.yaw_rad};
                if (!body_hits(to)) break;
              }
              sim.Relocate(to);
            }
            break;
          case FaultKind::kBlockedGoal:
            break;
        }
      }
      for (int i = 0; i < steps_per_tick; ++i) plant.Step(cmd.v_mps, cmd.steer_rad);
      t += control_dt;
      ++tick;
      const Vector2d q(plant.state().pose.x_m, plant.state().pose.y_m);
      if (tracking && (q - goals[leg]).norm() < 0.5 && t >= ref.end_time_s() - 1.0) {
        ++res.reached;
        res.leg_times_s.push_back(t - leg_t_first);
        done = true;
        event(fmt::format("goal {} reached ({:.2f} m from it)", leg + 1, (q - goals[leg]).norm()));
      } else if (tracking && !waiting && t > ref.end_time_s() + 3.0 &&
                 std::abs(plant.state().v_mps) < 0.05 && retries < kRetries) {
        done = retry = true;
        ++retries;
        event(
            fmt::format("goal {} not reached at the end of its reference ({:.2f} m from it): "
                        "planning again",
                        leg + 1, (q - goals[leg]).norm()));
      } else if ((tracking && !waiting && t > ref.end_time_s() + 15.0) || t - t_leg0 > 300.0) {
        done = true;
        event(fmt::format("goal {} NOT reached ({:.2f} m from it when the time ran out)", leg + 1,
                          (q - goals[leg]).norm()));
      }
    }
    if (retry) --leg;  // the same leg again (unsigned wrap-around at 0 is undone by ++leg)
  }

  QpFailureSwitch() = false;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.sim_time_s = t;
  res.xt_rmse = std::sqrt(Mean(xt2));
  res.ate = std::sqrt(Mean(ate2));
  if (m.record) {
    res.csv = csv.str();
    lines.push_back({driven, {220, 30, 30}, 2, "driven (true)"});
    lines.push_back({estimate_path, {20, 160, 60}, 1, "estimate (the pose the stack sees)"});
    for (const Walker& w : walkers) {
      lines.push_back(
          {{w.first_m, w.last_m}, {140, 140, 140}, 1, &w == &walkers.front() ? "pedestrians" : ""});
    }
  }
  return res;
}

std::string LocalizationLabel(const MissionSpec& m) {
  if (m.localization == Localization::kFeedback)
    return "the profile's feedback (true pose + noise)";
  return m.field ? "dual layer: EKF (wheel odometry + IMU) + scan-to-map on the map"
                 : "EKF (wheel odometry + IMU) only: no map layer";
}

// The mission's inputs that do not depend on the map: vehicle, profile, controller.
MissionSpec BaseSpec(const MissionArgs& a) {
  MissionSpec m;
  m.vehicle = LoadVehicleFile(a.vehicle);
  m.profile = LoadProfileByName(a.profile);
  std::string config = a.config;
  if (config.empty() && m.profile.name == "realistic") {
    config = SourceFile("data/configs/tracking_realistic.yaml");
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
  // The mission speed is a speed limit: the tracker may speed up by a quarter to catch
  // up with its reference, not race round a loop at the vehicle's top speed.
  m.controller.vehicle.max_speed_mps =
      std::min(m.controller.vehicle.max_speed_mps, 1.25 * a.speed_mps);
  m.obstacles_per_leg = a.obstacles_per_leg;
  m.margin_m = a.margin_m;
  m.localization =
      a.localization == "feedback" ? Localization::kFeedback : Localization::kEstimator;
  m.seed = a.seed;
  return m;
}

int RunDemo(const DemoArgs& a) {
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
    if (f.kind == FaultKind::kSolverFailure && m.controller.controller == "agmpc_nlp")
      throw InputError("--fault solver_failure: needs a QP controller (mpc or agmpc)");
    if (f.kind == FaultKind::kBlockedGoal && f.goal > static_cast<int>(m.goals.size()))
      throw InputError(
          fmt::format("--fault blocked_goal@{}: there are {} goals", f.goal, m.goals.size()));
  }
  const planning::OccupancyGrid inflated =
      planning::Inflate(raw, m.vehicle.half_width_m + a.margin_m);
  const planning::PathSmoother smoother(raw, inflated);
  if (BlockedOn(inflated, {start[0], start[1]})) {
    throw InputError(
        fmt::format("--start {}: inside an (inflated) obstacle or outside the map", a.start));
  }
  m.raw = &raw;
  m.inflated = &inflated;
  m.smoother = &smoother;
  const estimation::DistanceGrid field =
      estimation::DistanceGrid::FromOccupancyGrid(raw, kFieldTruncation_m);
  if (m.localization == Localization::kEstimator) m.field = &field;
  m.start = {start[0], start[1], start.size() > 2 ? start[2] : 0.0};
  fs::create_directories(a.out);
  fmt::print("strnav demo: {} goals on {} ({} profile, {} at {:.1f} m/s, seed {})\n",
             m.goals.size(), a.map, profile.name, m.controller.controller, a.speed_mps, a.seed);
  fmt::print("  localization: {}\n", LocalizationLabel(m));
  const MissionResult r = RunMission(m);

  nlohmann::json j;
  j["goals_total"] = r.goals;
  j["goals_reached"] = r.reached;
  j["collisions"] = r.contacts;
  j["collision_ticks"] = {{"map", r.static_hits}, {"moving_obstacles", r.dynamic_hits}};
  j["min_clearance_m"] = r.min_clearance;
  j["min_obstacle_distance_m"] = r.min_obstacle;
  j["rmse_crosstrack_m"] = r.xt_rmse;
  j["localization_ate_m"] = r.ate;
  j["localization"] = LocalizationLabel(m);
  j["localization_losses"] = r.localization_losses;
  j["solve_us"] = {
      {"median", Percentile(r.solve_us, 0.5)},
      {"p99", Percentile(r.solve_us, 0.99)},
      {"max", r.solve_us.empty() ? 0.0 : *std::max_element(r.solve_us.begin(), r.solve_us.end())}};
  j["controller"] = m.controller.controller;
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
  planning::RenderMapPng((fs::path(dir) / "demo.png").string(), raw, r.lines, &inflated, 2);
  WriteJsonAtomic((fs::path(dir) / "summary.json").string(), j);
  fmt::print(
      "\nsummary: {}/{} goals reached, collisions: map {} ticks, moving obstacles {} ticks; "
      "min clearance {:.2f} m beyond the body, min distance to a pedestrian {:.2f} m\n"
      "cross-track RMSE {:.3f} m, localization ATE {:.3f} m, {} detours, {} waits, {} fallbacks\n"
      "controller solve median {:.1f} us, p99 {:.1f} us; {:.1f} s simulated in {:.2f} s "
      "({:.0f}x realtime)\nwrote {}/summary.json, timeseries.csv, truth.tum, estimate.tum, "
      "demo.png\n",
      r.reached, r.goals, r.static_hits, r.dynamic_hits, r.min_clearance, r.min_obstacle, r.xt_rmse,
      r.ate, r.detours, r.waits, r.fallbacks, Percentile(r.solve_us, 0.5),
      Percentile(r.solve_us, 0.99), r.sim_time_s, r.wall_s, r.sim_time_s / r.wall_s, dir);
  return r.success() ? 0 : 1;
}

// ---- strnav bench navigation -----------------------------------------------------

struct BenchNavArgs : MissionArgs {
  std::vector<std::string> maps = {SourceFile("data/maps/demo.yaml")};
  int missions = 50;
  int goals_per_mission = 3;
  int only = -1;  ///< run only this mission (its random draws are made as in a full run)
  std::string json;
};

// The B7 keys (BENCHMARKS.md) over a set of missions. Cross-track error and ATE: the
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
  out["controller"] = cc.controller;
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
    const planning::OccupancyGrid raw = LoadMapFile(map_path);
    const planning::OccupancyGrid inflated = planning::Inflate(raw, vc.half_width_m + a.margin_m);
    const planning::PathSmoother smoother(raw, inflated);
    const estimation::DistanceGrid field =
        estimation::DistanceGrid::FromOccupancyGrid(raw, kFieldTruncation_m);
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
    for (int k = 0; k < a.missions; ++k) {
      MissionSpec m = base;
      m.raw = &raw;
      m.inflated = &inflated;
      m.smoother = &smoother;
      if (m.localization == Localization::kEstimator) m.field = &field;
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
      collisions += (r.static_hits > 0) + (r.dynamic_hits > 0);
      reached += r.reached;
      goals += r.goals;
      leg_times.insert(leg_times.end(), r.leg_times_s.begin(), r.leg_times_s.end());
      if (std::isfinite(r.xt_rmse)) xts.push_back(r.xt_rmse);
      if (std::isfinite(r.ate)) ates.push_back(r.ate);
      sim += r.sim_time_s;
      wall += r.wall_s;
      detours += r.detours;
      if (!r.success()) {
        std::string why;
        for (const auto& e : r.events) {
          if (e.find("NOT") != std::string::npos || e.find("COLLISION") != std::string::npos ||
              e.find("ERROR") != std::string::npos || e.find("unreachable") != std::string::npos) {
            why += (why.empty() ? "" : "; ") + e;
          }
        }
        std::string goals_arg;
        for (const Vector2d& g : m.goals) goals_arg += fmt::format(" {:.3f},{:.3f}", g.x(), g.y());
        failures.push_back(fmt::format(
            "mission {}: {} (reproduce: strnav demo --map {} --start "
            "{:.3f},{:.3f},{:.6f} --goals{} --seed {})",
            k, why, map_path, m.start.x_m, m.start.y_m, m.start.yaw_rad, goals_arg, m.seed));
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
    out["maps"][name] = j;
    fmt::print("{:<14} {:>8} {:>8.1f}% {:>10} {:>11.1f} {:>10.3f} {:>9.3f} {:>8} {:>8.0f}x\n", name,
               ran, 100.0 * j["success_rate"].get<double>(), collisions, Mean(leg_times),
               j["rmse_crosstrack_m"].get<double>(), j["localization_ate_m"].get<double>(), detours,
               sim / wall);
    for (const auto& f : failures) fmt::print("  {}\n", f);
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
      ->check(CLI::PositiveNumber);
  bn->add_option("--goals", b->goals_per_mission, "Goals per mission")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  bn->add_option("--only", b->only,
                 "Run only mission K (0-based) of each map, as drawn in the full run")
      ->check(CLI::NonNegativeNumber);
  AddMissionOptions(bn, b.get());
  bn->add_option("--json", b->json, "Write the figures as JSON");
  bn->callback([action, b] { *action = [b] { return RunBenchNavigation(*b); }; });

  auto a = std::make_shared<DemoArgs>();
  CLI::App* d = app.add_subcommand("demo", "The main job: plan and track a mission in simulation");
  d->add_option("--map", a->map, "map_server YAML")->capture_default_str();
  d->add_option("--start", a->start, "x,y[,yaw] start pose (m, rad)")->capture_default_str();
  d->add_option("--goals", a->goals, "Goals x,y (repeat or separate by spaces)")
      ->capture_default_str();
  AddMissionOptions(d, a.get());
  d->add_option("--out", a->out, "Output folder")->capture_default_str();
  d->add_option("--fault", a->faults,
                "Inject a fault (repeatable): lidar_dropout@T:D, odometry_freeze@T:D, "
                "imu_spike@T, kidnap@T, blocked_goal@K, solver_failure@T:D (T, D in s)");
  d->callback([action, a] { *action = [a] { return RunDemo(*a); }; });
}

}  // namespace strnav::app
