#include "mission_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <sstream>

#include <fmt/format.h>

#include "stats.h"
#include "strnav/vehicle/bag_recorder.h"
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

// strnav's navigator in this process.
class LocalNavigator : public NavigatorLink {
 public:
  explicit LocalNavigator(const LinkSetup& s) : nav_(s.config, s.map, s.start) {
    nav_.SetGoals(s.goals);
  }
  void AddOdometry(const msg::Odometry& o) override { nav_.AddOdometry(o); }
  void AddImu(const msg::Imu& i) override { nav_.AddImu(i); }
  void AddScan(const msg::LaserScan& s) override { nav_.AddScan(s); }
  void SetObstacles(std::vector<navigation::Obstacle> o) override {
    nav_.SetObstacles(std::move(o));
  }
  navigation::TickOutput Tick(const navigation::TickInput& in) override { return nav_.Tick(in); }
  navigation::NavigatorStats stats() const override { return nav_.stats(); }
  const vehicle::ReferenceTrajectory& reference() const override { return nav_.reference(); }
  long reference_revision() const override { return nav_.reference_revision(); }
  const vehicle::PathFollower* maneuver() const override { return nav_.maneuver(); }

 private:
  navigation::Navigator nav_;
};

// The simulator's sensor messages into the navigator, with the sensor faults.
struct SensorTap : vehicle::SimulatorListener {
  NavigatorLink* nav = nullptr;         // null: feedback localization (record only)
  NavigatorLink* truth = nullptr;       // a link that publishes the true state
  vehicle::BagRecorder* bag = nullptr;  // every message, before the faults
  bool drop_scans = false, freeze_odometry = false, imu_spike = false;  // faults
  void OnGroundTruth(const vehicle::GroundTruthMsg& m) override {
    if (bag) bag->OnGroundTruth(m);
    if (truth) truth->OnGroundTruth(m);
  }
  void OnGps(const msg::GpsFix& m) override {
    if (bag) bag->OnGps(m);
  }
  void OnCloud(const msg::PointCloud& m, double complete_s) override {
    if (bag) bag->OnCloud(m, complete_s);
  }
  void OnEncoders(const vehicle::EncoderMsg& e, const msg::Odometry& o) override {
    if (bag) bag->OnEncoders(e, o);
    if (!nav) return;
    if (!freeze_odometry) return nav->AddOdometry(o);
    msg::Odometry frozen = o;
    frozen.linear_velocity_mps.setZero();
    frozen.angular_velocity_radps.setZero();
    nav->AddOdometry(frozen);
  }
  void OnImu(const msg::Imu& imu) override {
    if (bag) bag->OnImu(imu);
    if (!nav) return;
    if (!imu_spike) return nav->AddImu(imu);
    msg::Imu spiked = imu;
    spiked.angular_velocity_radps.z() += 20.0;
    nav->AddImu(spiked);
    imu_spike = false;
  }
  void OnScan(const msg::LaserScan& scan) override {
    if (bag) bag->OnScan(scan);
    if (nav && !drop_scans) nav->AddScan(scan);
  }
};

// The plant steps this many times per control tick (600 Hz at 30 Hz).
constexpr int kStepsPerTick = 20;
// A kidnapped robot is put where its body keeps this far off the map's obstacles.
constexpr double kKidnapClearance_m = 0.1;

class SimulatedMission {
 public:
  explicit SimulatedMission(const MissionSpec& m);
  SimulatedMission(const SimulatedMission&) = delete;
  SimulatedMission& operator=(const SimulatedMission&) = delete;
  MissionResult Run();

 private:
  const std::chrono::steady_clock::time_point wall0_ = std::chrono::steady_clock::now();
  const MissionSpec& m_;
  const vehicle::VehicleConfig& vc_;
  const double body_r_;  // D_s: the body lies within this of its centre
  const double control_dt_;
  MissionResult res_;
  // The map, with the blocked_goal faults' obstacles when there are any.
  std::unique_ptr<navigation::NavigationMap> own_map_;
  const navigation::NavigationMap* map_ = nullptr;
  std::unique_ptr<NavigatorLink> nav_;
  std::unique_ptr<vehicle::Simulator> sim_;
  SensorTap tap_;
  std::unique_ptr<vehicle::BagRecorder> bag_;
  std::mt19937_64 rng_;  // the pedestrians' draws
  std::uniform_real_distribution<double> uni_{0.0, 1.0};
  // The record.
  std::ostringstream csv_;
  std::vector<Vector2d> driven_, estimate_path_;
  std::vector<Walker> walkers_;
  std::vector<double> xt2_, ate2_;
  double t_ = 0.0;
  int tick_ = 0;
  int leg_ = -1;
  double leg_t_first_ = 0.0;
  int maneuver_lines_ = 0, detour_lines_ = 0;
  // The segment hint into the navigator's reference for the projection of the true
  // pose, and the reference it was found on.
  int hint_ = -1;
  long reference_revision_ = -1;

