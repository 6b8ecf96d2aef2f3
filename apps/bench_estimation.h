// `strnav bench estimation --json F`: B5 of docs/benchmarks.md on the shared real data.
//   robot_localization_bag1 = {final_position, distance_to_reference_m, realtime_factor}
//   slam2d.<intel|mit-csail>.<estimator> = {translation_m {mean, std},
//       rotation_deg {mean, std}, relations, scans_per_s}
//   icp3d (bench_icp3d.h)
//   lio.sequences = [{name, ate_rmse_m, drift_percent, realtime_factor,
//       cpu_realtime_factor, lidar_only: {the same}, wheel: {the same, lio_wheel.yaml}}] on
//       lio_outdoor, lio_turns, lio_corridor, lio_open_field (data/scenarios), recorded
//       into a temporary folder first
// The runs are those of `strnav eval ekf`, `eval slam2d` and `eval lio` (eval_commands.h).
#pragma once

#include <CLI/CLI.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

/// Adds `estimation` to the `bench` subcommand.
void AddBenchEstimationCommand(CLI::App& bench, Action* action);

}  // namespace strnav::app
