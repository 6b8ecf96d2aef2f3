#include "mission_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "stats.h"
#include "strnav/estimation/localizer.h"
#include "strnav/planning/avoidance.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/maneuver.h"
#include "strnav/planning/polyline.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/command_limits.h"
#include "strnav/vehicle/path_follower.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/scene_from_grid.h"
#include "strnav/vehicle/simulator.h"

namespace strnav::app {
namespace {

using Eigen::Vector2d;

// A pedestrian walking across the route at constant velocity: at the crossing point
// at t_cross.
// It is on the scene for kWalkerLife_s either side of the planned crossing, walks at
// constant velocity, and, like a person, waits while the robot is right in front of
// it (it does not walk into a machine); when the robot stands still for a second it
// walks round it. The robot must avoid it otherwise. `moving_mps` is its actual
// velocity (zero while it waits): what the robot's tracker of obstacles sees. It
// enters the scene (from a doorway, behind a rack) only where it is at least
// kWalkerEntryGap_m from the robot's body: when the robot is there at its time, it
// enters later, its crossing shifted by the delay (people do not appear out of thin
// air next to a vehicle). It is a 1.7 m cylinder in the simulated world, so the LiDAR
// scans (and the localization that matches them to the map) see it.
constexpr double kWalkerLife_s = 8.0;
constexpr double kWalkerEntryGap_m = 2.0;
const Vector2d kNowhere(1e6, 1e6);  // where a pedestrian off the scene is
struct Walker {
  Vector2d position_m, velocity_mps;
  double t_cross_s = 0.0, radius_m = 0.3;
  Vector2d first_m, last_m;  // for the drawing
  Vector2d moving_mps = Vector2d::Zero();
  double robot_still_s = 0.0;
  bool entered = false;
  int agent = -1;  // its id in the simulator's scene
  bool Present(double t) const { return entered && std::abs(t - t_cross_s) <= kWalkerLife_s; }
  void Step(double t, double dt, const Vector2d& robot_centre, double robot_radius,
            double robot_speed) {
    moving_mps.setZero();
    if (!entered && t >= t_cross_s - kWalkerLife_s) {
      entered = (position_m - robot_centre).norm() - radius_m - robot_radius >= kWalkerEntryGap_m;
      if (entered) t_cross_s = std::max(t_cross_s, t + kWalkerLife_s);
    }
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

// The centre of the nearest free cell of g within radius_m of p (p itself when it is
// free): rings of cells around p's cell, outwards, until a ring lies farther than the
// best cell found. std::nullopt when there is none (or p is off the grid).
std::optional<Vector2d> NearestFree(const planning::OccupancyGrid& g, const Vector2d& p,
                                    double radius_m) {
  if (!BlockedOn(g, p)) return p;
  const auto c0 = g.WorldToCell(p.x(), p.y());
  if (!c0) return std::nullopt;
  const double res = g.resolution_m();
  const int max_ring = static_cast<int>(std::ceil(radius_m / res));
  std::optional<Vector2d> best;
  double best_d = radius_m;
  for (int r = 1; r <= max_ring && (r - 0.5) * res <= best_d; ++r) {
    for (int dr = -r; dr <= r; ++dr) {
      for (int dc = -r; dc <= r; dc += (std::abs(dr) == r ? 1 : 2 * r)) {
        const planning::CellIndex c{c0->col + dc, c0->row + dr};
        if (g.IsBlocked(c)) continue;
        Vector2d q;
        g.CellToWorld(c, &q.x(), &q.y());
        const double d = (q - p).norm();
        if (d <= best_d) {
          best_d = d;
          best = q;
        }
      }
    }
  }
  return best;
}

// The simulator's sensor messages into the localizer, with the sensor faults.
struct SensorTap : vehicle::SimulatorListener {
  estimation::DualLayerLocalizer* loc = nullptr;
  opt::SE2 T_base_laser;
  int scans = 0, usable = 0;
  bool drop_scans = false, freeze_odometry = false, imu_spike = false;  // faults
  double max_jump_m = 0.0;  // the largest map-layer correction of one match (the localizer's)
  void OnEncoders(const vehicle::EncoderMsg&, const msg::Odometry& o) override {
    if (!freeze_odometry) return loc->AddOdometry(o);
    msg::Odometry frozen = o;
    frozen.linear_velocity_mps.setZero();
    frozen.angular_velocity_radps.setZero();
    loc->AddOdometry(frozen);
  }
  void OnImu(const msg::Imu& imu) override {
    if (!imu_spike) return loc->AddImu(imu);
    msg::Imu spiked = imu;
    spiked.angular_velocity_radps.z() += 20.0;
    loc->AddImu(spiked);
    imu_spike = false;
  }
  void OnScan(const msg::LaserScan& scan) override {
    if (drop_scans) return;
    const auto r = loc->AddScan(scan, T_base_laser);
    if (r) max_jump_m = std::max(max_jump_m, r->correction_m());
    scans += r.has_value();
    usable += r && r->usable;
  }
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
// A leg whose reference ends short of the goal (a wait or a detour left the robot
// off its route) is planned again from where the robot stands, up to kRetries times.
constexpr int kRetries = 2;
// The tracker takes over from a manoeuvre once the wheels are this straight (rad).
constexpr double kHandoverSteer_rad = 0.05;
// A manoeuvre the robot has left by this much (its arcs keep only kManeuverClearance_m
// off the map) is stopped and planned again from where the robot stands, up to
// kManeuverReplans times a leg.
constexpr double kManeuverOffTrack_m = 0.2;
constexpr int kManeuverReplans = 3;
// A route the smoother cannot get round a corner of is driven past that corner by a
// manoeuvre, up to kCornerManeuvers times a leg.
constexpr int kCornerManeuvers = 2;
// The margin a smoothed route may come down to where the full one leaves no smooth
// path (a lane along a wall one cell wide on the inflated grid).
constexpr double kTightMargin_m = 0.15;
// A wait ends when this many avoidance checks in a row (0.5 s apart) find the way
// clear: a crossing pedestrian's prediction flips between blocked and clear, and
// setting off and stopping every half second swings the steering lock to lock.
constexpr int kClearChecks = 2;
// A conflict with a pedestrian predicted farther ahead than this along the route, with
// no detour, slows the robot to kSlowShare of the mission speed instead of stopping it
// (stop-and-go for a crossing far ahead swings the steering and leaves the route).
constexpr double kSlowDownAhead_m = 3.0;
constexpr double kSlowShare = 0.5;
// The plant steps this many times per control tick (600 Hz at 30 Hz).
constexpr int kStepsPerTick = 20;

// How a tick left the leg.
enum class LegState { kDriving, kReached, kRetry, kFailed };

class MissionRunner {
 public:
  explicit MissionRunner(const MissionSpec& m);
  MissionRunner(const MissionRunner&) = delete;
  MissionRunner& operator=(const MissionRunner&) = delete;
  MissionResult Run();

 private:
  const std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  const MissionSpec& m_;
  const vehicle::VehicleConfig& vc_;
  const double body_r_;  // D_s: the body lies within this of its centre
  const double control_dt_;
  MissionResult res_;
  // The maps, with the blocked_goal faults' obstacles when there are any.
  std::unique_ptr<planning::OccupancyGrid> raw_own_, inflated_own_;
  std::unique_ptr<planning::PathSmoother> smoother_own_;
  const planning::OccupancyGrid* raw_ = nullptr;
  const planning::OccupancyGrid* inflated_ = nullptr;
  const planning::PathSmoother* smoother_ = nullptr;
  std::unique_ptr<planning::GridPlanner> planner_;
  // The map inflated by D_s + kTightMargin_m only, and a smoother checking on it: for
  // routes along a narrow lane, where no smooth path keeps the full margin.
  std::unique_ptr<planning::OccupancyGrid> tight_;
  std::unique_ptr<planning::PathSmoother> tight_smoother_;
  // Built on first use: most missions never need them. The raw map's distance field
  // is the normal smoother's (shared, not computed again).
  const planning::PathSmoother& TightSmoother() {
    if (!tight_smoother_) {
      tight_ = std::make_unique<planning::OccupancyGrid>(
          planning::Inflate(*raw_, vc_.half_width_m + std::min(kTightMargin_m, m_.margin_m)));
      tight_smoother_ = std::make_unique<planning::PathSmoother>(*smoother_, *tight_);
    }
    return *tight_smoother_;
  }
  // The curvature routes and detours are held to (kCurvatureShare of the vehicle's).
  double RouteCurvature() const { return kCurvatureShare * vehicle::MaxCurvature(vc_.ackermann); }
  planning::PlannerOptions po_;
  std::unique_ptr<vehicle::TrackingController> controller_;
  vehicle::AckermannParams maneuver_vehicle_;
  std::unique_ptr<vehicle::Simulator> sim_;
  // Localization.
  bool estimated_ = false, noisy_ = false;
  bool recovering_ = false;  // lost: the map layer searches a wider window
  std::unique_ptr<estimation::DualLayerLocalizer> localizer_;
  SensorTap tap_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  double last_meas_yaw_ = 0.0;
  vehicle::Pose2 pose_;  // the pose the stack sees (Localize): what it plans from
  vehicle::CommandSource last_source_ = vehicle::CommandSource::kOptimal;
  estimation::LocalizationStatus last_status_ = estimation::LocalizationStatus::kTracking;
  // The record.
  std::ostringstream csv_;
  std::vector<Vector2d> driven_, estimate_path_;
  std::vector<Walker> walkers_;
  std::vector<double> xt2_, ate2_;
  double t_ = 0.0;
  int tick_ = 0;
  // The current leg.
  size_t leg_ = 0;
  int retries_ = 0;
  double leg_t_first_ = 0.0, t_leg0_ = 0.0;
  planning::PlanResult plan_;
  std::vector<vehicle::PathFollower> maneuver_;
  double s_entry_ = 0.0;
  size_t stretch_ = 0;
  bool tracking_ = false, waiting_ = false, guarding_ = false;
  bool slowed_ = false;              // slowed down for a pedestrian's predicted crossing far ahead
  bool stopping_to_replan_ = false;  // off the manoeuvre: stopping to plan it again
  int maneuver_replans_ = 0, corner_maneuvers_ = 0;
  int clear_checks_ = 0;        // avoidance checks in a row that found the way clear, waiting
  double maneuver_from_ = 0.0;  // the manoeuvre's target lies a few metres past this
  planning::ReferenceOptions ro_;
  vehicle::ReferenceTrajectory ref_;
  // The segment hint into ref_ for the projection of the true pose (Record).
  int hint_ = -1;
  // The command layer's limits on the tracker's command (the catch-up cap and the
  // crawl steering, vehicle/command_limits.h), with the missions' values.
  vehicle::CommandLimiter limiter_;
  std::vector<Vector2d> current_path_;
  // The estimate's arc length on current_path_, followed tick by tick by a windowed
  // search (a route that passes near itself must not make it jump to another stretch).
  double route_s_ = 0.0;

  void Event(const std::string& e);
  const vehicle::PlantState& state() const { return sim_->state(); }
  bool Blocked(const Vector2d& p) const { return BlockedOn(*inflated_, p); }
  // The body disc's centre: L/2 ahead of the rear axle.
  Vector2d BodyCentre(const vehicle::Pose2& q) const;
  bool BodyHits(const vehicle::Pose2& q) const;
  void SetUpMaps();
  void SetUpLocalization();
  // The leg: plan, manoeuvre onto the plan, the tracked reference.
  bool PlanLeg();
  // Onto the plan a few metres past arc length s_from.
  void PlanManeuver(double s_from = 0.0);
  void HandOverToTracker(const vehicle::PlantState& s);
  void StartTracking();
  void HoldHere();
  // max_speed_mps > 0: at most that speed (slowing down for a pedestrian ahead).
  void RetimeFromHere(double max_speed_mps = 0.0);
  // ref_ := r, its hints reset.
  void SetReference(vehicle::ReferenceTrajectory r);
  // The rest of current_path_ from the robot's place on it (route_s_), at most
  // length_m of it, and ref_ along such a path from the robot's speed.
  std::vector<Vector2d> RouteAhead(double length_m = std::numeric_limits<double>::infinity()) const;
  void TimeAlong(const std::vector<Vector2d>& path, planning::ReferenceOptions rr);
  // route_s_ for the estimate p (a windowed search from the last one).
  void FollowRoute(const Vector2d& p);
  // The tick: avoidance, localization, command, safety, checks, faults, the plant.
  LegState Tick();
  void Avoid(const vehicle::PlantState& s, const Vector2d& p);
  vehicle::Pose2 Localize(const vehicle::PlantState& s);
  vehicle::TrackingCommand Command(const vehicle::PlantState& s, const vehicle::Pose2& meas,
                                   std::string* source);
  void Safety(const vehicle::PlantState& s, vehicle::TrackingCommand* cmd);
  Vector2d CrawlTarget() const;
  void Record(const vehicle::PlantState& s, const vehicle::Pose2& meas,
              const vehicle::TrackingCommand& cmd, const std::string& source);
  void InjectFaults();
  LegState LegEnd();
};

MissionRunner::MissionRunner(const MissionSpec& m)
    : m_(m),
      vc_(m.vehicle),
      body_r_(m.vehicle.half_width_m),
      control_dt_(1.0 / m.vehicle.control_rate_hz),
      rng_(m.seed),
      limiter_(m.vehicle.ackermann, vehicle::CommandLimitOptions::Missions()) {
  res_.goals = static_cast<int>(m.goals.size());
  SetUpMaps();
  vehicle::ControllerConfig controller_config = m.controller;
  const bool solver_faults = std::any_of(m.faults.begin(), m.faults.end(), [](const Fault& f) {
    return f.kind == FaultKind::kSolverFailure;
  });
  if (solver_faults) {
    RegisterFaultInjectionQp();
    controller_config.solver = "fault_injection";
  }
  controller_ = vehicle::CreateController(controller_config);
  planner_ = std::make_unique<planning::GridPlanner>(*inflated_);
  po_.kind = planning::PlannerKind::kImproved;
  // Manoeuvres are planned at 85 % of full lock: the plant's wheelbase error and
  // steering offset leave the follower no authority on a full-lock arc.
  maneuver_vehicle_ = vc_.ackermann;
  maneuver_vehicle_.max_steer_rad *= 0.85;
  // The simulator: the profile's plant at 600 Hz, the map's occupied cells as 2 m
  // columns for the LiDAR, wheel encoders, an IMU and a 2D LiDAR.
  vehicle::SimulatorConfig sc;
  sc.rate_hz = kStepsPerTick / control_dt_;
  sc.profile = m.profile;
  sc.nominal = m.controller.vehicle;
  sc.sensors = MissionSensors();
  vehicle::Scene scene;
  vehicle::AddGridToScene(*raw_, 2.0, &scene);
  sim_ = std::make_unique<vehicle::Simulator>(sc, std::move(scene), m.seed);
  sim_->Reset(m.start);
  const vehicle::Mount& lidar_mount = sc.sensors.lidar_2d.mount;
  tap_.T_base_laser = opt::SE2(lidar_mount.x_m, lidar_mount.y_m, lidar_mount.yaw_rad);
  SetUpLocalization();
  controller_->Reset();
  noisy_ = m.profile.feedback.source == vehicle::FeedbackParams::Source::kNoisyTruth;
  last_meas_yaw_ = m.start.yaw_rad;
  pose_ = m.start;
  csv_.precision(9);
  csv_ << "t,leg,x,y,yaw,x_meas,y_meas,yaw_meas,crosstrack,clearance,obstacle_distance,cmd_v,"
          "cmd_steer,source,solve_us\n";
}

// Fault blocked_goal: an obstacle 1 m across on the goal, in the world and the map.
void MissionRunner::SetUpMaps() {
  for (const Fault& f : m_.faults) {
    if (f.kind != FaultKind::kBlockedGoal || f.goal > static_cast<int>(m_.goals.size())) continue;
    if (!raw_own_) raw_own_ = std::make_unique<planning::OccupancyGrid>(*m_.raw);
    const Vector2d g = m_.goals[static_cast<size_t>(f.goal - 1)];
    for (double dx = -0.5; dx <= 0.5; dx += 0.5 * raw_own_->resolution_m()) {
      for (double dy = -0.5; dy <= 0.5; dy += 0.5 * raw_own_->resolution_m()) {
        const auto c = raw_own_->WorldToCell(g.x() + dx, g.y() + dy);
        if (c && dx * dx + dy * dy <= 0.25) raw_own_->set(*c, planning::Cell::kOccupied);
      }
    }
  }
  if (raw_own_) {
    inflated_own_ = std::make_unique<planning::OccupancyGrid>(
        planning::Inflate(*raw_own_, vc_.half_width_m + m_.margin_m));
    smoother_own_ = std::make_unique<planning::PathSmoother>(*raw_own_, *inflated_own_);
  }
  raw_ = raw_own_ ? raw_own_.get() : m_.raw;
  inflated_ = inflated_own_ ? inflated_own_.get() : m_.inflated;
  smoother_ = smoother_own_ ? smoother_own_.get() : m_.smoother;
}

// The localization the controller and the planner see: the dual-layer estimator on
// the simulated sensors, or (MissionSpec::localization == kFeedback) the profile's
// feedback pose (the truth with its noise).
void MissionRunner::SetUpLocalization() {
  // The map layer: scan-to-map (Ceres on the map's distance field, scan_to_map.h);
  // while localization is lost, with a wider search window to find the robot again.
  estimation::MapMatcher matcher;
  if (m_.field) {
    matcher = [this](const std::vector<Vector2d>& points, const opt::SE2& prediction) {
      estimation::ScanToMapOptions o;
      if (recovering_) {
        o.search_below_inliers = 1.0;
        o.search_window_m = 1.5;
        o.search_window_rad = 0.5;
        o.search_step_rad = 0.02;
        o.max_jump_m = 2.0;
      }
      const estimation::ScanToMapResult r =
          estimation::MatchScanToMap(*m_.field, points, prediction, o);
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
  lo.scan_odometry_every = m_.scan_odometry_every;
  localizer_ = std::make_unique<estimation::DualLayerLocalizer>(
      opt::SE2(m_.start.x_m, m_.start.y_m, m_.start.yaw_rad), matcher, lo);
  tap_.loc = localizer_.get();
  estimated_ = m_.localization == Localization::kEstimator;
  if (estimated_) sim_->set_listener(&tap_);
}

void MissionRunner::Event(const std::string& e) {
  res_.events.push_back(fmt::format("t={:.1f}s {}", t_, e));
  if (m_.verbose) fmt::print("  [{:6.1f} s] {}\n", t_, e);
}

Vector2d MissionRunner::BodyCentre(const vehicle::Pose2& q) const {
  return Vector2d(q.x_m, q.y_m) +
         0.5 * vc_.ackermann.wheelbase_m * Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
}

bool MissionRunner::BodyHits(const vehicle::Pose2& q) const {
  return smoother_->Clearance(BodyCentre(q)) < body_r_ + kManeuverClearance_m;
}

MissionResult MissionRunner::Run() {
  const std::vector<Vector2d>& goals = m_.goals;
  size_t last_leg = goals.size();
  for (leg_ = 0; leg_ < goals.size(); ++leg_) {
    if (leg_ != last_leg) {
      last_leg = leg_;
      retries_ = 0;
      leg_t_first_ = t_;
    }
    if (!PlanLeg()) continue;
    LegState state = LegState::kDriving;
    while (state == LegState::kDriving) state = Tick();
    if (state == LegState::kRetry) --leg_;  // the same leg again (wrap-around at 0 undone by ++)
  }
  QpFailureSwitch() = false;
  res_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  res_.sim_time_s = t_;
  res_.xt_rmse = std::sqrt(Mean(xt2_));
  res_.ate = std::sqrt(Mean(ate2_));
  if (m_.record) {
    res_.csv = csv_.str();
    res_.lines.push_back({driven_, {220, 30, 30}, 2, "driven (true)"});
    res_.lines.push_back({estimate_path_, {20, 160, 60}, 1, "estimate (the pose the stack sees)"});
    for (const Walker& w : walkers_) {
      res_.lines.push_back({{w.first_m, w.last_m},
                            {140, 140, 140},
                            1,
                            &w == &walkers_.front() ? "pedestrians" : ""});
    }
  }
  return std::move(res_);
}

// Plans the current leg from where the robot stands; false when the goal is
// unreachable (the leg is skipped).
bool MissionRunner::PlanLeg() {
  const vehicle::Pose2& q = pose_;
  const Vector2d pos(q.x_m, q.y_m);
  const Vector2d goal = m_.goals[leg_];
  // Where the route may start: the robot's position, or, when tracking error left it
  // in the inflated margin, the nearest free cell within 1.5 m.
  const Vector2d free_from = NearestFree(*inflated_, pos, 1.5).value_or(pos);
  // Plan from a point ahead of the robot when the way ahead is free (2 m of straight
  // leave the smoother room for a turn at the minimum radius; else 1 m) and the plan
  // leaves within 60 degrees of the heading: the tracker drives on from where it is.
  planning::PlanResult pr;
  bool aligned = false;
  for (double ahead_m : {2.0, 1.0}) {
    if (Blocked(pos) || aligned) break;
    const Vector2d ahead = pos + ahead_m * Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
    bool free = true;
    for (double f = 0.0; f <= 1.0 && free; f += 0.05) free = !Blocked(pos + f * (ahead - pos));
    if (!free) continue;
    pr = planner_->PlanWorld(ahead, goal, po_);
    if (pr.status != planning::PlanStatus::kSolved) break;
    const Vector2d d0 =
        pr.points_m.size() >= 2 ? Vector2d(pr.points_m[1] - pr.points_m[0]) : Vector2d(ahead - pos);
    aligned =
        std::abs(std::remainder(std::atan2(d0.y(), d0.x()) - q.yaw_rad, 2 * M_PI)) <= M_PI / 3;
  }
  if (!aligned) pr = planner_->PlanWorld(free_from, goal, po_);
  if (pr.status != planning::PlanStatus::kSolved) {
    Event(fmt::format("goal {} ({:.1f}, {:.1f}) unreachable: {} -- skipped", leg_ + 1, goal.x(),
                      goal.y(), pr.message));
    return false;
  }
  plan_ = pr;
  maneuver_.clear();
  s_entry_ = 0.0;
  if (!aligned) PlanManeuver();
  t_leg0_ = t_;
  ro_ = {};
  ro_.max_speed_mps = m_.speed_mps;
  ro_.max_lateral_accel_mps2 = kLateralAccel_mps2;
  ro_.dt_s = 0.01;
  SetReference({});
  current_path_.clear();
  route_s_ = 0.0;
  stretch_ = 0;
  tracking_ = maneuver_.empty();
  if (tracking_) StartTracking();
  waiting_ = guarding_ = stopping_to_replan_ = false;
  maneuver_replans_ = corner_maneuvers_ = 0;
  return true;
}

// A manoeuvre first (forward and reverse arcs, planning/maneuver.h) onto the plan, a
// few metres along it and along its direction there.
void MissionRunner::PlanManeuver(double s_from) {
  maneuver_from_ = s_from;
  const double plan_length = planning::PolylineLength(plan_.points_m);
  for (double s_e : {2.5, 1.5, 4.0}) {
    s_e = std::min(s_from + s_e, std::max(s_from + 0.5, 0.8 * plan_length));
    const std::vector<Vector2d> rest = planning::PolylineFrom(plan_.points_m, s_e);
    const Vector2d dir = rest[1] - rest[0];
    const vehicle::Pose2 entry{rest[0].x(), rest[0].y(), std::atan2(dir.y(), dir.x())};
    const planning::ManeuverResult mr = planning::PlanManeuver(
        pose_, entry, maneuver_vehicle_, [this](const vehicle::Pose2& q) { return BodyHits(q); });
    if (!mr.found) continue;
    for (const auto& seg : mr.segments)
      maneuver_.emplace_back(vc_.ackermann, seg.poses, seg.reverse);
    std::vector<Vector2d> drawn;
    for (const auto& seg : mr.segments)
      for (const auto& q : seg.poses) drawn.emplace_back(q.x_m, q.y_m);
    res_.lines.push_back({drawn, {160, 60, 200}, 2, res_.maneuvers == 0 ? "manoeuvre" : ""});
    ++res_.maneuvers;
    s_entry_ = s_e;
    Event(fmt::format(
        "manoeuvre onto the route first: {:.1f} m in {} stretch{} ({} gear change{}, {} "
        "expansions)",
        mr.length_m, mr.segments.size(), mr.segments.size() > 1 ? "es" : "", mr.gear_changes,
        mr.gear_changes == 1 ? "" : "s", mr.expansions));
    return;
  }
  Event("no manoeuvre onto the route found: the tracker drives from here");
}

// Arc length of the first vertex of a polyline where it turns by more than 30 degrees
// (0 if none).
double FirstCorner(const std::vector<Vector2d>& path) {
  double s = 0.0;
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const Vector2d a = path[i] - path[i - 1], b = path[i + 1] - path[i];
    s += a.norm();
    if (a.norm() > 1e-6 && b.norm() > 1e-6 &&
        std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))) > M_PI / 6) {
      return s;
    }
  }
  return 0.0;
}

// The tracked leg from the robot's position: smoothed, timed, and with pedestrians
// crossing it about when the robot gets there.
void MissionRunner::StartTracking() {
  const vehicle::PlantState& s0 = state();  // its speed: the wheel encoders'
  const Vector2d p0(pose_.x_m, pose_.y_m);
  std::vector<Vector2d> path = {p0};
  if (s_entry_ <= 0.0) {  // no manoeuvre: the plan from its start
    path.insert(path.end(), plan_.points_m.begin(), plan_.points_m.end());
  } else {
    const std::vector<Vector2d> rest = planning::PolylineFrom(plan_.points_m, s_entry_);
    path.insert(path.end(), rest.begin() + 1, rest.end());
  }
  planning::SmootherOptions so;
  so.max_curvature_inv_m = RouteCurvature();
  so.clearance_m = body_r_ + m_.margin_m + 0.1;
  // Where the route cannot turn at that curvature without leaving the free space (a
  // tight turn in a narrow aisle), the smoother keeps the pruned A* polyline, whose
  // corners no car can follow: then a smaller clearance is tried (a tighter curvature
  // would be beyond what the plant follows), and a manoeuvre past the corner below.
  planning::SmoothResult sr = smoother_->Smooth(path, so);
  if (!sr.smoothed) {
    so.clearance_m = body_r_ + m_.margin_m;
    sr = smoother_->Smooth(path, so);
  }
  if (!sr.smoothed) sr = TightSmoother().Smooth(path, so);  // on the tight grid
  if (sr.smoothed) path = sr.points_m;
  if (!sr.smoothed && corner_maneuvers_ < kCornerManeuvers) {
    // The pruned polyline has a corner no smooth path within the free space gets
    // round (a turn into a narrow aisle): a manoeuvre, with reverse arcs, past it.
    const double s_corner = FirstCorner(path);
    if (s_corner > 0.0) {
      ++corner_maneuvers_;
      plan_.points_m = path;
      maneuver_.clear();
      stretch_ = 0;
      PlanManeuver(s_corner);
      if (!maneuver_.empty()) {
        tracking_ = false;
        Event(
            fmt::format("the route cannot be smoothed round its corner {:.1f} m ahead ({}): "
                        "manoeuvring past it",
                        s_corner, sr.message));
        return;
      }
      s_entry_ = 0.0;
    }
  }
  res_.lines.push_back({path, {30, 90, 220}, 2, leg_ == 0 ? "plan (improved A* + NLopt)" : ""});
  ro_.start_speed_mps = std::clamp(s0.v_mps, 0.0, m_.speed_mps);
  SetReference(
      ToTrajectory(planning::MakeReference(path, ro_), t_, fmt::format("leg{}", leg_ + 1)));
  const double length = ref_.length_m();
  const Vector2d goal = m_.goals[leg_];
  Event(fmt::format("goal {} ({:.1f}, {:.1f}): planned {:.1f} m ({:.1f} ms), reference {:.1f} s{}",
                    leg_ + 1, goal.x(), goal.y(), length, plan_.summary.total_time_s * 1e3,
                    ref_.end_time_s() - t_,
                    sr.smoothed ? "" : " (not smoothed: " + sr.message + ")"));
  for (int k = 0; k < m_.obstacles_per_leg; ++k) {
    const double frac = (k + 1.0) / (m_.obstacles_per_leg + 1.0) + 0.1 * (uni_(rng_) - 0.5);
    const double s_cross = frac * length;
    double t_cross = t_;
    Vector2d p_cross = path.front(), tangent = Vector2d::UnitX();
    for (const auto& smp : ref_.samples()) {
      if (smp.s_m >= s_cross) {
        t_cross = smp.t_s;
        p_cross = {smp.x_m, smp.y_m};
        tangent = {std::cos(smp.yaw_rad), std::sin(smp.yaw_rad)};
        break;
      }
    }
    const Vector2d normal(-tangent.y(), tangent.x());
    const double side = uni_(rng_) < 0.5 ? 1.0 : -1.0;
    const Vector2d vel = -side * 0.6 * normal;
    const Vector2d w0 = p_cross - kWalkerLife_s * vel;
    walkers_.push_back({w0, vel, t_cross, 0.3, w0, w0});
    vehicle::MovingObstacle body;
    body.cylinder.radius_m = walkers_.back().radius_m;
    body.cylinder.height_m = 1.7;
    body.motion.start_m = kNowhere;  // until it enters
    walkers_.back().agent = sim_->AddAgent(body);
  }
  current_path_ = path;
  route_s_ = 0.0;  // it starts where the robot is
}

// Stop and wait. While tracking at speed, the reference brings the robot to a stop
// along its path at the reference's deceleration (a hold at the pose where it is now
// would lie behind it by the time it stops, and the tracker would swerve back to
// it); otherwise the reference holds the current pose.
void MissionRunner::HoldHere() {
  waiting_ = true;
  ++res_.waits;
  const double v = state().v_mps;  // the wheel encoders'
  if (tracking_ && v > 0.1 && current_path_.size() >= 2) {
    const double stop_m = v * v / (2.0 * ro_.max_accel_mps2);
    const std::vector<Vector2d> ahead = RouteAhead(stop_m);
    if (planning::PolylineLength(ahead) > 0.5 * stop_m) {
      planning::ReferenceOptions rr = ro_;
      rr.max_accel_mps2 = 1.2 * ro_.max_accel_mps2;  // room to stop within stop_m
      TimeAlong(ahead, rr);
      return;
    }
  }
  const vehicle::Pose2& q = pose_;
  std::vector<vehicle::ReferenceState> hold(2);
  hold[0].t_s = t_;
  hold[1].t_s = t_ + 1e3;
  for (auto& h : hold) {
    h.x_m = q.x_m;
    h.y_m = q.y_m;
    h.yaw_rad = q.yaw_rad;
  }
  SetReference(vehicle::ReferenceTrajectory(hold, ref_.name()));
}

// The reference along the rest of current_path_ from the robot's projection on it.
void MissionRunner::RetimeFromHere(double max_speed_mps) {
  planning::ReferenceOptions rr = ro_;
  if (max_speed_mps > 0.0) rr.max_speed_mps = std::min(rr.max_speed_mps, max_speed_mps);
  TimeAlong(RouteAhead(), rr);
}

void MissionRunner::SetReference(vehicle::ReferenceTrajectory r) {
  ref_ = std::move(r);
  hint_ = -1;
  limiter_.Reset();
}

std::vector<Vector2d> MissionRunner::RouteAhead(double length_m) const {
  const std::vector<Vector2d> rest = planning::PolylineFrom(current_path_, route_s_);
  return std::isfinite(length_m) ? planning::PolylineUpTo(rest, length_m) : rest;
}

void MissionRunner::TimeAlong(const std::vector<Vector2d>& path, planning::ReferenceOptions rr) {
  rr.start_speed_mps = std::clamp(state().v_mps, 0.0, m_.speed_mps);  // the wheel encoders'
  SetReference(ToTrajectory(planning::MakeReference(path, rr), t_, ref_.name()));
}

// The estimate moves at most a few centimetres along the route per tick; localization
// corrections (kidnap, recovery) up to about 2 m.
void MissionRunner::FollowRoute(const Vector2d& p) {
  constexpr double kBack_m = 2.0, kAhead_m = 3.0;
  if (current_path_.size() >= 2)
    route_s_ = planning::ProjectArcLength(current_path_, p, route_s_, kBack_m, kAhead_m);
}

// Local avoidance every 0.5 s (Eq. 8 detour), on the predicted walkers.
void MissionRunner::Avoid(const vehicle::PlantState& s, const Vector2d& p) {
  std::vector<planning::MovingObstacle> obs;
  for (const Walker& w : walkers_) {
    if (w.Present(t_) && (w.position_m - p).norm() < 15.0)
      obs.push_back({w.position_m, w.moving_mps, w.radius_m});
  }
  planning::AvoidanceOptions ao;
  ao.robot_radius_m = body_r_;
  ao.speed_mps = std::max(0.3, s.v_mps);
  // No tighter than the smoothed route (a detour next to a corner could be).
  ao.max_curvature_inv_m = RouteCurvature();
  const double s_robot = route_s_;
  const planning::AvoidanceResult av =
      planning::AvoidMovingObstacles(current_path_, s_robot, obs, inflated_, ao);
  clear_checks_ = waiting_ && !av.blocked ? clear_checks_ + 1 : 0;
  if (waiting_ && clear_checks_ < kClearChecks && !av.replaced) return;
  if (waiting_ && !av.blocked) {  // the way is clear again: go on along the path
    waiting_ = slowed_ = false;
    RetimeFromHere();
    Event("the way is clear: going on");
  } else if (slowed_ && !av.blocked) {
    slowed_ = false;
    RetimeFromHere();
    Event("the way is clear: back to speed");
  } else if (av.replaced) {
    waiting_ = slowed_ = false;
    ++res_.detours;
    current_path_ = av.path_m;
    FollowRoute(p);  // the detour leaves the route ahead of the robot
    RetimeFromHere();
    res_.lines.push_back({av.path_m, {250, 150, 0}, 2, res_.detours == 1 ? "Bezier detour" : ""});
    Event(fmt::format("moving obstacle ahead: detour with offset {:+.1f} m", av.offset_m));
  } else if (av.blocked && !waiting_ && av.conflict_s_m - s_robot > kSlowDownAhead_m) {
    // No detour clears it, but the conflict is far ahead: slow down (the pedestrian
    // may well cross first; the prediction at the lower speed says so next time).
    if (!slowed_) {
      slowed_ = true;
      RetimeFromHere(kSlowShare * m_.speed_mps);
      Event(fmt::format("moving obstacle ahead, no detour: slowing down ({:.1f} m to the conflict)",
                        av.conflict_s_m - s_robot));
    }
  } else if (av.blocked && !waiting_) {
    // No detour clears it: stop and wait (re-checked every 0.5 s).
    HoldHere();
    Event("moving obstacle ahead, no detour: stopping to wait (" + av.message + ")");
  }
}

// The pose the stack sees this tick.
vehicle::Pose2 MissionRunner::Localize(const vehicle::PlantState& s) {
  vehicle::Pose2 meas = s.pose;
  if (estimated_) {
    if (tap_.max_jump_m > 0.3) {
      Event(fmt::format("map layer: the pose corrected by {:.2f} m", tap_.max_jump_m));
    }
    tap_.max_jump_m = 0.0;
    localizer_->Update(t_);
    recovering_ = localizer_->status() == estimation::LocalizationStatus::kLost;
    const opt::SE2 T = localizer_->T_map_base();
    meas = {T.x(), T.y(), last_meas_yaw_ + std::remainder(T.angle() - last_meas_yaw_, 2 * M_PI)};
    if (localizer_->status() != last_status_) {
      last_status_ = localizer_->status();
      Event(fmt::format("localization {}", estimation::ToString(last_status_)));
      if (last_status_ == estimation::LocalizationStatus::kLost) ++res_.localization_losses;
    }
  } else if (noisy_) {
    meas.x_m += m_.profile.feedback.position_sigma_m * gauss_(rng_);
    meas.y_m += m_.profile.feedback.position_sigma_m * gauss_(rng_);
    meas.yaw_rad += m_.profile.feedback.yaw_sigma_rad * gauss_(rng_);
  }
  last_meas_yaw_ = meas.yaw_rad;
  pose_ = meas;
  return meas;
}

// The manoeuvre's follower, then (on the route) the tracking controller.
vehicle::TrackingCommand MissionRunner::Command(const vehicle::PlantState& s,
                                                const vehicle::Pose2& meas, std::string* source) {
  vehicle::TrackingCommand cmd;
  *source = "maneuver";
  if (!tracking_ && !stopping_to_replan_ && maneuver_replans_ < kManeuverReplans) {
    const double off = maneuver_[stretch_].CrossTrack(meas);
    if (off > kManeuverOffTrack_m) {
      stopping_to_replan_ = true;
      Event(fmt::format("{:.2f} m off the manoeuvre: stopping to plan it again", off));
    }
  }
  if (stopping_to_replan_) {
    cmd.v_mps = 0.0;
    cmd.steer_rad = s.steer_rad;
    if (std::abs(s.v_mps) >= 0.05) return cmd;
    stopping_to_replan_ = false;
    ++maneuver_replans_;
    maneuver_.clear();
    stretch_ = 0;
    PlanManeuver(maneuver_from_);
    if (maneuver_.empty()) HandOverToTracker(s);
  }
  if (!tracking_) {
    const vehicle::PathFollower::Command fc = maneuver_[stretch_].Compute(meas, s.steer_rad);
    cmd.v_mps = fc.v_mps;
    cmd.steer_rad = fc.steer_rad;
    if (fc.done && std::abs(s.v_mps) < 0.05) {
      if (stretch_ + 1 < maneuver_.size()) {
        ++stretch_;
      } else if (std::abs(s.steer_rad) > kHandoverSteer_rad) {
        // The last stretch often ends at full lock: straighten the wheels at
        // standstill first (the rate-limited steering would need most of a second
        // to swing across, turning the robot the wrong way meanwhile).
        cmd.v_mps = 0.0;
        cmd.steer_rad = 0.0;
      } else {
        HandOverToTracker(s);
      }
    }
  }
  if (tracking_) {
    cmd = controller_->Compute(ref_, {t_, meas});
    *source = vehicle::ToString(cmd.source);
    // At a crawl the wheels are steered towards the route (the reference may be a
    // hold while the robot waits).
    limiter_.Apply(ref_, t_, meas, *controller_, &cmd, [this] { return CrawlTarget(); });
    if (cmd.source == vehicle::CommandSource::kOptimal) {
      res_.solve_us.push_back(cmd.solve_time_s * 1e6);
    } else {
      ++res_.fallbacks;
    }
    if (cmd.source != last_source_) {  // each change of the command's source is told
      Event(cmd.source == vehicle::CommandSource::kOptimal
                ? std::string("controller solving again")
                : fmt::format("controller fallback ({}): {}", vehicle::ToString(cmd.source),
                              cmd.message));
      last_source_ = cmd.source;
    }
  }
  return cmd;
}

// The point the wheels are steered towards at a crawl (pure pursuit, see
// command_limits.h): the crawl lookahead ahead of the robot's place on the route (the
// route's curvature, and back towards it when the robot stands off it); without a
// route the robot itself (straight wheels).
Vector2d MissionRunner::CrawlTarget() const {
  if (current_path_.size() < 2) return {pose_.x_m, pose_.y_m};
  return planning::PointAtArcLength(current_path_, route_s_ + limiter_.options().crawl_lookahead_m);
}

// On the route (or no manoeuvre gets there): the tracker takes over from here.
void MissionRunner::HandOverToTracker(const vehicle::PlantState& s) {
  stretch_ = maneuver_.size();
  tracking_ = true;
  controller_->Reset();
  controller_->SetCurrentCommand(s.v_mps, s.steer_rad);  // what the actuators do
  StartTracking();
}

void MissionRunner::Safety(const vehicle::PlantState& s, vehicle::TrackingCommand* cmd) {
  const double commanded_v = cmd->v_mps;
  // Lost localization: stop where it stands (and wait for the map layer to recover).
  if (estimated_ && localizer_->status() == estimation::LocalizationStatus::kLost) {
    cmd->v_mps = 0.0;
    if (tracking_ && !waiting_) HoldHere();
  }
  // Protective stop (the safety field of a real robot's scanner): a pedestrian close
  // in the direction of travel stops the robot, whatever the planner thinks.
  const Vector2d centre = BodyCentre(s.pose);
  const Vector2d travel = (cmd->v_mps >= 0.0 ? 1.0 : -1.0) *
                          Vector2d(std::cos(s.pose.yaw_rad), std::sin(s.pose.yaw_rad));
  bool guard = false;
  for (const Walker& w : walkers_) {
    const Vector2d rel = w.position_m - centre;
    const double gap = rel.norm() - w.radius_m - body_r_;
    guard =
        guard || (w.Present(t_) && gap < 0.3 + 0.8 * std::abs(s.v_mps) && rel.dot(travel) > 0.0);
  }
  if (guard) {
    cmd->v_mps = 0.0;
    if (!guarding_) {
      ++res_.protective_stops;
      Event("protective stop: a pedestrian close ahead");
    }
    if (tracking_ && !waiting_) HoldHere();
  }
  guarding_ = guard;
  // The controller is told what the actuators were told instead of its command (its
  // increment cost and bounds start from the previous input: left at the speed it
  // wanted, it would set off again at that speed, in a corner at full lock).
  if (tracking_ && cmd->v_mps != commanded_v) {
    controller_->Reset();
    controller_->SetCurrentCommand(cmd->v_mps, cmd->steer_rad);
  }
}

// The checks (the body disc against the map and the walkers, who step here), the
// errors and the record of the tick.
void MissionRunner::Record(const vehicle::PlantState& s, const vehicle::Pose2& meas,
                           const vehicle::TrackingCommand& cmd, const std::string& source) {
  const Vector2d p(s.pose.x_m, s.pose.y_m);
  const Vector2d centre = BodyCentre(s.pose);
  const double clearance = smoother_->Clearance(centre);
  double obstacle = 1e9;
  for (Walker& w : walkers_) {
    if (w.Present(t_)) obstacle = std::min(obstacle, (w.position_m - centre).norm() - w.radius_m);
    w.Step(t_, control_dt_, centre, body_r_, s.v_mps);
    // In the scene over the coming step: through where it is then, at its velocity.
    vehicle::AgentMotion motion;
    const bool here = w.Present(t_ + control_dt_);
    motion.velocity_mps = here ? w.moving_mps : Vector2d::Zero();
    motion.start_m = here ? Vector2d(w.position_m - (t_ + control_dt_) * w.moving_mps) : kNowhere;
    sim_->SetAgentMotion(w.agent, motion);
  }
  if (res_.map_contacts.Update(clearance < body_r_) && res_.map_contacts.episodes == 1)
    Event(fmt::format("COLLISION with the map (clearance {:.2f} m)", clearance));
  if (res_.pedestrian_contacts.Update(obstacle < body_r_) && res_.pedestrian_contacts.episodes == 1)
    Event("COLLISION with a moving obstacle");
  res_.min_clearance = std::min(res_.min_clearance, clearance - body_r_);
  res_.min_obstacle = std::min(res_.min_obstacle, obstacle - body_r_);
  // Cross-track error of the tracked legs (not of the manoeuvres).
  double crosstrack = maneuver_.empty()
                          ? 0.0
                          : maneuver_[std::min(stretch_, maneuver_.size() - 1)].CrossTrack(s.pose);
  if (tracking_) {
    const vehicle::PathProjection proj = ref_.Project(p.x(), p.y(), hint_);
    hint_ = proj.segment;
    crosstrack = proj.distance_m;
    xt2_.push_back(crosstrack * crosstrack);
  }
  ate2_.push_back(std::pow(meas.x_m - p.x(), 2) + std::pow(meas.y_m - p.y(), 2));
  if (!m_.record) return;
  csv_ << t_ << ',' << leg_ + 1 << ',' << p.x() << ',' << p.y() << ',' << s.pose.yaw_rad << ','
       << meas.x_m << ',' << meas.y_m << ',' << meas.yaw_rad << ',' << crosstrack << ','
       << clearance << ',' << obstacle << ',' << cmd.v_mps << ',' << cmd.steer_rad << ',' << source
       << ',' << cmd.solve_time_s * 1e6 << '\n';
  auto stamped = [&](const vehicle::Pose2& q) {
    estimation::StampedPose sp;
    sp.t_s = t_;
    sp.position = {q.x_m, q.y_m, 0.0};
    sp.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(q.yaw_rad, Eigen::Vector3d::UnitZ()));
    return sp;
  };
  if (tick_ % 3 == 0) {
    res_.truth_tum.push_back(stamped(s.pose));
    res_.est_tum.push_back(stamped(meas));
    driven_.push_back(p);
    estimate_path_.emplace_back(meas.x_m, meas.y_m);
  }
}

// Faults due in the coming tick.
void MissionRunner::InjectFaults() {
  tap_.drop_scans = tap_.freeze_odometry = false;
  QpFailureSwitch() = false;
  for (const Fault& f : m_.faults) {
    const bool starts =
        f.t_s >= t_ && f.t_s < t_ + control_dt_ && f.kind != FaultKind::kBlockedGoal;
    if (starts) {
      Event(fmt::format("FAULT {}{}", FaultName(f.kind),
                        f.duration_s > 0 ? fmt::format(" for {:.1f} s", f.duration_s) : ""));
    }
    const bool on = f.Active(t_ + control_dt_) || starts;
    switch (f.kind) {
      case FaultKind::kLidarDropout:
        tap_.drop_scans = tap_.drop_scans || on;
        break;
      case FaultKind::kOdometryFreeze:
        tap_.freeze_odometry = tap_.freeze_odometry || on;
        break;
      case FaultKind::kSolverFailure:
        QpFailureSwitch() = QpFailureSwitch() || f.Active(t_);
        break;
      case FaultKind::kImuSpike:
        tap_.imu_spike = tap_.imu_spike || starts;
        break;
      case FaultKind::kKidnap:
        if (starts) {  // 1 m to the left, or to the right if the left is not free
          const vehicle::Pose2 q = state().pose;
          const Vector2d left(-std::sin(q.yaw_rad), std::cos(q.yaw_rad));
          vehicle::Pose2 to = q;
          for (double side : {1.0, -1.0}) {
            to = {q.x_m + side * left.x(), q.y_m + side * left.y(), q.yaw_rad};
            if (!BodyHits(to)) break;
          }
          sim_->Relocate(to);
        }
        break;
      case FaultKind::kBlockedGoal:
        break;
    }
  }
}

LegState MissionRunner::Tick() {
  const vehicle::PlantState& s = state();
  const vehicle::Pose2 meas = Localize(s);
  if (tracking_) FollowRoute({meas.x_m, meas.y_m});
  if (tracking_ && tick_ % 15 == 0 && !walkers_.empty()) Avoid(s, {meas.x_m, meas.y_m});
  std::string source;
  vehicle::TrackingCommand cmd = Command(s, meas, &source);
  Safety(s, &cmd);
  Record(s, meas, cmd, source);
  InjectFaults();
  for (int i = 0; i < kStepsPerTick; ++i) sim_->Step(cmd.v_mps, cmd.steer_rad);
  t_ += control_dt_;
  ++tick_;
  return LegEnd();
}

// Whether the leg ends after this tick: the goal reached, planned again, or given up.
LegState MissionRunner::LegEnd() {
  // The robot decides on its estimate; the truth judges.
  const double to_goal = (Vector2d(pose_.x_m, pose_.y_m) - m_.goals[leg_]).norm();
  const double true_to_goal =
      (Vector2d(state().pose.x_m, state().pose.y_m) - m_.goals[leg_]).norm();
  if (tracking_ && to_goal < 0.5 && t_ >= ref_.end_time_s() - 1.0) {
    if (true_to_goal < 0.5) {
      ++res_.reached;
      res_.leg_times_s.push_back(t_ - leg_t_first_);
      Event(fmt::format("goal {} reached ({:.2f} m from it)", leg_ + 1, true_to_goal));
    } else {
      Event(fmt::format("goal {} NOT reached: the robot believes it is, but it is {:.2f} m from it",
                        leg_ + 1, true_to_goal));
    }
    return LegState::kReached;
  }
  if (tracking_ && !waiting_ && t_ > ref_.end_time_s() + 3.0 && std::abs(state().v_mps) < 0.05 &&
      retries_ < kRetries) {
    ++retries_;
    Event(fmt::format(
        "goal {} not reached at the end of its reference ({:.2f} m from it): planning again",
        leg_ + 1, to_goal));
    return LegState::kRetry;
  }
  if ((tracking_ && !waiting_ && t_ > ref_.end_time_s() + 15.0) || t_ - t_leg0_ > 300.0) {
    Event(fmt::format("goal {} NOT reached ({:.2f} m from it when the time ran out)", leg_ + 1,
                      to_goal));
    return LegState::kFailed;
  }
  return LegState::kDriving;
}

}  // namespace

bool BlockedOn(const planning::OccupancyGrid& g, const Vector2d& p) {
  const auto c = g.WorldToCell(p.x(), p.y());
  return !c || g.IsBlocked(*c);
}

MissionResult RunMission(const MissionSpec& m) {
  MissionRunner runner(m);
  return runner.Run();
}

}  // namespace strnav::app
