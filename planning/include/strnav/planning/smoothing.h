// Path smoothing with NLopt (through strnav::opt::NloptSolver) and the SE(2)
// reference trajectory {T_ref,k, u_ref,k} of the STR Robot paper (Eq. 7).
//
// Smoothing: the pruned path is resampled evenly (spacing h <= `spacing_m`); the
// interior samples x_1..x_{N-2} are the decision variables (the endpoints stay
// fixed). With kappa_i = |x_{i-1} - 2 x_i + x_{i+1}| / h^2 the curvature of evenly
// spaced samples and d the Euclidean distance field of the raw map (bilinear), the
// cost approximates integrals along the path:
//   w_smooth  sum kappa_i^2 h                           (bending energy: smoothness)
// + w_length  sum |x_{i+1} - x_i|^2 / h                 (length, even spacing)
// + w_curv    sum max(0, |k_i| - (1 - m_p) kappa_max)^2 h  (curvature <= 1 / R_min)
// + w_clear   sum max(0, clearance - d(x_i))^2 h        (clearance)
// + w_body    sum max(0, d_body - d(x_i))^2 h           (off the inflated obstacles)
// with k_i the DiscreteCurvature below (the constraints' measure), m_p the
// curvature_penalty_margin and d_body the raw clearance of the inflation's edge plus a
// cell, solved with L-BFGS in `curvature_stages` stages of growing w_curv, analytic
// gradients. Then (hard_curvature, the default) the limit becomes a constraint:
// |DiscreteCurvature| <= (1 - curvature_margin) kappa_max at every interior vertex
// (turn angle over mean segment length, which does not assume even spacing), solved
// by SLSQP with analytic Jacobians on small windows of samples around the vertices
// that violate it (see ImposeCurvature in smoothing.cc), the rest of the path fixed; a
// result above kappa_max is refused. The result is then checked on the inflated grid
// (every cell the polyline touches must be free). When it is refused and
// `max_attempts` allows another (1 by default: later attempts smoothed almost no query
// of the suite's office and maze maps that the first did not, at up to three times the
// time), the clearance weight is raised and the solve repeated; after `max_attempts`, when
// max_constrained_evaluations are spent, or when max_time_s of wall time has passed
// (NLopt's time limits bound every solve), the pruned path is
// returned unsmoothed with `smoothed = false` and a message that says why (a corner
// too tight for the limit names the curvature it needs and where), so the output is
// always collision-free.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/common/params.h"
#include "strnav/optimization/status.h"
#include "strnav/planning/occupancy_grid.h"
#include "strnav/vehicle/reference.h"

namespace strnav::planning {

struct SmootherOptions {
  double spacing_m = 0.2;
  double w_smooth = 1.0;
  double w_length = 0.2;
  double w_curvature = 10.0;  ///< first stage; x10 in each of `curvature_stages`
  int curvature_stages = 5;
  /// The penalty acts above (1 - this) * max_curvature_inv_m, so that its solution meets
  /// the constraints' (1 - curvature_margin) * max_curvature_inv_m without them.
  double curvature_penalty_margin = 0.07;
  double w_clearance = 200.0;
  /// Weight of the body term: it keeps the samples off the inflated obstacles (their raw
  /// clearance above the inflation's plus a cell).
  double w_body = 1e5;
  double max_curvature_inv_m = 0.8;  ///< 1 / R_min: tan(0.52) / 0.65 = 0.88 for the default car
  double clearance_m = 0.6;          ///< wanted distance to the nearest obstacle
  int max_iterations = 300;          ///< function evaluations per stage
  int max_attempts = 1;
  std::string algorithm = "lbfgs";  ///< any gradient-based NLopt algorithm of NloptSolver
  /// After the penalty stages, impose |kappa_i| <= (1 - curvature_margin) *
  /// max_curvature_inv_m at every interior sample as constraints, solved by
  /// `constrained_algorithm`; a result above max_curvature_inv_m is refused. false:
  /// the penalty alone (the curvature may then exceed the limit).
  bool hard_curvature = true;
  double curvature_margin = 0.01;
  std::string constrained_algorithm = "slsqp";  ///< NLopt, takes inequality constraints
  int max_constrained_iterations = 400;         ///< function evaluations per round
  int curvature_window = 8;    ///< samples freed on each side of a vertex above the limit
  int max_window_points = 24;  ///< points of one constrained solve; longer windows are cut
  /// Constrained (SLSQP) function evaluations of one Smooth call, over all its rounds
  /// and attempts: the deterministic bound on its time.
  int max_constrained_evaluations = 600;
  double max_time_s = 2.0;  ///< wall-clock bound of one Smooth call (a safety net)
};
/// Its keys, units and ranges (`strnav config describe smoother`); PathSmoother::Smooth
/// throws std::invalid_argument "smoother: key: what" for options outside them.
const params::Schema<SmootherOptions>& SmootherOptionsSchema();

struct SmoothResult {
  std::vector<Eigen::Vector2d> points_m;
  bool smoothed = false;             ///< false: the input path was returned (see message)
  bool collision_free = false;       ///< on the inflated grid
  double max_curvature_inv_m = 0.0;  ///< MaxDiscreteCurvature of points_m
  double min_clearance_m = 0.0;      ///< over the samples, from the raw map's distance field
  opt::SolveStatus status = opt::SolveStatus::kNotSolved;
  int evaluations = 0;
  int attempts = 0;
  double time_s = 0.0;
  std::string message;
};

class PathSmoother {
 public:
  /// `raw` gives the distance field, `inflated` the collision check. Both must outlive
  /// the smoother and have the same geometry.
  PathSmoother(const OccupancyGrid& raw, const OccupancyGrid& inflated);
  /// The same raw map and its distance field as `base` (shared, not computed again),
  /// checked on another inflated grid (e.g. the map inflated by a smaller margin).
  /// `inflated` must outlive the smoother and have base's geometry; throws
  /// std::invalid_argument otherwise.
  PathSmoother(const PathSmoother& base, const OccupancyGrid& inflated);

