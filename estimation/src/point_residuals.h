// What icp3d.cc's registration and lio.cc's odometry share (internal header; includes
// Ceres, so only for the .cc files that already do):
//  - MakeRobustLoss: RobustLoss -> ceres::LossFunction;
//  - FitNeighbourPlane: the plane of a point's k nearest neighbours (mean, covariance,
//    eigenvectors), with the LIO's optional width and thickness checks;
//  - ChunkCost: the residuals of up to kChunk source points against their current
//    correspondences as one Ceres residual block on an SE3Manifold pose.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "strnav/estimation/icp3d.h"

namespace strnav::estimation::detail {

/// The per-point loops (normals, associations, plane fits) take this many points at a
/// time: ParallelFor starts a second thread only from twice as many points.
constexpr size_t kPointGrain = 256;

/// nullptr for RobustLoss::kNone; scale is the loss's a (Ceres' HuberLoss / CauchyLoss).
inline std::unique_ptr<ceres::LossFunction> MakeRobustLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kHuber:
      return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::kCauchy:
      return std::make_unique<ceres::CauchyLoss>(scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// ---- the plane of k neighbours -------------------------------------------------------

/// Checks of FitNeighbourPlane beyond "a surface at all" (0: not checked).
struct PlaneChecks {
  /// RMS spread along the plane's second axis at least this: points along one line (a
  /// ring's arc on the ground, the usual case for a sparse spinning LiDAR) fix no plane,
  /// their smallest eigenvector is noise.
  double min_width_m = 0.0;
  /// Every neighbour within this distance of the plane.
  double max_thickness_m = 0.0;
};

struct NeighbourPlane {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      ///< unit, the smallest eigenvector
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< (1/k) sum (p - mean)(p - mean)^T
};

/// The plane through the neighbours (least squares: their mean and the eigenvector of
/// the smallest eigenvalue of their covariance). False when there is none: fewer than 3
/// points, coincident points (trace of the covariance <= 1e-12), a non-finite normal, or
/// a failed check.
inline bool FitNeighbourPlane(const std::vector<Eigen::Vector3d>& neighbours,
                              const PlaneChecks& checks, NeighbourPlane* plane) {
  if (neighbours.size() < 3) return false;
  const double k = static_cast<double>(neighbours.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : neighbours) mean += p;
  mean /= k;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : neighbours) cov += (p - mean) * (p - mean).transpose();
  cov /= k;
  if (!(cov.trace() > 1e-12)) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  if (eig.eigenvalues()(1) < checks.min_width_m * checks.min_width_m) return false;
  const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
  if (!normal.allFinite()) return false;
  if (checks.max_thickness_m > 0.0) {
    for (const Eigen::Vector3d& p : neighbours) {
      if (std::abs(normal.dot(p - mean)) > checks.max_thickness_m) return false;
    }
  }
  plane->mean = mean;
  plane->normal = normal;
  plane->covariance = cov;
  return true;
}

// ---- chunked point residuals ---------------------------------------------------------

/// T p and its derivative with respect to the ambient parameters x = [t, qx, qy, qz, qw]
/// of SE3Manifold, for a unit quaternion q = (v, w): R p = p + 2 w (v x p) + 2 v x (v x p),
/// so d(Rp)/dw = 2 (v x p) and d(Rp)/dv = -2 w [p]x + 2 (v p^T + (v.p) I - 2 p v^T).
/// (Ceres multiplies by SE3Manifold::PlusJacobian, whose columns are tangent to the unit
/// sphere, so the radial part of this derivative plays no role.)
inline void TransformWithJacobian(const double* x, const Eigen::Vector3d& p, Eigen::Vector3d* tp,
                                  Eigen::Matrix<double, 3, 7>* J) {
  const Eigen::Vector3d v(x[3], x[4], x[5]);
  const double w = x[6];
  const Eigen::Vector3d vxp = v.cross(p);
  *tp = p + 2.0 * w * vxp + 2.0 * v.cross(vxp) + Eigen::Vector3d(x[0], x[1], x[2]);
  if (J == nullptr) return;
  Eigen::Matrix3d px;
  px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  J->leftCols<3>().setIdentity();
  J->block<3, 3>(0, 3) =
      -2.0 * w * px +
      2.0 * (v * p.transpose() + v.dot(p) * Eigen::Matrix3d::Identity() - 2.0 * p * v.transpose());
  J->col(6) = 2.0 * vxp;
}

/// The current correspondence of one source point, updated in place between Ceres solves
/// (the problem and its residual blocks are built once).
struct PointMatch {
  bool active = false;  ///< false: residual 0 (no correspondence)
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  /// e = A (T p - q) uses the first K rows of A: a (weighted) target normal n^T for
  /// point-to-plane (K = 1), or GICP's W (K = 3).
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
};

/// The residuals of up to kChunk consecutive source points in one Ceres block: each
/// point's e = A (T p - q) passed through the robust loss rho exactly, as
/// f = sqrt(rho(s) / s) e with s = |e|^2, so that |f|^2 = rho(s) and Ceres (without a
/// loss of its own on the block) minimizes sum_i rho(|e_i|^2), the same objective as one
/// robustified block per point. The Jacobian is the exact one of f:
///   df = g J_e + e g'(s) 2 e^T J_e,  g(s) = sqrt(rho(s) / s),
///   g'(s) = (rho'(s) s - rho(s)) / (2 s^2 g(s)).
/// One block per point cost a virtual call, a loss call and a Jacobian block of
/// bookkeeping per point and per Levenberg-Marquardt iteration, plus Ceres's per-solve
/// preprocessing of every block; the chunks take that down by kChunk.
constexpr int kChunk = 64;

template <int K>
class ChunkCost final : public ceres::CostFunction {
 public:
  ChunkCost(const Eigen::Vector3d* points, const PointMatch* matches, int count,
            const ceres::LossFunction* loss)
      : p_(points), m_(matches), count_(count), loss_(loss) {
    set_num_residuals(K * count);
    mutable_parameter_block_sizes()->push_back(7);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    Eigen::Vector3d tp;
    Eigen::Matrix<double, 3, 7> J;
    for (int i = 0; i < count_; ++i) {
      Eigen::Map<Eigen::Matrix<double, K, 1>> res(residuals + K * i);
      Eigen::Map<Eigen::Matrix<double, K, 7, Eigen::RowMajor>> jac(want_j ? jacobians[0] + 7 * K * i
                                                                          : nullptr);
      const PointMatch& m = m_[i];
      if (!m.active) {
        res.setZero();
        if (want_j) jac.setZero();
        continue;
      }
      TransformWithJacobian(parameters[0], p_[i], &tp, want_j ? &J : nullptr);
      const auto A = m.A.template topRows<K>();
      const Eigen::Matrix<double, K, 1> e = A * (tp - m.q);
      const double s = e.squaredNorm();
      // Where rho'(s) = 1 (to 1e-6) the loss is the identity to first order: g = 1 and
      // g' s -> 0 (Huber within its scale exactly). Evaluating g there would lose rho(s)
      // to rounding (Cauchy's log(1 + s / a^2) is 0 for s / a^2 < 1e-16) and divide by it.
      double g = 1.0, dg = 0.0;
      if (loss_ != nullptr && s > 0.0) {
        double rho[3];
        loss_->Evaluate(s, rho);
        if (std::abs(rho[1] - 1.0) > 1e-6) {
          g = std::sqrt(rho[0] / s);
          dg = (rho[1] * s - rho[0]) / (2.0 * s * s * g);
        }
      }
      res = g * e;
      if (want_j) {
        const Eigen::Matrix<double, K, 7> Je = A * J;
        jac = g * Je + (2.0 * dg) * e * (e.transpose() * Je);
      }
    }
    return true;
  }

 private:
  const Eigen::Vector3d* p_;
  const PointMatch* m_;
  int count_;
  const ceres::LossFunction* loss_;
};

/// Adds the ChunkCost<K> blocks of points[0..n) (matches[0..n)) on the 7-parameter pose
/// block x to the problem. With `owned`, it keeps them (for a problem built with
/// cost_function_ownership = DO_NOT_TAKE_OWNERSHIP); without, the problem takes them. The
/// loss must outlive the problem.
template <int K>
void AddChunkedResiduals(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<PointMatch>& matches, const ceres::LossFunction* loss,
                         double* x, ceres::Problem* problem,
                         std::vector<std::unique_ptr<ceres::CostFunction>>* owned = nullptr) {
  const size_t n = std::min(points.size(), matches.size());
  for (size_t b = 0; b < n; b += kChunk) {
    const int count = static_cast<int>(std::min<size_t>(kChunk, n - b));
    auto cost = std::make_unique<ChunkCost<K>>(&points[b], &matches[b], count, loss);
    problem->AddResidualBlock(cost.get(), nullptr, x);
    if (owned != nullptr) {
      owned->push_back(std::move(cost));
    } else {
      cost.release();
    }
  }
}

}  // namespace strnav::estimation::detail
