// 2D scan-to-map matching: a planar laser scan registered against a truncated
// Euclidean distance field of an occupancy map, as a Ceres problem over the SE(2)
// pose [x, y, theta] of the laser in the map.
//
// The residual of a scan point p (laser frame) is the distance from the transformed
// point to the nearest occupied cell, read from the field through Ceres' bicubic
// interpolation (ceres::BiCubicInterpolator over a Grid2D-like adapter):
//   r_i = D(R(theta) p_i + t)                                            (1)
// minimised under a robust loss (ceres::CauchyLoss) together with a prior on the
// prediction (odometry) x0:
//   F(x) = sum_i rho(r_i^2) + || W (x - x0) ||^2,  W = sigma_p diag(1/s_t, 1/s_t, 1/s_r)  (2)
// This is the "likelihood field" model of Thrun, Burgard, Fox, Probabilistic Robotics
// (2005), Sec. 6.4, used as a least-squares objective as in Kohlbrecher et al. 2011
// (Hector SLAM) and Hess et al. 2016 (Cartographer, Eq. (CS)), here on a distance
// field. The field is truncated at `truncation_m`: points farther from every mapped
// obstacle have a zero gradient (they neither pull nor push).
//
// The covariance is the inverse Gauss-Newton Hessian of (2) at the solution,
//   Sigma = sigma_p^2 (sum_i w_i A_i^T N_i A_i + W^T W)^-1,  A_i = [I, dR/dtheta p_i],  (3)
// with w_i the robust weight rho'(r_i^2) and N_i the unit-trace structure tensor of the
// field's gradients around the point (n n^T at a wall of normal n: a point-to-line
// constraint; 0 in open space). The field's own gradient is not used there: an
// unsigned distance has its minimum, and a vanishing gradient, on the wall itself.
// Degeneracy (a corridor) is measured on the points' information alone: the
// translational block of that Hessian with the heading eliminated (Schur
// complement), whose smallest eigenvalue divided by the summed weights is the
// fraction of the scan constraining its weakest direction (0 in a perfect corridor,
// about 0.5 in a square room).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/common/params.h"
#include "strnav/optimization/se2.h"
#include "strnav/planning/occupancy_grid.h"

namespace strnav::estimation {

/// A truncated Euclidean distance field on a regular grid (no rotation). Values are the
/// distance (m) from each cell centre to the nearest occupied cell centre, at most
/// `truncation_m`; outside the grid the value is `truncation_m`. Cell (col, row)
/// covers [ox + col res, ox + (col + 1) res) x [oy + row res, ...) as in
/// planning::OccupancyGrid.
class DistanceGrid {
 public:
  DistanceGrid() = default;
  /// width x height cells, all at the truncation value. Throws std::invalid_argument
  /// for a non-positive size, resolution or truncation.
  DistanceGrid(int width, int height, double resolution_m, double origin_x_m, double origin_y_m,
               double truncation_m);

  /// The field of a map's occupied cells (unknown cells count as free), truncated.
  /// Throws std::invalid_argument for an empty grid, a rotated origin (yaw != 0) or a
  /// non-positive truncation. Cost: one exact distance transform (planning).
  static DistanceGrid FromOccupancyGrid(const planning::OccupancyGrid& grid, double truncation_m);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return resolution_m_; }
  double origin_x_m() const { return origin_x_m_; }
  double origin_y_m() const { return origin_y_m_; }
  double truncation_m() const { return truncation_m_; }

  float at(int col, int row) const {
    if (col < 0 || row < 0 || col >= width_ || row >= height_)
      return static_cast<float>(truncation_m_);
    return values_[Index(col, row)];
  }
  float& mutable_at(int col, int row) { return values_[Index(col, row)]; }
  std::vector<float>& values() { return values_; }
  const std::vector<float>& values() const { return values_; }

  /// The interpolated distance and its gradient (per metre) at a world point, by
  /// bicubic (Catmull-Rom) interpolation of the cell-centre values.
  double Evaluate(const Eigen::Vector2d& p_m, Eigen::Vector2d* gradient = nullptr) const;

  /// The Grid2D protocol of ceres::BiCubicInterpolator (row, col in cells).
  enum { DATA_DIMENSION = 1 };
  void GetValue(int row, int col, double* f) const { *f = at(col, row); }

 private:
  size_t Index(int col, int row) const {
    return static_cast<size_t>(row) * static_cast<size_t>(width_) + static_cast<size_t>(col);
  }
  int width_ = 0, height_ = 0;
  double resolution_m_ = 0.05, origin_x_m_ = 0.0, origin_y_m_ = 0.0, truncation_m_ = 1.0;
  std::vector<float> values_;
};

