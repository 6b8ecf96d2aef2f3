#include "strnav/estimation/scan_to_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <Eigen/Eigenvalues>

#include "scan2d_common.h"
#include "strnav/common/params.h"
#include "strnav/planning/inflation.h"

namespace strnav::estimation {
namespace {

using opt::SE2;
using Interpolator = ceres::BiCubicInterpolator<DistanceGrid>;

using internal::WrapAngle;
using PriorCost = internal::Se2PriorCost;  // Eq. (2)

// All the points' residuals of Eq. (1) in one block, each robustified by the Cauchy
// loss rho(s) = c^2 log(1 + s / c^2) as r'_i = sqrt(rho(r_i^2)) (sign kept), so that
// sum r'_i^2 = sum rho(r_i^2) is exactly the robust part of Eq. (2); dr'/dx =
// rho'(r^2) r / r' dr/dx. One block (one sin/cos per evaluation, no per-point block
// overhead) instead of a block and a ceres::LossFunction per point. Parameters
// [x, y, theta].
class ScanFieldCost final : public ceres::CostFunction {
 public:
  ScanFieldCost(const Interpolator& interpolator, const DistanceGrid& field,
                const std::vector<Eigen::Vector2d>& points)
      : interpolator_(interpolator), field_(field), points_(points) {
    set_num_residuals(static_cast<int>(points.size()));
    mutable_parameter_block_sizes()->push_back(3);
  }
  void set_loss_scale(double c) { c2_ = c * c; }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    const double inv_res = 1.0 / field_.resolution_m();
    const double ox = x[0] - field_.origin_x_m(), oy = x[1] - field_.origin_y_m();
    double* J = jacobians != nullptr ? jacobians[0] : nullptr;
    for (size_t i = 0; i < points_.size(); ++i) {
      const Eigen::Vector2d& p = points_[i];
      const double rx = c * p.x() - s * p.y(), ry = s * p.x() + c * p.y();
      // Cell-centre coordinates: the centre of (col, row) is at integer (col, row).
      double f = 0.0, dfdr = 0.0, dfdc = 0.0;
      interpolator_.Evaluate((ry + oy) * inv_res - 0.5, (rx + ox) * inv_res - 0.5, &f, &dfdr,
                             &dfdc);
      const double rho = c2_ * std::log1p(f * f / c2_);
      const double r = std::copysign(std::sqrt(rho), f);
      residuals[i] = r;
      if (J != nullptr) {
        // rho'(f^2) f / r, -> 1 as f -> 0.
        const double scale = std::abs(r) > 1e-12 ? f / (1.0 + f * f / c2_) / r : 1.0;
        const double gx = dfdc * inv_res * scale, gy = dfdr * inv_res * scale;
        J[3 * i + 0] = gx;
        J[3 * i + 1] = gy;
        J[3 * i + 2] = gx * -ry + gy * rx;  // g^T dR/dtheta p
      }
    }
    return true;
  }

 private:
  const Interpolator& interpolator_;
  const DistanceGrid& field_;
  const std::vector<Eigen::Vector2d>& points_;
  double c2_ = 0.01;
};

}  // namespace

DistanceGrid::DistanceGrid(int width, int height, double resolution_m, double origin_x_m,
                           double origin_y_m, double truncation_m)
    : width_(width),
      height_(height),
      resolution_m_(resolution_m),
      origin_x_m_(origin_x_m),
      origin_y_m_(origin_y_m),
      truncation_m_(truncation_m) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("DistanceGrid: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive");
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("DistanceGrid: resolution_m = " + params::Shortest(resolution_m) +
                                " must be finite and > 0");
  }
  if (!(truncation_m > 0.0) || !std::isfinite(truncation_m)) {
    throw std::invalid_argument("DistanceGrid: truncation_m = " + params::Shortest(truncation_m) +
                                " must be finite and > 0");
  }
  values_.assign(static_cast<size_t>(width) * static_cast<size_t>(height),
                 static_cast<float>(truncation_m));
}

DistanceGrid DistanceGrid::FromOccupancyGrid(const planning::OccupancyGrid& grid,
                                             double truncation_m) {
  if (grid.width() <= 0 || grid.height() <= 0) {
    throw std::invalid_argument("DistanceGrid::FromOccupancyGrid: the map is empty");
  }
  if (grid.origin_yaw_rad() != 0.0) {
    throw std::invalid_argument("DistanceGrid::FromOccupancyGrid: origin yaw " +
                                std::to_string(grid.origin_yaw_rad()) +
                                " rad is not supported (only 0)");
  }
  DistanceGrid out(grid.width(), grid.height(), grid.resolution_m(), grid.origin_x_m(),
                   grid.origin_y_m(), truncation_m);
  const std::vector<float> d = planning::DistanceField(grid);
  const auto t = static_cast<float>(truncation_m);
  for (size_t i = 0; i < d.size(); ++i) out.values_[i] = std::min(d[i], t);
  return out;
}

