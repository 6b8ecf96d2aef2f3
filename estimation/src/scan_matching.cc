#include "strnav/estimation/scan_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <ceres/ceres.h>
#include <Eigen/Eigenvalues>

#include "scan2d_common.h"

namespace strnav::estimation {
namespace {

using opt::SE2;

// Censi 2008, Eq. (2): r = n^T (R(theta) p + t - q), parameters [x, y, theta].
class PointToLineCost final : public ceres::SizedCostFunction<1, 3> {
 public:
  PointToLineCost(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& n)
      : p_(p), q_(q), n_(n) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    const Eigen::Vector2d rp(c * p_.x() - s * p_.y(), s * p_.x() + c * p_.y());
    residuals[0] = n_.dot(rp + Eigen::Vector2d(x[0], x[1]) - q_);
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = n_.x();
      jacobians[0][1] = n_.y();
      jacobians[0][2] = n_.dot(Eigen::Vector2d(-rp.y(), rp.x()));  // n^T dR/dtheta p
    }
    return true;
  }

 private:
  Eigen::Vector2d p_, q_, n_;
};

using internal::ToSE2;
using internal::WrapAngle;
// Weak prior at the odometry increment.
using PriorCost = internal::Se2PriorCost;

}  // namespace

const char* ScanMatchStatusName(ScanMatchStatus s) {
  switch (s) {
    case ScanMatchStatus::kConverged:
      return "converged";
    case ScanMatchStatus::kTooFewCorrespondences:
      return "too_few_correspondences";
    case ScanMatchStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

std::vector<Eigen::Vector2d> ScanToPoints(const CarmenLaserScan& scan, double max_range_m,
                                          double min_range_m) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(scan.ranges_m.size());
  for (size_t k = 0; k < scan.ranges_m.size(); ++k) {
    const double r = scan.ranges_m[k];
    if (!std::isfinite(r) || r >= max_range_m || r < min_range_m) continue;
    const double a = scan.angle_min_rad + static_cast<double>(k) * scan.angle_increment_rad;
    points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return points;
}

ScanReference::ScanReference(std::vector<Eigen::Vector2d> points, double normal_radius_m,
                             double cell_size_m)
    : points_(std::move(points)), cell_size_m_(cell_size_m) {
  const int n = static_cast<int>(points_.size());
  normals_.assign(points_.size(), Eigen::Vector2d::Zero());
  const double r2 = normal_radius_m * normal_radius_m;
  // Normals: PCA of the neighbours in beam order within normal_radius_m (the scan is
  // ordered by angle, so these are its neighbours on the surface).
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d sum2 = Eigen::Matrix2d::Zero();
    int count = 0;
    for (int j = std::max(0, i - 3); j <= std::min(n - 1, i + 3); ++j) {
      if ((points_[j] - points_[i]).squaredNorm() > r2) continue;
      sum += points_[j];
      sum2 += points_[j] * points_[j].transpose();
      ++count;
    }
    if (count < 3) continue;
    const Eigen::Vector2d mean = sum / count;
    const Eigen::Matrix2d cov = sum2 / count - mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    // Line-like only: the spread across the line well below the spread along it.
    if (eig.eigenvalues()(0) > 0.1 * eig.eigenvalues()(1)) continue;
    normals_[i] = eig.eigenvectors().col(0).normalized();
  }
  cells_.reserve(points_.size());
  for (int i = 0; i < n; ++i) {
    if (normals_[i].isZero()) continue;
    const auto ix = static_cast<long long>(std::floor(points_[i].x() / cell_size_m_));
    const auto iy = static_cast<long long>(std::floor(points_[i].y() / cell_size_m_));
    cells_.emplace_back(internal::CellKey(ix, iy), i);
  }
  std::sort(cells_.begin(), cells_.end());
}

int ScanReference::Nearest(const Eigen::Vector2d& p, double max_distance_m) const {
  const auto cx = static_cast<long long>(std::floor(p.x() / cell_size_m_));
  const auto cy = static_cast<long long>(std::floor(p.y() / cell_size_m_));
  double best = max_distance_m * max_distance_m;
  int best_index = -1;
  for (long long dx = -1; dx <= 1; ++dx) {
    for (long long dy = -1; dy <= 1; ++dy) {
      const long long key = internal::CellKey(cx + dx, cy + dy);
      auto it = std::lower_bound(cells_.begin(), cells_.end(),
                                 std::make_pair(key, std::numeric_limits<int>::min()));
      for (; it != cells_.end() && it->first == key; ++it) {
        const double d2 = (points_[it->second] - p).squaredNorm();
        if (d2 <= best) {
          best = d2;
          best_index = it->second;
        }
      }
    }
  }
  return best_index;
}

void ValidateScanMatchOptions(const ScanMatchOptions& o) { ScanMatchOptionsSchema().Validate(o); }

void ValidateScanOdometryOptions(const ScanOdometryOptions& o) {
  ScanOdometryOptionsSchema().Validate(o);
}

ScanMatchResult MatchScans(const ScanReference& reference,
                           const std::vector<Eigen::Vector2d>& current, const SE2& guess,
                           const ScanMatchOptions& o) {
  ValidateScanMatchOptions(o);
  ScanMatchResult result;
  result.T_ref_cur = guess;
  const Eigen::Vector3d x0(guess.x(), guess.y(), guess.angle());
  double x[3] = {x0[0], x0[1], x0[2]};
  const Eigen::Vector3d prior_w(o.point_sigma_m / o.prior_sigma_m,
                                o.point_sigma_m / o.prior_sigma_m,
                                o.point_sigma_m / o.prior_sigma_rad);
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = o.inner_iterations;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = 1;

  std::vector<int> match(current.size(), -1);
  double gate = o.initial_max_distance_m;
  bool converged = false;
  auto associate = [&](double max_distance) {
    const double c = std::cos(x[2]), s = std::sin(x[2]);
    int count = 0;
    for (size_t i = 0; i < current.size(); ++i) {
      const Eigen::Vector2d& p = current[i];
      const Eigen::Vector2d tp(c * p.x() - s * p.y() + x[0], s * p.x() + c * p.y() + x[1]);
      match[i] = reference.Nearest(tp, max_distance);
      if (match[i] >= 0) ++count;
    }
    return count;
  };

  for (int iter = 0; iter < o.outer_iterations; ++iter) {
    result.iterations = iter + 1;
    const int count = associate(gate);
    result.correspondences = count;
    if (count < o.min_correspondences) {
      result.status = ScanMatchStatus::kTooFewCorrespondences;
      result.T_ref_cur = guess;
      return result;
    }
    // One HuberLoss shared by all point residuals; the problem does not own it.
    ceres::HuberLoss huber(o.huber_m);
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    for (size_t i = 0; i < current.size(); ++i) {
      if (match[i] < 0) continue;
      problem.AddResidualBlock(new PointToLineCost(current[i], reference.points()[match[i]],
                                                   reference.normals()[match[i]]),
                               &huber, x);
    }
    problem.AddResidualBlock(new PriorCost(x0, prior_w), nullptr, x);
    const double before[3] = {x[0], x[1], x[2]};
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    const double dt = std::hypot(x[0] - before[0], x[1] - before[1]);
    const double dr = std::abs(x[2] - before[2]);
    const bool at_min_gate = gate <= o.min_max_distance_m + 1e-12;
    gate = std::max(o.min_max_distance_m, gate * o.distance_shrink);
    if (at_min_gate && dt < o.convergence_m && dr < o.convergence_m) {
      converged = true;
      break;
    }
  }
  (void)converged;  // reaching outer_iterations is accepted if the checks below pass

  // Final association at the last gate, for the residual and the correspondence count.
  const int count = associate(o.min_max_distance_m);
  result.correspondences = count;
  const double c = std::cos(x[2]), s = std::sin(x[2]);
  double sum = 0.0;
  for (size_t i = 0; i < current.size(); ++i) {
    if (match[i] < 0) continue;
    const Eigen::Vector2d& p = current[i];
    const Eigen::Vector2d tp(c * p.x() - s * p.y() + x[0], s * p.x() + c * p.y() + x[1]);
    sum += std::abs(reference.normals()[match[i]].dot(tp - reference.points()[match[i]]));
  }
  result.mean_residual_m = count > 0 ? sum / count : 0.0;
  if (count < o.min_correspondences) {
    result.status = ScanMatchStatus::kTooFewCorrespondences;
    return result;
  }
  const double jump_t = std::hypot(x[0] - x0[0], x[1] - x0[1]);
  const double jump_r = std::abs(WrapAngle(x[2] - x0[2]));
  if (!std::isfinite(jump_t) || jump_t > o.max_jump_m || jump_r > o.max_jump_rad ||
      result.mean_residual_m > o.max_mean_residual_m) {
    result.status = ScanMatchStatus::kDiverged;
    return result;
  }
  result.status = ScanMatchStatus::kConverged;
  result.T_ref_cur = SE2(x[0], x[1], x[2]);
  return result;
}

ScanOdometryResult RunScanOdometry(const CarmenLog& log, const ScanOdometryOptions& options) {
  ValidateScanOdometryOptions(options);
  ScanOdometryResult out;
  if (log.scans.empty()) return out;
  const double cell = std::max(options.match.initial_max_distance_m, 1e-3);
  const auto& to_pose = internal::ToStampedPose;
  SE2 T_odom_robot = ToSE2(log.scans[0].odom_pose);  // the estimate, started at odometry
  out.trajectory.push_back(to_pose(log.scans[0].ipc_timestamp_s, T_odom_robot));
  ScanReference keyframe(ScanToPoints(log.scans[0], options.max_range_m),
                         options.match.normal_radius_m, cell);
  SE2 T_rl_kf = ToSE2(log.scans[0].odom_pose).Inverse() * ToSE2(log.scans[0].laser_pose);
  SE2 T_kf_robot;  // the estimated pose of the robot in the keyframe's robot frame
  double residual_sum = 0.0;
  for (size_t k = 1; k < log.scans.size(); ++k) {
    if (options.progress && ((k + 1) % 100 == 0 || k + 1 == log.scans.size()))
      (*options.progress)(k + 1, log.scans.size());
    const CarmenLaserScan& prev = log.scans[k - 1];
    const CarmenLaserScan& cur = log.scans[k];
    // T_robot_laser of the scan, from the two poses the line carries.
    const SE2 T_rl_cur = ToSE2(cur.odom_pose).Inverse() * ToSE2(cur.laser_pose);
    const SE2 odom_increment = ToSE2(prev.odom_pose).Inverse() * ToSE2(cur.odom_pose);
    const SE2 predicted = T_kf_robot * odom_increment;           // keyframe robot -> current robot
    const SE2 guess = T_rl_kf.Inverse() * predicted * T_rl_cur;  // laser to laser
    std::vector<Eigen::Vector2d> points = ScanToPoints(cur, options.max_range_m);
    const ScanMatchResult m = MatchScans(keyframe, points, guess, options.match);
    SE2 T_kf_cur = predicted;
    if (m.accepted()) {
      T_kf_cur = T_rl_kf * m.T_ref_cur * T_rl_cur.Inverse();
      ++out.matched;
      residual_sum += m.mean_residual_m;
    } else {
      ++out.rejected;
    }
    // T_odom_kf * T_kf_cur, with T_odom_kf = T_odom_robot(previous) * T_kf_robot^-1.
    T_odom_robot = T_odom_robot * T_kf_robot.Inverse() * T_kf_cur;
    T_kf_robot = T_kf_cur;
    out.trajectory.push_back(to_pose(cur.ipc_timestamp_s, T_odom_robot));
    const bool new_keyframe = T_kf_cur.translation().norm() >= options.keyframe_distance_m ||
                              std::abs(T_kf_cur.angle()) >= options.keyframe_angle_rad ||
                              !m.accepted();
    if (new_keyframe) {
      keyframe = ScanReference(std::move(points), options.match.normal_radius_m, cell);
      T_rl_kf = T_rl_cur;
      T_kf_robot = SE2();
    }
  }
  out.mean_residual_m = out.matched > 0 ? residual_sum / out.matched : 0.0;
  return out;
}

}  // namespace strnav::estimation