struct ScanToMapOptions {
  int max_iterations = 40;           ///< Ceres iterations per stage (Levenberg-Marquardt)
  double loss_scale_m = 0.1;         ///< ceres::CauchyLoss scale on r (m)
  double point_sigma_m = 0.05;       ///< std of r, weighs the prior against r
  double prior_sigma_m = 0.5;        ///< prior on the prediction, translation std (m)
  double prior_sigma_rad = 0.2;      ///< prior on the prediction, heading std (rad)
  int min_points = 30;               ///< fewer scan points -> kTooFewPoints
  double inlier_distance_m = 0.1;    ///< a point within this of the map is an inlier
  double min_inlier_fraction = 0.3;  ///< fewer inliers (of all points) -> kLowScore
  double min_constraint = 0.03;      ///< weakest-direction fraction below -> kDegenerate
  double max_jump_m = 0.8;           ///< |t - t0| above -> kDiverged ...
  double max_jump_rad = 0.8;         ///< |theta - theta0| above -> kDiverged ...
  /// ... unless at least this fraction of the points are inliers: the prediction was
  /// wrong (odometry that stalled then caught up in one step), the match is not.
  double confident_inlier_fraction = 0.9;
  /// Coarse-to-fine: before the fine solve, solve with the loss scale multiplied by
  /// this (>= 1; 1 = a single solve), which widens the basin of convergence.
  double coarse_loss_factor = 4.0;
  /// Global search for a wide basin (Olson 2009, "Real-time correlative scan matching",
  /// brute force over a window): when the solve from the prediction leaves fewer than
  /// search_below_inliers of the points as inliers, the poses of a grid of
  /// +-search_window_m (steps of one cell) x +-search_window_rad (steps of
  /// search_step_rad) around the prediction are scored by the summed truncated
  /// distance at the points' cells, and the solve restarts from the best one; the
  /// better of the two solutions (by inliers) is kept. 0 disables.
  double search_below_inliers = 0.8;
  double search_window_m = 0.5;
  double search_window_rad = 0.6;
  double search_step_rad = 0.01;
  /// When the search still leaves too few inliers, it is repeated once over a heading
  /// window this many times wider (at twice the step), e.g. after odometry that stalled
  /// during a turn catches up in one step. 1 disables.
  double wide_search_factor = 3.0;
};

/// Its keys, units, ranges and meaning (`strnav config describe scan_to_map`).
const params::Schema<ScanToMapOptions>& ScanToMapOptionsSchema();
/// Throws std::invalid_argument "scan_to_map: key: what" for options out of range.
void ValidateScanToMapOptions(const ScanToMapOptions& options);

enum class ScanToMapStatus {
  kAccepted,      ///< the match is good
  kTooFewPoints,  ///< rejected: the prediction is returned
  kLowScore,      ///< rejected: too few inliers after the solve (wrong map, unmapped place)
  kDegenerate,    ///< the scan leaves a direction unconstrained (corridor): the pose is
                  ///< the solution (the prior holds the weak direction), flagged
  kDiverged,      ///< rejected: the solution jumped too far from the prediction
};
const char* ScanToMapStatusName(ScanToMapStatus s);

struct ScanToMapResult {
  ScanToMapStatus status = ScanToMapStatus::kTooFewPoints;
  opt::SE2 T_map_laser;                                  ///< the estimate (prediction if rejected)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of [x, y, theta], Eq. (3)
  double inlier_fraction = 0.0;  ///< points within inlier_distance_m of the map
  double mean_distance_m = 0.0;  ///< mean |r| over the inliers
  double constraint = 0.0;       ///< weakest-direction fraction (see the header comment)
  Eigen::Vector2d weak_direction = Eigen::Vector2d::Zero();  ///< its unit direction (map)
  int iterations = 0;                                        ///< Ceres iterations, all stages
  bool searched = false;                                     ///< the global search ran
  /// Accepted, or degenerate (usable: the weak direction stays at the prediction).
  bool usable() const {
    return status == ScanToMapStatus::kAccepted || status == ScanToMapStatus::kDegenerate;
  }
  bool accepted() const { return status == ScanToMapStatus::kAccepted; }
};

/// Registers `points` (laser frame) against `field`, starting from and with a prior at
/// `prediction` = T_map_laser. Invalid options throw std::invalid_argument. Cost: a
/// few Ceres solves over points.size() residuals; allocates the problem.
ScanToMapResult MatchScanToMap(const DistanceGrid& field,
                               const std::vector<Eigen::Vector2d>& points,
                               const opt::SE2& prediction, const ScanToMapOptions& options = {});

}  // namespace strnav::estimation