double DistanceGrid::Evaluate(const Eigen::Vector2d& p_m, Eigen::Vector2d* gradient) const {
  const Interpolator interpolator(*this);
  const double inv_res = 1.0 / resolution_m_;
  const double u = (p_m.x() - origin_x_m_) * inv_res - 0.5;
  const double v = (p_m.y() - origin_y_m_) * inv_res - 0.5;
  double f = 0.0, dfdr = 0.0, dfdc = 0.0;
  interpolator.Evaluate(v, u, &f, &dfdr, &dfdc);
  if (gradient != nullptr) *gradient = Eigen::Vector2d(dfdc * inv_res, dfdr * inv_res);
  return f;
}

const char* ScanToMapStatusName(ScanToMapStatus s) {
  switch (s) {
    case ScanToMapStatus::kAccepted:
      return "accepted";
    case ScanToMapStatus::kTooFewPoints:
      return "too_few_points";
    case ScanToMapStatus::kLowScore:
      return "low_score";
    case ScanToMapStatus::kDegenerate:
      return "degenerate";
    case ScanToMapStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

const params::Schema<ScanToMapOptions>& ScanToMapOptionsSchema() {
  using O = ScanToMapOptions;
  using params::AboveUpTo;
  using params::Between;
  static const params::Schema<O> s =
      params::Schema<O>("scan_to_map",
                        "Scan-to-map matching on the map's distance field (Eq. (19)): "
                        "the map layer of the dual-layer localizer.")
          .Integer("max_iterations", &O::max_iterations, 1, 10000, "Ceres iterations per stage")
          .Number("loss_scale_m", &O::loss_scale_m, "m", AboveUpTo(0.0, 100.0),
                  "the Cauchy loss's scale on the residuals")
          .Number("point_sigma_m", &O::point_sigma_m, "m", AboveUpTo(0.0, 10.0),
                  "a residual's sigma: weighs the prior against the points")
          .Number("prior_sigma_m", &O::prior_sigma_m, "m", AboveUpTo(0.0, 1000.0),
                  "the prediction's prior, translation")
          .Number("prior_sigma_rad", &O::prior_sigma_rad, "rad", AboveUpTo(0.0, 10.0),
                  "the prediction's prior, heading")
          .Integer("min_points", &O::min_points, 1, 10000000, "fewer scan points: rejected")
          .Number("inlier_distance_m", &O::inlier_distance_m, "m", AboveUpTo(0.0, 100.0),
                  "a point this close to the map is an inlier")
          .Number("min_inlier_fraction", &O::min_inlier_fraction, "", Between(0.0, 1.0),
                  "fewer inliers: rejected")
          .Number("min_constraint", &O::min_constraint, "", Between(0.0, 1.0),
                  "the weakest direction's share below this: degenerate")
          .Number("max_jump_m", &O::max_jump_m, "m", AboveUpTo(0.0, 1000.0),
                  "a solution farther from the prediction: diverged")
          .Number("max_jump_rad", &O::max_jump_rad, "rad", AboveUpTo(0.0, 10.0),
                  "a solution turned more from the prediction: diverged")
          .Number("confident_inlier_fraction", &O::confident_inlier_fraction, "", Between(0.0, 1.0),
                  "unless at least this share of the points are inliers")
          .Number("coarse_loss_factor", &O::coarse_loss_factor, "", Between(1.0, 1000.0),
                  "a first solve with the loss scale times this (1: a single solve)")
          .Number("search_below_inliers", &O::search_below_inliers, "", Between(0.0, 1.0),
                  "fewer inliers than this after the solve: a window search (0: off)")
          .Number("search_window_m", &O::search_window_m, "m", Between(0.0, 100.0),
                  "the search's +- translation")
          .Number("search_window_rad", &O::search_window_rad, "rad", Between(0.0, 10.0),
                  "the search's +- heading")
          .Number("search_step_rad", &O::search_step_rad, "rad", AboveUpTo(0.0, 10.0),
                  "the search's heading step")
          .Number("wide_search_factor", &O::wide_search_factor, "", Between(1.0, 1000.0),
                  "a second search over a window this many times wider (1: off)");
  return s;
}

void ValidateScanToMapOptions(const ScanToMapOptions& o) { ScanToMapOptionsSchema().Validate(o); }

namespace {

// Levenberg-Marquardt on Eq. (2) from x (in place); returns the iterations run.
int SolveFromStart(const DistanceGrid& field, const Interpolator& interpolator,
                   const std::vector<Eigen::Vector2d>& points, const Eigen::Vector3d& x0,
                   const Eigen::Vector3d& prior_w, const ScanToMapOptions& o, double* x) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = o.max_iterations;
  solver_options.parameter_tolerance = 1e-7;  // relative to |x|: ~1e-5 m in a 100 m map
  solver_options.function_tolerance = 1e-7;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;
  ceres::Problem problem;  // owns the two cost functions
  auto* scan_cost = new ScanFieldCost(interpolator, field, points);
  problem.AddResidualBlock(scan_cost, nullptr, x);
  problem.AddResidualBlock(new PriorCost(x0, prior_w), nullptr, x);
  int iterations = 0;
  // Coarse (wide loss) then fine: the same residuals under a wider then the final
  // robust scale, so points far from their wall still pull at first.
  const bool two_stages = o.coarse_loss_factor > 1.0;
  for (int stage = two_stages ? 0 : 1; stage < 2; ++stage) {
    scan_cost->set_loss_scale(stage == 0 ? o.loss_scale_m * o.coarse_loss_factor : o.loss_scale_m);
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
  }
  return iterations;
}

int CountInliers(const DistanceGrid& field, const std::vector<Eigen::Vector2d>& points,
                 const double* x, double inlier_distance_m) {
  const SE2 T(x[0], x[1], x[2]);
  int inliers = 0;
  for (const Eigen::Vector2d& p : points) {
    if (std::abs(field.Evaluate(T * p)) <= inlier_distance_m) ++inliers;
  }
  return inliers;
}

// The brute-force window search (see ScanToMapOptions::search_*): translations on the
// field's cells, the score the summed truncated distance at the points' cells (lower
// is better). Returns the best pose.
Eigen::Vector3d SearchWindow(const DistanceGrid& field, const std::vector<Eigen::Vector2d>& points,
                             const Eigen::Vector3d& center, const ScanToMapOptions& o) {
  const double res = field.resolution_m();
  const int nt = static_cast<int>(std::floor(o.search_window_m / res));
  const int na = static_cast<int>(std::floor(o.search_window_rad / o.search_step_rad));
  // At most ~100 points score a pose (every k-th in beam order).
  const size_t stride = std::max<size_t>(1, points.size() / 100);
  std::vector<Eigen::Vector2i> cells;
  cells.reserve(points.size() / stride + 1);
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_x = center;
  std::vector<float> sums(static_cast<size_t>((2 * nt + 1) * (2 * nt + 1)));
  for (int ia = -na; ia <= na; ++ia) {
    const double theta = center[2] + ia * o.search_step_rad;
    const double c = std::cos(theta), s = std::sin(theta);
    cells.clear();
    for (size_t i = 0; i < points.size(); i += stride) {
      const Eigen::Vector2d& p = points[i];
      const double wx = c * p.x() - s * p.y() + center[0];
      const double wy = s * p.x() + c * p.y() + center[1];
      cells.emplace_back(static_cast<int>(std::floor((wx - field.origin_x_m()) / res)),
                         static_cast<int>(std::floor((wy - field.origin_y_m()) / res)));
    }
    std::fill(sums.begin(), sums.end(), 0.0f);
    for (const Eigen::Vector2i& cell : cells) {
      size_t k = 0;
      for (int dr = -nt; dr <= nt; ++dr) {
        for (int dc = -nt; dc <= nt; ++dc) sums[k++] += field.at(cell.x() + dc, cell.y() + dr);
      }
    }
    size_t k = 0;
    for (int dr = -nt; dr <= nt; ++dr) {
      for (int dc = -nt; dc <= nt; ++dc, ++k) {
        // Ties (and near-ties) go to the pose nearer the prediction.
        const double score = sums[k] + 1e-6 * (std::abs(dr) + std::abs(dc) + std::abs(ia));
        if (score < best) {
          best = score;
          best_x = Eigen::Vector3d(center[0] + dc * res, center[1] + dr * res, theta);
        }
      }
    }
  }
  return best_x;
}

}  // namespace

ScanToMapResult MatchScanToMap(const DistanceGrid& field,
                               const std::vector<Eigen::Vector2d>& points, const SE2& prediction,
                               const ScanToMapOptions& o) {
  ValidateScanToMapOptions(o);
  ScanToMapResult result;
  result.T_map_laser = prediction;
  const int n = static_cast<int>(points.size());
  if (n < o.min_points || field.width() == 0) {
    result.status = ScanToMapStatus::kTooFewPoints;
    return result;
  }
  const Eigen::Vector3d x0(prediction.x(), prediction.y(), prediction.angle());
  double x[3] = {x0[0], x0[1], x0[2]};
  const Eigen::Vector3d prior_w(o.point_sigma_m / o.prior_sigma_m,
                                o.point_sigma_m / o.prior_sigma_m,
                                o.point_sigma_m / o.prior_sigma_rad);
  const Interpolator interpolator(field);
  result.iterations = SolveFromStart(field, interpolator, points, x0, prior_w, o, x);
  if (o.search_below_inliers > 0.0) {
    int inliers = CountInliers(field, points, x, o.inlier_distance_m);
    ScanToMapOptions window = o;
    for (int round = 0; round < 2 && inliers < o.search_below_inliers * n; ++round) {
      if (round == 1) {
        if (!(o.wide_search_factor > 1.0)) break;
        window.search_window_rad = o.search_window_rad * o.wide_search_factor;
        window.search_step_rad = o.search_step_rad * 2.0;
      }
      result.searched = true;
      const Eigen::Vector3d start = SearchWindow(field, points, x0, window);
      double y[3] = {start[0], start[1], start[2]};
      result.iterations += SolveFromStart(field, interpolator, points, x0, prior_w, o, y);
      const int found = CountInliers(field, points, y, o.inlier_distance_m);
      if (found > inliers) {
        std::copy(y, y + 3, x);
        inliers = found;
      }
    }
  }

  // Score, Hessian (Eq. (3)) and degeneracy at the solution. At a wall the unsigned
  // field has its minimum, where its gradient vanishes, so the Gauss-Newton term of a
  // point uses the direction of the field around it instead: the structure tensor
  // N_i = sum g g^T / trace over the gradients one cell away (+-x, +-y), which is n n^T
  // for a wall of normal n (one point-to-line constraint, Censi 2008 Eq. (2)), and 0 in
  // open space. H = sum_i w_i A_i^T N_i A_i, A_i = [I, dR/dtheta p].
  const SE2 T(x[0], x[1], x[2]);
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  const double scale2 = o.loss_scale_m * o.loss_scale_m;
  const double res = field.resolution_m();
  const Eigen::Vector2d steps[4] = {{res, 0.0}, {-res, 0.0}, {0.0, res}, {0.0, -res}};
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double weight_sum = 0.0, inlier_sum = 0.0;
  int inliers = 0;
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d rp(c * p.x() - s * p.y(), s * p.x() + c * p.y());
    const Eigen::Vector2d q = rp + T.translation();
    const double r = field.Evaluate(q);
    if (std::abs(r) <= o.inlier_distance_m) {
      ++inliers;
      inlier_sum += std::abs(r);
    }
    Eigen::Matrix2d N = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector2d& step : steps) {
      Eigen::Vector2d g;
      field.Evaluate(q + step, &g);
      N += g * g.transpose();
    }
    if (N.trace() < 1e-6) continue;  // open space: no constraint
    N /= N.trace();
    const double w = 1.0 / (1.0 + r * r / scale2);  // CauchyLoss rho'(r^2)
    Eigen::Matrix<double, 2, 3> A;
    A << 1.0, 0.0, -rp.y(), 0.0, 1.0, rp.x();
    H += w * A.transpose() * N * A;
    weight_sum += w;
  }
  result.inlier_fraction = static_cast<double>(inliers) / n;
  result.mean_distance_m = inliers > 0 ? inlier_sum / inliers : 0.0;
  // Schur complement of the heading: the translational information (per unit weight).
  Eigen::Matrix2d S = H.topLeftCorner<2, 2>();
  if (H(2, 2) > 1e-12) S -= H.topRightCorner<2, 1>() * H.bottomLeftCorner<1, 2>() / H(2, 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(S);
  result.constraint = weight_sum > 1e-12 ? std::max(0.0, eig.eigenvalues()(0)) / weight_sum : 0.0;
  result.weak_direction = eig.eigenvectors().col(0).normalized();
  Eigen::Matrix3d info = H;
  for (int i = 0; i < 3; ++i) info(i, i) += prior_w[i] * prior_w[i];
  result.covariance = (info / (o.point_sigma_m * o.point_sigma_m)).inverse();

  const double jump_t = std::hypot(x[0] - x0[0], x[1] - x0[1]);
  const double jump_r = std::abs(WrapAngle(x[2] - x0[2]));
  const bool jumped = jump_t > o.max_jump_m || jump_r > o.max_jump_rad;
  if (!std::isfinite(jump_t) || !std::isfinite(jump_r) ||
      (jumped && result.inlier_fraction < o.confident_inlier_fraction)) {
    result.status = ScanToMapStatus::kDiverged;
    return result;
  }
  if (result.inlier_fraction < o.min_inlier_fraction) {
    result.status = ScanToMapStatus::kLowScore;
    return result;
  }
  result.T_map_laser = SE2(x[0], x[1], WrapAngle(x[2]));
  result.status = result.constraint < o.min_constraint ? ScanToMapStatus::kDegenerate
                                                       : ScanToMapStatus::kAccepted;
  return result;
}

}  // namespace strnav::estimation
