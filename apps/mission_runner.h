// One simulated navigation mission (`strnav demo`, `strnav bench navigation`): a robot
// drives a list of goals on a map. For each goal (a leg) the improved A* plans on the
// inflated grid, a manoeuvre (forward and reverse arcs) brings the robot onto the plan
// when it does not leave along the robot's heading (stopped and planned again when the
// robot leaves its arcs), NLopt smooths the route from the robot's heading on, and the
// timed reference is tracked by a controller (A-GMPC by default) at 30 Hz on the plant
// of a simulation profile. Pedestrians cross each leg; they are avoided by the Bezier
// detour (Eq. 8, within the route's curvature limit) re-planned every 0.5 s, or waited
// for (a stop along the route), and a protective stop keeps the robot off them
// whatever the planner thinks. They are cylinders in the simulated world, so the LiDAR
// sees them; the avoidance is told where they are (perception is not simulated). The
// pose the stack plans and tracks from is the dual-layer localizer's (EKF +
// scan-to-map) on the simulated sensors, or the profile's noisy true pose; the true
// pose only judges (contacts, errors). Faults (mission_faults.h) can be injected.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mission_faults.h"
#include "strnav/estimation/scan_to_map.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/map_render.h"
#include "strnav/planning/occupancy_grid.h"
#include "strnav/planning/smoothing.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/tracking.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::app {

// What the controller and the planner take for the robot's pose.
enum class Localization {
  kEstimator,  ///< the dual-layer localizer on the simulated sensors
  kFeedback,   ///< the profile's feedback: the true pose with its noise
};

// One mission: the inputs (maps and the controller are shared, not copied).
struct MissionSpec {
  const planning::OccupancyGrid* raw = nullptr;
  const planning::OccupancyGrid* inflated = nullptr;
  const planning::PathSmoother* smoother = nullptr;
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
  /// The map layer's field (scan-to-map against it); nullptr: odometry only.
  const estimation::DistanceGrid* field = nullptr;
  /// Scan odometry on every k-th LiDAR scan (LocalizerOptions::scan_odometry_every).
  int scan_odometry_every = 2;
  std::vector<Fault> faults;
  bool verbose = true;  ///< print events as they happen
  bool record = true;   ///< keep the CSV, the TUM poses and the drawing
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
  double min_clearance = 1e9, min_obstacle = 1e9;
  double xt_rmse = 0.0, ate = 0.0, sim_time_s = 0.0, wall_s = 0.0;
  std::vector<double> solve_us, leg_times_s;
  std::vector<std::string> events;
  std::string csv;
  std::vector<estimation::StampedPose> truth_tum, est_tum;
  std::vector<planning::MapPolyline> lines;
  int collisions() const { return map_contacts.episodes + pedestrian_contacts.episodes; }
  bool success() const { return reached == goals && collisions() == 0; }
};

/// True when p lies on a blocked cell of g or outside it.
bool BlockedOn(const planning::OccupancyGrid& g, const Eigen::Vector2d& p);

/// Runs one mission (deterministic for a given spec).
MissionResult RunMission(const MissionSpec& m);

}  // namespace strnav::app
