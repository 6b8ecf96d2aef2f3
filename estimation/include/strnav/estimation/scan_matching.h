// 2D scan-to-scan matching of planar laser scans: point-to-line ICP (Censi 2008,
// "An ICP variant using a point-to-line metric", ICRA) solved as a Ceres problem over
// the SE(2) increment [x, y, theta], and an odometry estimator that chains the
// increments of consecutive CARMEN FLASER scans.
//
// The metric (Censi 2008, Eq. (2)): for a point p of the current scan and its
// correspondence q (with unit normal n of the line through q and its neighbours) in the
// reference scan, the residual is
//   r = n^T (R(theta) p + t - q),
// summed under a robust loss (ceres::HuberLoss). T = (R, t) is the pose of the current
// scan's frame in the reference scan's frame (T_ref_cur). Correspondences are
// re-associated between outer iterations with a shrinking distance threshold.
// A weak prior on the odometry increment keeps directions the scans do not constrain
// (a corridor's axis) at the odometry value.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/common/params.h"
#include "strnav/estimation/carmen.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/optimization/se2.h"

namespace strnav::estimation {

/// The returns of a scan as points in the laser frame (m), in beam order. Returns at or
/// above max_range_m, below min_range_m or not finite are dropped.
std::vector<Eigen::Vector2d> ScanToPoints(const CarmenLaserScan& scan, double max_range_m,
                                          double min_range_m = 0.01);

struct ScanMatchOptions {
  int outer_iterations = 8;             ///< re-associations (each a Ceres solve)
  int inner_iterations = 10;            ///< Ceres iterations per outer iteration
  double initial_max_distance_m = 0.5;  ///< correspondence gate, first iteration
  double min_max_distance_m = 0.1;      ///< the gate never shrinks below this
  double distance_shrink = 0.6;         ///< gate factor per outer iteration
  double huber_m = 0.05;                ///< ceres::HuberLoss scale on r (m)
  double normal_radius_m = 0.3;         ///< neighbours (in beam order) for normals
  int min_correspondences = 30;         ///< fewer -> kTooFewCorrespondences
  double point_sigma_m = 0.02;          ///< std of r, weighs the prior against r
  double prior_sigma_m = 0.5;           ///< odometry prior, translation std (m)
  double prior_sigma_rad = 0.2;         ///< odometry prior, heading std (rad)
  double max_jump_m = 0.5;              ///< |t - t_odom| above -> kDiverged
  double max_jump_rad = 0.35;           ///< |theta - theta_odom| above -> kDiverged
  double max_mean_residual_m = 0.1;     ///< mean |r| above -> kDiverged
  double convergence_m = 1e-5;          ///< update below (and rad) -> converged
};

/// Its keys, units and ranges (`strnav config describe scan_match`).
const params::Schema<ScanMatchOptions>& ScanMatchOptionsSchema();
/// Throws std::invalid_argument "scan_match: key: what" for options out of range.
void ValidateScanMatchOptions(const ScanMatchOptions& options);

enum class ScanMatchStatus {
  kConverged,              ///< accepted
  kTooFewCorrespondences,  ///< rejected: the guess is returned
  kDiverged,               ///< rejected (jump or residual too large): the guess is returned
};
const char* ScanMatchStatusName(ScanMatchStatus s);

struct ScanMatchResult {
  ScanMatchStatus status = ScanMatchStatus::kTooFewCorrespondences;
  opt::SE2 T_ref_cur;            ///< the estimate (the guess when rejected)
  double mean_residual_m = 0.0;  ///< mean |r| over the final correspondences
  int correspondences = 0;       ///< in the final association
  int iterations = 0;            ///< outer iterations run
  bool accepted() const { return status == ScanMatchStatus::kConverged; }
};

/// A reference scan prepared for matching: its points, their line normals (from the
/// neighbours in beam order, by PCA) and a uniform grid for nearest-neighbour search.
/// Built once per scan (cost O(n log n)); queries allocate nothing.
class ScanReference {
 public:
  ScanReference(std::vector<Eigen::Vector2d> points, double normal_radius_m, double cell_size_m);
  /// Index of the point with a valid normal nearest to p within max_distance_m
  /// (<= cell size), or -1.
  int Nearest(const Eigen::Vector2d& p, double max_distance_m) const;
  const std::vector<Eigen::Vector2d>& points() const { return points_; }
  const std::vector<Eigen::Vector2d>& normals() const { return normals_; }

 private:
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector2d> normals_;  ///< zero where no line could be fitted
  double cell_size_m_;
  std::vector<std::pair<long long, int>> cells_;  ///< (cell key, point index), sorted
};

/// Point-to-line ICP of `current` (points in its own frame) against `reference`,
/// starting from (and with a weak prior at) `guess` = T_ref_cur from odometry.
/// Invalid options throw std::invalid_argument (ValidateScanMatchOptions).
ScanMatchResult MatchScans(const ScanReference& reference,
                           const std::vector<Eigen::Vector2d>& current, const opt::SE2& guess,
                           const ScanMatchOptions& options = {});

struct ScanOdometryOptions {
  ScanMatchOptions match;
  double max_range_m = 80.0;  ///< returns at or above are dropped (no return)
  /// Scans are matched against the last keyframe, which is replaced by the current scan
  /// once the robot has moved this far from it (either bound; 0, 0: every scan). Fewer
  /// links in the chain accumulate less drift.
  double keyframe_distance_m = 2.0;
  double keyframe_angle_rad = 0.5;
  /// Called with (scans done, scans in all) every 100 scans and at the end; optional,
  /// not owned (must outlive the run).
  const std::function<void(size_t, size_t)>* progress = nullptr;
};
/// Its keys (`strnav config describe scan_odometry`; `progress` is code only).
const params::Schema<ScanOdometryOptions>& ScanOdometryOptionsSchema();
/// As ValidateScanMatchOptions, for the odometry options (and their `match`).
void ValidateScanOdometryOptions(const ScanOdometryOptions& options);

struct ScanOdometryResult {
  std::vector<StampedPose> trajectory;  ///< robot pose at each scan's ipc_timestamp
  int matched = 0;                      ///< increments from accepted matches
  int rejected = 0;                     ///< increments from odometry
  double mean_residual_m = 0.0;         ///< over the accepted matches
};
/// Chains the scan-to-keyframe increments of the FLASER scans (the odometry increment
/// where a match is rejected), starting at the first scan's odometry pose.
/// The laser's mounting (odom_pose^-1 * laser_pose of each scan) is taken into account.
ScanOdometryResult RunScanOdometry(const CarmenLog& log, const ScanOdometryOptions& options = {});

}  // namespace strnav::estimation
