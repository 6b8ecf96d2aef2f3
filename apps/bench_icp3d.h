// `strnav bench icp3d`: the B5 icp3d benchmark (docs/benchmarks.md). On the fast_gicp pair and
// libpointmatcher's cloud.00000/cloud.00001, strnav's point-to-plane ICP (`strnav`) and
// GICP (`strnav_gicp`) and PCL's IterativeClosestPoint (`pcl_icp`) and
// GeneralizedIterativeClosestPoint (`pcl_gicp`) register the same voxel-downsampled
// clouds from the identity; each is scored against the reference transform.
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "plan_commands.h"  // Action

namespace strnav::app {

struct BenchIcp3dOptions {
  std::string data_dir;  ///< the folder holding fast_gicp/ and libpointmatcher/
  int repetitions = 5;   ///< runs per method; time_ms is their median
  int threads = 1;       ///< strnav's threads (PCL's registration is single-threaded)
  /// strnav's Icp3dOptions::coarse_points (0: no coarse stage); -1: its default.
  int coarse_points = -1;
  int max_iterations = 0;         ///< strnav's Icp3dOptions::max_iterations; 0: its default
  int coarse_max_iterations = 0;  ///< Icp3dOptions::coarse_max_iterations; 0: its default
  /// The basin of convergence: strnav's point-to-plane ICP from this many initial guesses
  /// off the reference (0: not run), each reference * offset with a uniform x, y offset
  /// in +-basin_m and a yaw in +-basin_deg (std::mt19937 seeded basin_seed), so that the
  /// guess's error is the offset. Their times leave out the clouds' KD-tree and normals,
  /// built once.
  int basin_trials = 0;
  double basin_m = 1.5;
  double basin_deg = 20.0;
  uint32_t basin_seed = 42;
  bool quiet = false;  ///< no table on stdout
};

/// Runs the benchmark; returns {"fast_gicp": {...}, "libpointmatcher": {...}}, each with
/// `strnav`, `strnav_gicp`, `pcl_icp`, `pcl_gicp` = {translation_error_m,
/// rotation_error_deg, time_ms (median), converged, and for strnav iterations and
/// coarse_iterations} and `inputs` = {source_points, target_points, voxel_m, repetitions}; with
/// basin_trials > 0 also `basin` = {trials, max_offset_m, max_yaw_deg, seed, within_goal (2 cm and
/// 0.2 deg of the reference), converged, median_time_ms, failures: [{trial, translation_error_m,
/// rotation_error_deg, status, iterations}]}. Throws std::runtime_error naming a missing or bad
/// data file, std::invalid_argument for bad options.
nlohmann::json RunBenchIcp3d(const BenchIcp3dOptions& options);

/// Adds `icp3d` to `bench`: strnav bench icp3d [--data DIR] [--json F] [--repetitions N]
/// [--threads N] [--coarse-points N] [--max-iterations N] [--coarse-max-iterations N]
/// [--basin N [--basin-m M] [--basin-deg D] [--basin-seed S]].
void AddBenchIcp3dCommand(CLI::App& bench, Action* action);

}  // namespace strnav::app
