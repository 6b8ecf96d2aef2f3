// Ceres manifolds for SE(2) and SE(3) (see lie_manifolds.h for the conventions).
#include "strnav/optimization/lie_manifolds.h"

#include <cmath>

#include <Eigen/Core>

namespace strnav::opt {
namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;

using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMajor7x6d = Eigen::Matrix<double, 7, 6, Eigen::RowMajor>;
using RowMajor6x7d = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

}  // namespace

// ---------------------------------------------------------------------------------------
// SE2Manifold
// ---------------------------------------------------------------------------------------

bool SE2Manifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const SE2 X = SE2ParametersToPose(x);
  const SE2::Tangent d(delta[0], delta[1], delta[2]);
  // The rotation of X * Exp(d) has angle theta_x + delta_theta exactly: keep it unwrapped.
  const Eigen::Vector2d t = X.rotation() * SE2::Exp(d).translation() + X.translation();
  x_plus_delta[0] = t.x();
  x_plus_delta[1] = t.y();
  x_plus_delta[2] = x[2] + delta[2];
  return true;
}

bool SE2Manifold::PlusJacobian(const double* x, double* jacobian) const {
  // t(d) = t_x + R V(d_theta) d_rho, theta(d) = theta_x + d_theta; V(0) = I and d_rho = 0
  // at d = 0, so dt/d(rho) = R, dt/d(theta) = 0, d(theta)/d(theta) = 1.
  const double c = std::cos(x[2]);
  const double s = std::sin(x[2]);
  Eigen::Map<RowMajor3d> J(jacobian);
  J << c, -s, 0.0,  //
      s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return true;
}

bool SE2Manifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  // Log(X^-1 Y) with the heading difference taken from the parameters directly: it is
  // exact (no cos/sin round trip) and wrapped to (-pi, pi] as SE2::Log does.
  double d_theta = std::remainder(y[2] - x[2], 2.0 * kPi);  // in [-pi, pi]
  if (d_theta <= -kPi) d_theta = kPi;
  const SO2 R_x(x[2]);
  const Eigen::Vector2d t_rel = R_x.Inverse() * Eigen::Vector2d(y[0] - x[0], y[1] - x[1]);
  const SE2::Tangent xi = SE2(SO2(d_theta), t_rel).Log();
  y_minus_x[0] = xi.x();
  y_minus_x[1] = xi.y();
  y_minus_x[2] = d_theta;
  return true;
}

bool SE2Manifold::MinusJacobian(const double* x, double* jacobian) const {
  // rho = V(d_theta)^-1 R^T (t_y - t_x) with V^-1 = I at y = x; d_theta = theta_y - theta_x.
  const double c = std::cos(x[2]);
  const double s = std::sin(x[2]);
  Eigen::Map<RowMajor3d> J(jacobian);
  J << c, s, 0.0,  //
      -s, c, 0.0,  //
      0.0, 0.0, 1.0;
  return true;
}

// ---------------------------------------------------------------------------------------
// SE3Manifold
// ---------------------------------------------------------------------------------------

bool SE3Manifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  const SE3 X = SE3ParametersToPose(x);
  const SE3::Tangent d = Eigen::Map<const SE3::Tangent>(delta);
  SE3PoseToParameters(X * SE3::Exp(d), x_plus_delta);
  return true;
}

bool SE3Manifold::PlusJacobian(const double* x, double* jacobian) const {
  // t(d) = t_x + R Jl(d_phi) d_rho: dt/d(rho) = R, dt/d(phi) = 0 at d = 0.
  // q(d) = q_x (x) Exp(d_phi) ~= q_x (x) (d_phi / 2, 1), and for p = (p_v, 0):
  // (q (x) p)_v = w p_v + v x p_v, (q (x) p)_w = -v . p_v.
  const SE3 X = SE3ParametersToPose(x);
  const Eigen::Quaterniond& q = X.rotation().quaternion();
  Eigen::Map<RowMajor7x6d> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>() = X.rotation().Matrix();
  J.block<3, 3>(3, 3) = 0.5 * (q.w() * Eigen::Matrix3d::Identity() + SO3::Hat(q.vec()));
  J.block<1, 3>(6, 3) = -0.5 * q.vec().transpose();
  return true;
}

bool SE3Manifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const SE3 X = SE3ParametersToPose(x);
  const SE3 Y = SE3ParametersToPose(y);
  Eigen::Map<SE3::Tangent> out(y_minus_x);
  out = (X.Inverse() * Y).Log();
  return true;
}

bool SE3Manifold::MinusJacobian(const double* x, double* jacobian) const {
  // Near y = x: rho ~= R^T (t_y - t_x) (JlInv(0) = I; its derivative multiplies
  // t_rel = 0), phi ~= 2 vec(q_x^* (x) q_y) with
  // d vec(q^* (x) p) / d p = [w I - [v]x, -v] (columns p_x, p_y, p_z, p_w).
  const SE3 X = SE3ParametersToPose(x);
  const Eigen::Quaterniond& q = X.rotation().quaternion();
  Eigen::Map<RowMajor6x7d> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>() = X.rotation().Matrix().transpose();
  J.block<3, 3>(3, 3) = 2.0 * (q.w() * Eigen::Matrix3d::Identity() - SO3::Hat(q.vec()));
  J.block<3, 1>(3, 6) = -2.0 * q.vec();
  return true;
}

}  // namespace strnav::opt
