// The navigator: the robot's own decisions, one call per control tick. It drives a
// list of goals on a map, one leg per goal:
//
//   plan      the improved A* (planning/grid_planner.h) on the map inflated by the
//             half-width D_s plus the margin, from a point ahead of the robot when the
//             way ahead is free and the route leaves along its heading, else from where
//             it stands; an unreachable goal is skipped;
//   manoeuvre when the route does not leave along the robot's heading, forward and
//             reverse arcs onto it (planning/maneuver.h) keeping the body disc 0.25 m
//             off the map (0.1 m where nothing else fits), followed by a pure-pursuit
//             follower; left by more than 0.2 m it is stopped and planned again;
//   smooth    NLopt (planning/smoothing.h) from the robot's heading on, within the
//             curvature limit and the clearance; where that fails, with the clearance
//             down to the margin, then on the map inflated by half-width + 0.15 m, then
//             a kinematic route (Hybrid A*, planning/hybrid_astar.h: forward and
//             reverse at the route curvature, the body disc the margin off the map,
//             then 0.15 m) whose stretches up to the last forward one are driven as a
//             manoeuvre and whose last forward stretch is tracked, then a manoeuvre
//             past the corner the smoother cannot get round (the fallback ladder);
//   reference the timed SE(2) reference along the route (Eq. 7, planning's
//             MakeReference), slowed in the turns;
//   track     the tracking controller (A-GMPC by default, vehicle/tracking.h) at the
//             control rate, under the command limits (command_limits.h); off the route
//             by more than 0.75 of the margin (at least 0.1 m), it stops and plans the
//             leg again from where it stands (up to three times a leg);
//   avoid     every 0.5 s the Bezier detour of Eq. 8 round the obstacles it is told of
//             (planning/avoidance.h); with no detour, slowing down while the conflict
//             is far ahead, else a stop along the route and a wait;
//   safety    the protective stop (an obstacle close ahead in the direction of travel)
//             and the stop while localization is lost.
//
// Its view of the world: the map (NavigationMap), the obstacles it is told of
// (SetObstacles) and its pose: the dual-layer localizer's (estimation/localizer.h),
// fed with AddOdometry / AddImu / AddScan, or a pose it is given (PoseSource::kExternal).
// No simulator inside: a simulation harness, a ROS node or a test drives it with
// timestamped inputs.
//
// The tick (Tick): the end of the leg is judged (and the next leg planned) on the
// pose of the previous tick, then the pose is updated from the localizer, then
// avoidance, the command and the safety checks run. Everything that happens is an
// Event; the mode (Mode) is the state machine's state, and it changes only with an
// event (Event::from, Event::to).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strnav/common/messages.h"
#include "strnav/estimation/localizer.h"
#include "strnav/estimation/scan_to_map.h"
#include "strnav/optimization/se2.h"
#include "strnav/planning/occupancy_grid.h"
#include "strnav/planning/smoothing.h"
#include "strnav/vehicle/models.h"
#include "strnav/vehicle/path_follower.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/tracking.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::navigation {

/// The map and what the navigator derives from it once: the grid inflated by the
/// vehicle's half-width plus the margin, the map's edge counting as a wall (what routes
/// are planned on, and where bench navigation draws starts and goals), the smoother
/// with its distance field, and the localizer's truncated distance field. Immutable:
/// one map serves any number of navigators (and threads).
class NavigationMap {
 public:
  /// Throws std::invalid_argument for a negative or non-finite inflation.
  NavigationMap(planning::OccupancyGrid raw, double inflation_m,
                double field_truncation_m = kFieldTruncation_m);
  // The smoother refers to the grids held here: the map stays where it was built.
  NavigationMap(const NavigationMap&) = delete;
  NavigationMap& operator=(const NavigationMap&) = delete;
  /// The localizer's distance field is truncated here (m): farther points do not pull.
  static constexpr double kFieldTruncation_m = 1.0;

  const planning::OccupancyGrid& raw() const { return raw_; }
  const planning::OccupancyGrid& inflated() const { return inflated_; }
  const planning::PathSmoother& smoother() const { return *smoother_; }
  const estimation::DistanceGrid& field() const { return field_; }
  double inflation_m() const { return inflation_m_; }

 private:
  planning::OccupancyGrid raw_, inflated_;
  double inflation_m_;
  std::unique_ptr<planning::PathSmoother> smoother_;
  estimation::DistanceGrid field_;
};

/// True when p lies on a blocked cell of g or outside it.
bool BlockedOn(const planning::OccupancyGrid& g, const Eigen::Vector2d& p);