  SmoothResult Smooth(const std::vector<Eigen::Vector2d>& path_m,
                      const SmootherOptions& options = {}) const;

  /// Distance (m) to the nearest obstacle at a world point, bilinear; 0 outside.
  double Clearance(const Eigen::Vector2d& p, Eigen::Vector2d* gradient = nullptr) const;
  /// Every cell the polyline touches is free on the inflated grid.
  bool CollisionFree(const std::vector<Eigen::Vector2d>& points_m) const;
  /// The first point along the polyline in a blocked cell of the inflated grid (or
  /// outside it), if any.
  std::optional<Eigen::Vector2d> FirstBlocked(const std::vector<Eigen::Vector2d>& points_m) const;

 private:
  const OccupancyGrid& raw_;
  const OccupancyGrid& inflated_;
  std::shared_ptr<const std::vector<float>> field_;  ///< of raw_, shared between smoothers
  double body_distance_m_ = 0.0;          ///< the raw clearance below which inflated_ is blocked
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;  ///< of raw_'s origin
};

/// The discrete curvature at p1 of the polyline p0 p1 p2: the signed turn angle
/// over the mean of the two segment lengths (0 when a segment has zero length);
/// `gradient` (3 entries, optional) receives d kappa / d p0, d p1, d p2.
double DiscreteCurvature(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                         const Eigen::Vector2d& p2, Eigen::Vector2d* gradient = nullptr);
/// The largest |DiscreteCurvature| over the interior vertices of a polyline.
double MaxDiscreteCurvature(const std::vector<Eigen::Vector2d>& points_m);

/// Evenly spaced points along a polyline, both ends included, spacing <= spacing_m.
std::vector<Eigen::Vector2d> Resample(const std::vector<Eigen::Vector2d>& points_m,
                                      double spacing_m);

// ---- the reference trajectory (Eq. 7) -------------------------------------------

struct ReferenceOptions {
  double max_speed_mps = 1.1;  ///< cruise speed, <= the vehicle's v_max
  double max_lateral_accel_mps2 = 1.0;
  double max_accel_mps2 = 0.5;  ///< along the path, speeding up and slowing down
  double dt_s = 1.0 / 30.0;     ///< the controller's period
  double start_speed_mps = 0.0;
  double end_speed_mps = 0.0;
};
/// Its keys, units and ranges (`strnav config describe reference`).
const params::Schema<ReferenceOptions>& ReferenceOptionsSchema();

/// The reference along a path: arc-length parameterization, the speed profile (v <=
/// max_speed, v^2 |kappa| <= max_lateral_accel, |dv/dt| <= max_accel, given end
/// speeds), omega_ref = v kappa, sampled every dt_s from t0_s: each sample the pose
/// T_ref = (x, y, yaw) on SE(2), the input u_ref = (v, omega) and the curvature.
/// Throws std::invalid_argument for a path of fewer than 2 distinct points or options
/// outside ReferenceOptionsSchema() ("reference: key: what").
vehicle::ReferenceTrajectory MakeReference(const std::vector<Eigen::Vector2d>& path_m,
                                           const ReferenceOptions& options = {}, double t0_s = 0.0,
                                           const std::string& name = "");

}  // namespace strnav::planning
