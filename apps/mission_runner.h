// One simulated navigation mission (`strnav demo`, `strnav bench navigation`): the
// navigator (strnav/navigation/navigator.h) drives a list of goals on a map, and this
// harness is its world: the simulator (the profile's plant at 600 Hz, wheel encoders,
// an IMU and a 2D LiDAR whose messages feed the navigator's localizer), pedestrians
// crossing each leg (cylinders in the simulated world, so the LiDAR sees them; the
// navigator is told where they are, perception is not simulated), the faults
// (mission_faults.h), and the judge: the true pose counts contacts and errors and
// decides whether a goal the navigator believes it reached really is.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mission_faults.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/navigation/navigator.h"
#include "strnav/planning/map_render.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/sensors.h"
#include "strnav/vehicle/tracking.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::app {

// What the controller and the planner take for the robot's pose.
enum class Localization {
  kEstimator,  ///< the dual-layer localizer on the simulated sensors
  kFeedback,   ///< the profile's feedback: the true pose with its noise
};

// The navigator as the simulated world talks to it: in this process (LocalNavigator,
// the default) or over ROS (apps/ros/strnav_sim_node.cc). The world hands it the
// sensor messages (after the faults), the obstacles, and the ticks; it answers each
// tick with the navigator's output and its events (kRoutePlanned with the path and
// the reference).
class NavigatorLink {
 public:
  virtual ~NavigatorLink() = default;
  virtual void AddOdometry(const msg::Odometry& odometry) = 0;
  virtual void AddImu(const msg::Imu& imu) = 0;
  virtual void AddScan(const msg::LaserScan& scan) = 0;
  /// The simulator's true state (a link that publishes it; the navigator never sees it).
  virtual void OnGroundTruth(const vehicle::GroundTruthMsg&) {}
  virtual void SetObstacles(std::vector<navigation::Obstacle> obstacles) = 0;
  virtual navigation::TickOutput Tick(const navigation::TickInput& input) = 0;
  virtual navigation::NavigatorStats stats() const = 0;
  /// The reference tracked now and how many times it has been replaced.
  virtual const vehicle::ReferenceTrajectory& reference() const = 0;
  virtual long reference_revision() const = 0;
  /// The manoeuvre being driven; nullptr when none (or not known over the link).
  virtual const vehicle::PathFollower* maneuver() const { return nullptr; }
};

// What a link is made from: the navigator's config and map, the start, the goals and
// the simulated robot's sensors (their mounts).
struct LinkSetup {
  const navigation::NavigatorConfig& config;
  const navigation::NavigationMap& map;
  vehicle::Pose2 start;
  const std::vector<Eigen::Vector2d>& goals;
  const vehicle::SensorSuite& sensors;
};
using NavigatorFactory = std::function<std::unique_ptr<NavigatorLink>(const LinkSetup&)>;

// One mission: the inputs (the map is shared, not copied).
struct MissionSpec {
  /// Inflated by the vehicle's half-width + margin_m.
  const navigation::NavigationMap* map = nullptr;
  vehicle::VehicleConfig vehicle;
  vehicle::ControllerConfig controller;
  vehicle::Profile profile;
  vehicle::Pose2 start;
  std::vector<Eigen::Vector2d> goals;
  double speed_mps = 1.0;
  int obstacles_per_leg = 1;
  double margin_m = 0.3;  ///< the grid is inflated by D_s + this
  uint64_t seed = 1;
  Localization localization = Localization::kEstimator;
  /// Scan odometry on every k-th LiDAR scan (LocalizerOptions::scan_odometry_every).
  int scan_odometry_every = 2;
  std::vector<Fault> faults;
  bool verbose = true;  ///< print events as they happen
  bool record = true;   ///< keep the CSV, the TUM poses and the drawing
  /// Also write the simulated sensors (as the robot received them, before the faults)
  /// and the true pose to this ROS1 bag (the layout of strnav/vehicle/bag_layout.h).
  std::string record_bag;
  /// Makes the navigator the mission drives; empty: strnav's navigator in this process.
  NavigatorFactory navigator;
};

// Contact of the true body with obstacles: episodes (a contact that starts) and the
// control ticks spent in contact.
struct Contacts {
  int episodes = 0, ticks = 0;
  bool touching = false;
  /// Counts one tick; returns true when a contact starts.
  bool Update(bool touches) {
    const bool starts = touches && !touching;
    episodes += starts;
    ticks += touches;
    touching = touches;
    return starts;
  }
};

struct MissionResult {
  int goals = 0, reached = 0, fallbacks = 0, detours = 0;
  int waits = 0, maneuvers = 0, protective_stops = 0;
  int localization_losses = 0;
  Contacts map_contacts, pedestrian_contacts;  ///< collisions
  /// Beyond the body (m); NaN when nothing was measured (no tick, no pedestrian present).
  double min_clearance = 1e9, min_obstacle = 1e9;
  /// Root mean squares over the tracked ticks (cross-track) and all ticks (ATE); NaN
  /// when there was none (every goal unreachable).
  double xt_rmse = 0.0, ate = 0.0, sim_time_s = 0.0, wall_s = 0.0;
  int ticks = 0;  ///< control ticks driven (0: the robot never moved)
  std::vector<double> solve_us, leg_times_s;
  std::vector<std::string> events;
  std::string csv;
  std::vector<estimation::StampedPose> truth_tum, est_tum;
  std::vector<planning::MapPolyline> lines;
  int collisions() const { return map_contacts.episodes + pedestrian_contacts.episodes; }
  bool success() const { return reached == goals && collisions() == 0; }
};

using navigation::BlockedOn;

/// The navigator's config of the mission (the mounts aside: the simulated sensors').
navigation::NavigatorConfig MissionNavigatorConfig(const MissionSpec& m);

/// Runs one mission (deterministic for a given spec).
MissionResult RunMission(const MissionSpec& m);

}  // namespace strnav::app