  void Log(double t, const std::string& e);
  const vehicle::PlantState& state() const { return sim_->state(); }
  void SetUpMap();
  void HandleEvents(const navigation::TickOutput& out);
  void SpawnWalkers(const navigation::Event& route);
  void Record(const vehicle::PlantState& s, const navigation::TickOutput& out);
  void InjectFaults();
};

SimulatedMission::SimulatedMission(const MissionSpec& m)
    : m_(m),
      vc_(m.vehicle),
      body_r_(m.vehicle.half_width_m),
      control_dt_(1.0 / m.vehicle.control_rate_hz),
      rng_(m.seed) {
  res_.goals = static_cast<int>(m.goals.size());
  SetUpMap();
  navigation::NavigatorConfig nc = MissionNavigatorConfig(m);
  const bool solver_faults = std::any_of(m.faults.begin(), m.faults.end(), [](const Fault& f) {
    return f.kind == FaultKind::kSolverFailure;
  });
  if (solver_faults) {
    RegisterFaultInjectionQp();
    nc.controller.solver = "fault_injection";
  }
  // The simulator: the profile's plant at 600 Hz, the map's occupied cells as 2 m
  // columns for the LiDAR, wheel encoders, an IMU and a 2D LiDAR.
  vehicle::SimulatorConfig sc;
  sc.rate_hz = kStepsPerTick / control_dt_;
  sc.profile = m.profile;
  sc.nominal = nc.TrackingController().vehicle;
  sc.sensors = MissionSensors();
  const vehicle::Mount& lidar = sc.sensors.lidar_2d.mount;
  nc.T_base_laser = opt::SE2(lidar.x_m, lidar.y_m, lidar.yaw_rad);
  const LinkSetup setup{nc, *map_, m.start, m.goals, sc.sensors};
  nav_ = m.navigator ? m.navigator(setup) : std::make_unique<LocalNavigator>(setup);
  vehicle::Scene scene;
  vehicle::AddGridToScene(map_->raw(), 2.0, &scene);
  sim_ = std::make_unique<vehicle::Simulator>(sc, std::move(scene), m.seed);
  sim_->Reset(m.start);
  if (m.localization == Localization::kEstimator) tap_.nav = nav_.get();
  if (m.navigator) tap_.truth = nav_.get();
  if (!m.record_bag.empty()) {
    bag_ = std::make_unique<vehicle::BagRecorder>(m.record_bag, sc.sensors);
    tap_.bag = bag_.get();
  }
  if (tap_.nav || tap_.bag || tap_.truth) sim_->set_listener(&tap_);
  csv_.precision(9);
  csv_ << "t,leg,x,y,yaw,x_meas,y_meas,yaw_meas,crosstrack,clearance,obstacle_distance,cmd_v,"
          "cmd_steer,source,solve_us\n";
}

// Fault blocked_goal: an obstacle 1 m across on the goal, in the world and the map.
void SimulatedMission::SetUpMap() {
  std::unique_ptr<planning::OccupancyGrid> raw;
  for (const Fault& f : m_.faults) {
    if (f.kind != FaultKind::kBlockedGoal || f.goal > static_cast<int>(m_.goals.size())) continue;
    if (!raw) raw = std::make_unique<planning::OccupancyGrid>(m_.map->raw());
    const Vector2d g = m_.goals[static_cast<size_t>(f.goal - 1)];
    for (double dx = -0.5; dx <= 0.5; dx += 0.5 * raw->resolution_m()) {
      for (double dy = -0.5; dy <= 0.5; dy += 0.5 * raw->resolution_m()) {
        const auto c = raw->WorldToCell(g.x() + dx, g.y() + dy);
        if (c && dx * dx + dy * dy <= 0.25) raw->set(*c, planning::Cell::kOccupied);
      }
    }
  }
  if (raw)
    own_map_ = std::make_unique<navigation::NavigationMap>(std::move(*raw), m_.map->inflation_m());
  map_ = own_map_ ? own_map_.get() : m_.map;
}