/// The centre of the body disc (radius D_s, VehicleConfig::half_width_m): L/2 ahead of
/// the rear axle `q`.
Eigen::Vector2d BodyCentre(const vehicle::AckermannParams& vehicle, const vehicle::Pose2& q);

/// Where the navigator's pose comes from.
enum class PoseSource {
  kLocalizer,  ///< its dual-layer localizer, fed with AddOdometry, AddImu, AddScan
  kExternal,   ///< TickInput::pose (another localization, or a simulation's truth)
};

struct NavigatorConfig {
  NavigatorConfig();  ///< the defaults below (the localizer's: DefaultLocalizerOptions())
  vehicle::VehicleConfig vehicle;
  /// The tracking controller; it is given `vehicle`'s geometry, its top speed capped at
  /// 1.25 speed_mps (the tracker may catch up with its reference, not race at the
  /// vehicle's top speed). Its own `vehicle` field is not used.
  vehicle::ControllerConfig controller;
  double speed_mps = 1.0;  ///< cruise speed, in (0, the vehicle's max_speed_mps]
  /// The clearance planned beyond the half-width D_s (m); the NavigationMap must be
  /// inflated by D_s + margin_m.
  double margin_m = 0.3;
  PoseSource pose_source = PoseSource::kLocalizer;
  /// The localizer's options (pose_source kLocalizer): lost after 1 s (five map periods)
  /// without a usable match, scan odometry on every second scan.
  estimation::LocalizerOptions localizer;
  /// The mounts of the 2D LiDAR (in the base plane) and of the IMU.
  opt::SE2 T_base_laser;
  Eigen::Quaterniond q_base_imu = Eigen::Quaterniond::Identity();

  static estimation::LocalizerOptions DefaultLocalizerOptions();
  /// The controller the navigator runs: `controller` on `vehicle`, its top speed capped.
  vehicle::ControllerConfig TrackingController() const;
};

/// The keys of a navigator YAML (`strnav config describe navigator`): speed_mps,
/// margin_m, pose_source, and the nested vehicle, controller and localizer configs. The
/// mounts (T_base_laser, q_base_imu) are not in it: they come from the robot's TF.
/// Validate checks also that the speed is within the vehicle's max_speed_mps.
const params::Schema<NavigatorConfig>& NavigatorConfigSchema();
/// `base` with the keys of the YAML file `path`; std::runtime_error "path:line: key:
/// what".
NavigatorConfig LoadNavigatorConfig(const std::string& path, const NavigatorConfig& base = {});

/// The state machine's states.
enum class Mode {
  kIdle,              ///< no leg yet (the first tick plans one)
  kManeuvering,       ///< driving a manoeuvre onto the route
  kStoppingToReplan,  ///< off the manoeuvre: stopping to plan it again
  kTracking,          ///< tracking the route's reference
  kSlowed,            ///< tracking at half speed: an obstacle's conflict far ahead
  kWaiting,           ///< stopped on the route (an obstacle, the protective stop, lost)
  kFinished,          ///< every goal done (reached, skipped or given up)
};
const char* ToString(Mode mode);
/// The modes in which the route's reference is tracked (moving or held).
inline bool IsTracking(Mode m) {
  return m == Mode::kTracking || m == Mode::kSlowed || m == Mode::kWaiting;
}

enum class EventKind {
  kGoalUnreachable,   ///< the leg is skipped
  kRoutePlanned,      ///< the tracked route: `path` (smoothed), `reference`
  kManeuverPlanned,   ///< `path`: its poses
  kNoManeuver,        ///< none found: the tracker drives from here
  kManeuverOffTrack,  ///< stopping to plan it again
  kCornerManeuver,    ///< the route cannot be smoothed round a corner
  kKinematicRoute,    ///< no smooth route: Hybrid A* to the goal (`path`: its poses)
  kRouteOffTrack,  ///< off the tracked route by more than the margin allows: stopping to plan again
  kDetour,         ///< `path`: the detour round a moving obstacle
  kSlowDown,       ///< an obstacle's conflict far ahead: half speed
  kBackToSpeed,    ///< the way is clear again
  kWait,           ///< no detour: stopping to wait
  kResume,         ///< the way is clear: going on
  kProtectiveStop,      ///< an obstacle close ahead
  kLocalization,        ///< the localizer's status changed (`text`: the new one)
  kMapCorrection,       ///< the map layer moved the pose by more than 0.3 m
  kControllerFallback,  ///< the controller's command is a fallback (`text`: why)
  kControllerSolving,   ///< the controller solves again
  kArrived,             ///< the robot believes it is at the goal: the leg ends
  kRetry,               ///< the goal not reached at the end of the reference: planned again
  kGaveUp,              ///< the goal not reached in time: the next leg
  kFinished,            ///< no goal left
};
const char* ToString(EventKind kind);

