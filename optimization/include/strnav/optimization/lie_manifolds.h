// Ceres manifolds for SE(2) and SE(3) poses, with the right-perturbation convention of
// the strnav Lie groups (se2.h, se3.h):
//
//   Plus(x, delta) = x * Exp(delta),   Minus(y, x) = Log(x^-1 * y).
//
// delta is therefore expressed in the body frame of x, in the tangent ordering of the
// groups (translation part first). Jacobians are analytic and row-major, as Ceres wants.
// Use: problem.SetManifold(pose, new SE2Manifold) (the Problem takes ownership by default).
// This is the only strnav::opt header that includes Ceres.
#pragma once

#include <ceres/manifold.h>

#include "strnav/optimization/se2.h"
#include "strnav/optimization/se3.h"

namespace strnav::opt {

/// SE(2) with ambient parameters [x, y, theta] (3) and tangent (rho_x, rho_y, theta) (3).
///
/// theta in the parameter block is not wrapped: Plus returns theta_x + delta_theta, so the
/// heading stays continuous across +-pi during a solve (wrap it yourself when reading the
/// result, e.g. with SE2ParametersToPose(...).angle()). Minus wraps the heading difference
/// into (-pi, pi], so Plus(x, Minus(y, x)) reproduces y's heading up to a multiple of 2 pi
/// (exactly when |theta_y - theta_x| < pi).
class SE2Manifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 3; }
  int TangentSize() const override { return 3; }

  /// x * Exp(delta). Cost: ~3 sin/cos pairs + 30 flops.
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;

  /// d Plus / d delta at delta = 0: [R(theta), 0; 0 0 1] (3x3, row-major).
  bool PlusJacobian(const double* x, double* jacobian) const override;

  /// Log(x^-1 * y), heading difference wrapped to (-pi, pi]. Cost: ~3 sin/cos pairs.
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;

  /// d Minus(y, x) / d y at y = x: [R(theta)^T, 0; 0 0 1] (3x3, row-major).
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// SE(3) with ambient parameters [tx, ty, tz, qx, qy, qz, qw] (7: translation, then the
/// Eigen quaternion coefficients in Eigen's memory order x, y, z, w) and tangent
/// (rho; phi) (6).
///
/// The quaternion in x is normalized before use (so a slightly drifted block is
/// tolerated) and Plus writes a unit quaternion q_x * Exp(phi); its sign follows q_x (no
/// sign flip is ever applied, so the block stays continuous). Minus(y, x) uses the
/// rotation of q_x^-1 q_y with angle in [0, pi], so Plus(x, Minus(y, x)) reproduces y
/// exactly when q_x . q_y >= 0, and -q_y (the same rotation) otherwise.
class SE3Manifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 7; }
  int TangentSize() const override { return 6; }

  /// x * Exp(delta). Cost: ~2 sin/cos pairs + ~200 flops.
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;

  /// d Plus / d delta at delta = 0 (7x6, row-major): rows t: [R, 0]; rows q (x, y, z):
  /// [0, (w I + [v]x) / 2]; row q (w): [0, -v^T / 2], with (v, w) the unit quaternion of x.
  bool PlusJacobian(const double* x, double* jacobian) const override;

  /// Log(x^-1 * y). Cost: ~2 sin/cos pairs + ~200 flops.
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;

  /// d Minus(y, x) / d y at y = x (6x7, row-major): rows rho: [R^T, 0]; rows phi:
  /// [0, 2 (w I - [v]x), -2 v]. These rows are orthogonal to q, so the derivative of the
  /// normalization of q_y adds nothing.
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// The pose stored in an SE2Manifold parameter block [x, y, theta].
inline SE2 SE2ParametersToPose(const double* x) { return SE2(x[0], x[1], x[2]); }

/// Writes `pose` as [x, y, theta] with theta in (-pi, pi].
inline void SE2PoseToParameters(const SE2& pose, double* x) {
  x[0] = pose.x();
  x[1] = pose.y();
  x[2] = pose.angle();
}

/// The pose stored in an SE3Manifold parameter block [tx, ty, tz, qx, qy, qz, qw]
/// (quaternion normalized).
inline SE3 SE3ParametersToPose(const double* x) {
  return SE3(Eigen::Quaterniond(x[6], x[3], x[4], x[5]), Eigen::Vector3d(x[0], x[1], x[2]));
}

/// Writes `pose` as [tx, ty, tz, qx, qy, qz, qw].
inline void SE3PoseToParameters(const SE3& pose, double* x) {
  const Eigen::Quaterniond& q = pose.rotation().quaternion();
  x[0] = pose.translation().x();
  x[1] = pose.translation().y();
  x[2] = pose.translation().z();
  x[3] = q.x();
  x[4] = q.y();
  x[5] = q.z();
  x[6] = q.w();
}

}  // namespace strnav::opt
