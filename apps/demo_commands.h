// `strnav demo`: the main job, one mission of several goals on a map (the shipped demo
// map by default), and `strnav bench navigation`: random missions on maps (B7). The
// mission itself (planning, manoeuvres, tracking, avoidance, localization, faults) is
// mission_runner.h's.
#pragma once

#include <CLI/CLI.hpp>

#include "mission_runner.h"
#include "output.h"
#include "plan_commands.h"  // Action

namespace strnav::app {

// The options `demo` and `bench navigation` share.
struct MissionArgs {
  std::string controller = "agmpc";
  std::string profile = "realistic";
  std::string config;  // default: data/configs/tracking_realistic.yaml for realistic
  std::string vehicle = DataFile("configs/vehicle.yaml");
  double speed_mps = 1.0;
  int obstacles_per_leg = 1;
  double margin_m = 0.3;  // planned clearance beyond D_s (tracking error, off-tracking)
  std::string localization = "estimator";
  // Every second scan: a quarter less CPU per mission than every scan, the same ATE
  // (default demo: 3.2 s against 4.3 s of CPU, ATE 0.010 m both).
  int scan_odometry_every = 2;
  uint64_t seed = 1;
};

struct DemoArgs : MissionArgs {
  std::string map = DataFile("maps/demo.yaml");
  std::string start = "16,9,0";
  std::vector<std::string> goals = {"44,10", "45,28", "15,30", "10,14"};
  std::string out = "out/demo";
  std::vector<std::string> faults;
  std::string record;  ///< a ROS1 bag of the mission's sensors and true pose
};

/// The mission's inputs that do not depend on the map: vehicle, profile, controller,
/// speed, margin, localization, seed. Throws InputError for a bad one.
MissionSpec BaseSpec(const MissionArgs& args);
/// The options of `strnav demo` (also strnav_sim_node's).
void AddDemoOptions(CLI::App* command, DemoArgs* args);
/// Runs the demo mission and writes its outputs; `navigator` makes the navigator it
/// drives (empty: in this process). Returns the exit code (0: every goal reached with
/// no collision).
int RunDemo(const DemoArgs& args, const NavigatorFactory& navigator = {});

/// `strnav demo` and `strnav bench navigation` (random missions on maps).
void AddDemoCommand(CLI::App& app, CLI::App& bench, Action* action);

}  // namespace strnav::app