void SimulatedMission::Log(double t, const std::string& e) {
  res_.events.push_back(fmt::format("t={:.1f}s {}", t, e));
  if (m_.verbose) fmt::print("  [{:6.1f} s] {}\n", t, e);
}

MissionResult SimulatedMission::Run() {
  for (;;) {
    const vehicle::PlantState& s = state();
    std::vector<navigation::Obstacle> obstacles;
    for (const Walker& w : walkers_) {
      if (w.Present(t_)) obstacles.push_back({w.position_m, w.moving_mps, w.radius_m});
    }
    nav_->SetObstacles(std::move(obstacles));
    navigation::TickInput in;
    in.t_s = t_;
    in.speed_mps = s.v_mps;  // the wheel encoders'
    in.steer_rad = s.steer_rad;
    if (m_.localization == Localization::kFeedback) in.pose = sim_->FeedbackPose();
    const navigation::TickOutput out = nav_->Tick(in);
    HandleEvents(out);
    if (out.mode == navigation::Mode::kFinished) break;
    Record(s, out);
    InjectFaults();
    for (int i = 0; i < kStepsPerTick; ++i) sim_->Step(out.v_mps, out.steer_rad);
    t_ += control_dt_;
    ++tick_;
  }
  QpFailureSwitch() = false;
  for (const Fault& f : m_.faults) {  // scheduled after the end: say so, not silently
    if (f.kind != FaultKind::kBlockedGoal && f.t_s >= t_) {
      std::fprintf(stderr, "warning: fault %s at %.1f s never fired: the mission ended at %.1f s\n",
                   FaultName(f.kind), f.t_s, t_);
    }
  }
  if (bag_) bag_->Close();
  const navigation::NavigatorStats st = nav_->stats();
  res_.fallbacks = st.fallbacks;
  res_.detours = st.detours;
  res_.waits = st.waits;
  res_.maneuvers = st.maneuvers;
  res_.protective_stops = st.protective_stops;
  res_.localization_losses = st.localization_losses;
  res_.solve_us = st.solve_us;
  res_.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
  res_.sim_time_s = t_;
  res_.ticks = tick_;
  // The sentinels of "nothing measured" (the robot never moved, no pedestrian came).
  if (res_.min_clearance >= 1e8) res_.min_clearance = std::nan("");
  if (res_.min_obstacle >= 1e8) res_.min_obstacle = std::nan("");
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

// The navigator's events: logged, drawn, and the arrivals judged on the true pose.
void SimulatedMission::HandleEvents(const navigation::TickOutput& out) {
  using navigation::EventKind;
  for (const navigation::Event& e : out.events) {
    std::string text = e.text;
    switch (e.kind) {
      case EventKind::kArrived: {
        const Vector2d goal = m_.goals[static_cast<size_t>(e.leg)];
        const double true_to_goal = (Vector2d(state().pose.x_m, state().pose.y_m) - goal).norm();
        if (true_to_goal < 0.5) {
          ++res_.reached;
          res_.leg_times_s.push_back(t_ - leg_t_first_);
          text = fmt::format("goal {} reached ({:.2f} m from it)", e.leg + 1, true_to_goal);
        } else {
          text = fmt::format(
              "goal {} NOT reached: the robot believes it is, but it is {:.2f} m from it",
              e.leg + 1, true_to_goal);
        }
        break;
      }
      case EventKind::kRoutePlanned:
        res_.lines.push_back(
            {e.path, {30, 90, 220}, 2, e.leg == 0 ? "plan (improved A* + NLopt)" : ""});
        SpawnWalkers(e);
        break;
      case EventKind::kManeuverPlanned:
        res_.lines.push_back(
            {e.path, {160, 60, 200}, 2, maneuver_lines_++ == 0 ? "manoeuvre" : ""});
        break;
      case EventKind::kDetour:
        res_.lines.push_back(
            {e.path, {250, 150, 0}, 2, detour_lines_++ == 0 ? "Bezier detour" : ""});
        break;
      default:
        break;
    }
    if (!text.empty()) Log(e.t_s, text);
  }
  if (out.leg != leg_) {
    leg_ = out.leg;
    leg_t_first_ = t_;
  }
}

// Pedestrians crossing the route just planned about when the robot gets there.
void SimulatedMission::SpawnWalkers(const navigation::Event& route) {
  const vehicle::ReferenceTrajectory& ref = *route.reference;
  const double length = ref.length_m();
  for (int k = 0; k < m_.obstacles_per_leg; ++k) {
    const double frac = (k + 1.0) / (m_.obstacles_per_leg + 1.0) + 0.1 * (uni_(rng_) - 0.5);
    const double s_cross = frac * length;
    double t_cross = route.t_s;
    Vector2d p_cross = route.path.front(), tangent = Vector2d::UnitX();
    for (const auto& smp : ref.samples()) {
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
}

// The checks (the body disc against the map and the walkers, who step here), the
// errors and the record of the tick.
void SimulatedMission::Record(const vehicle::PlantState& s, const navigation::TickOutput& out) {
  const vehicle::Pose2& meas = out.pose;
  const Vector2d p(s.pose.x_m, s.pose.y_m);
  const Vector2d centre = navigation::BodyCentre(vc_.ackermann, s.pose);
  const double clearance = map_->smoother().Clearance(centre);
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
    Log(t_, fmt::format("COLLISION with the map (clearance {:.2f} m)", clearance));
  if (res_.pedestrian_contacts.Update(obstacle < body_r_) && res_.pedestrian_contacts.episodes == 1)
    Log(t_, "COLLISION with a moving obstacle");
  res_.min_clearance = std::min(res_.min_clearance, clearance - body_r_);
  res_.min_obstacle = std::min(res_.min_obstacle, obstacle - body_r_);
  // Cross-track error of the tracked legs (not of the manoeuvres).
  const vehicle::PathFollower* maneuver = nav_->maneuver();
  double crosstrack = maneuver ? maneuver->CrossTrack(s.pose) : 0.0;
  if (navigation::IsTracking(out.mode)) {
    if (nav_->reference_revision() != reference_revision_) {
      reference_revision_ = nav_->reference_revision();
      hint_ = -1;
    }
    const vehicle::PathProjection proj = nav_->reference().Project(p.x(), p.y(), hint_);
    hint_ = proj.segment;
    crosstrack = proj.distance_m;
    xt2_.push_back(crosstrack * crosstrack);
  }
  ate2_.push_back(std::pow(meas.x_m - p.x(), 2) + std::pow(meas.y_m - p.y(), 2));
  if (!m_.record) return;
  csv_ << t_ << ',' << out.leg + 1 << ',' << p.x() << ',' << p.y() << ',' << s.pose.yaw_rad << ','
       << meas.x_m << ',' << meas.y_m << ',' << meas.yaw_rad << ',' << crosstrack << ','
       << clearance << ',' << obstacle << ',' << out.v_mps << ',' << out.steer_rad << ','
       << out.source << ',' << out.solve_time_s * 1e6 << '\n';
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
void SimulatedMission::InjectFaults() {
  tap_.drop_scans = tap_.freeze_odometry = false;
  QpFailureSwitch() = false;
  for (const Fault& f : m_.faults) {
    const bool starts =
        f.t_s >= t_ && f.t_s < t_ + control_dt_ && f.kind != FaultKind::kBlockedGoal;
    if (starts) {
      Log(t_, fmt::format("FAULT {}{}", FaultName(f.kind),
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
            if (map_->smoother().Clearance(navigation::BodyCentre(vc_.ackermann, to)) >=
                body_r_ + kKidnapClearance_m)
              break;
          }
          sim_->Relocate(to);
        }
        break;
      case FaultKind::kBlockedGoal:
        break;
    }
  }
}

}  // namespace

navigation::NavigatorConfig MissionNavigatorConfig(const MissionSpec& m) {
  navigation::NavigatorConfig nc;
  nc.vehicle = m.vehicle;
  nc.controller = m.controller;
  nc.speed_mps = m.speed_mps;
  nc.margin_m = m.margin_m;
  nc.pose_source = m.localization == Localization::kEstimator ? navigation::PoseSource::kLocalizer
                                                              : navigation::PoseSource::kExternal;
  nc.localizer.scan_odometry_every = m.scan_odometry_every;
  return nc;
}

MissionResult RunMission(const MissionSpec& m) {
  SimulatedMission mission(m);
  return mission.Run();
}

}  // namespace strnav::app