struct Event {
  double t_s = 0.0;
  EventKind kind = EventKind::kFinished;
  Mode from = Mode::kIdle, to = Mode::kIdle;  ///< the mode before and after it
  int leg = 0;                                ///< 0-based
  std::string text;                           ///< a line for a person
  std::vector<Eigen::Vector2d> path;          ///< the route, manoeuvre or detour, when there is one
  /// kRoutePlanned: the reference the leg starts tracking.
  std::shared_ptr<const vehicle::ReferenceTrajectory> reference;
  double distance_m = 0.0;  ///< kArrived, kRetry, kGaveUp: the estimate's distance to the goal
};

/// An obstacle the navigator is told of (its perception's, or a simulation's truth),
/// in the map frame, moving at constant velocity.
struct Obstacle {
  Eigen::Vector2d position_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  double radius_m = 0.3;
};

struct TickInput {
  double t_s = 0.0;
  /// What the wheel encoders measure now: the rear-axle speed and the road-wheel angle.
  double speed_mps = 0.0;
  double steer_rad = 0.0;
  /// PoseSource::kExternal: the rear-axle pose in the map frame (required then).
  std::optional<vehicle::Pose2> pose;
};

struct TickOutput {
  double v_mps = 0.0, steer_rad = 0.0;  ///< the command to the actuators
  /// What made it: "maneuver", or the controller's CommandSource name.
  std::string source;
  double solve_time_s = 0.0;  ///< the controller's solve (0 when it did not solve)
  Mode mode = Mode::kIdle;
  int leg = 0;          ///< the current leg (0-based; the goal count when finished)
  vehicle::Pose2 pose;  ///< the pose it planned and tracked from this tick
  bool protective_stop = false;
  std::vector<Event> events;  ///< what happened this tick, in order
};

/// Counts over the navigator's life.
struct NavigatorStats {
  int fallbacks = 0;  ///< controller commands that were fallbacks
  int detours = 0, waits = 0, maneuvers = 0, protective_stops = 0;
  int kinematic_routes = 0;  ///< legs (or their rest) driven on a Hybrid A* route
  int route_replans = 0;     ///< stops to plan again off the tracked route
  int localization_losses = 0;
  std::vector<double> solve_us;  ///< the controller's optimal solves (microseconds)
};

class Navigator {
 public:
  /// `map` must outlive the navigator and be inflated by the vehicle's half-width +
  /// margin_m. Throws std::invalid_argument for an invalid configuration (naming the
  /// field), a map inflated otherwise, or a start outside the map.
  Navigator(const NavigatorConfig& config, const NavigationMap& map, const vehicle::Pose2& start);
  ~Navigator();
  Navigator(const Navigator&) = delete;
  Navigator& operator=(const Navigator&) = delete;

  /// The goals to drive to, in order, replacing any: the next tick drops the current leg
  /// and plans the first (its events say so).
  void SetGoals(std::vector<Eigen::Vector2d> goals);

  // Sensor messages for the localizer (PoseSource::kLocalizer), at any time between ticks.
  void AddOdometry(const msg::Odometry& odometry);
  void AddImu(const msg::Imu& imu);
  void AddScan(const msg::LaserScan& scan);
  /// The obstacles it knows of now (replacing the previous ones).
  void SetObstacles(std::vector<Obstacle> obstacles);

  /// One control tick at input.t_s (1 / control_rate_hz after the previous one).
  /// Throws std::invalid_argument, before anything changes, for a non-finite input, a
  /// time earlier than the previous tick's, or (PoseSource::kExternal) no finite pose.
  TickOutput Tick(const TickInput& input);

  Mode mode() const;
  bool finished() const { return mode() == Mode::kFinished; }
  const NavigatorStats& stats() const;
  /// The reference being tracked (empty before the first route), and how many times it
  /// has been replaced (a route, a detour, a hold, a retiming).
  const vehicle::ReferenceTrajectory& reference() const;
  long reference_revision() const;
  /// The manoeuvre stretch being driven (or the last one of the leg), nullptr if the
  /// leg has none.
  const vehicle::PathFollower* maneuver() const;
  /// Its localizer (nullptr with PoseSource::kExternal).
  const estimation::DualLayerLocalizer* localizer() const;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace strnav::navigation
