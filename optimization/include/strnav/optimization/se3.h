// SE(3): rigid motions of space. Conventions: see so2.h.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strnav/optimization/so3.h"

namespace strnav::opt {

/// A 3D pose (R, t): p -> R p + t, with R stored as an SO3 (unit quaternion).
///
/// Tangent vector xi = (rho; phi), translation part first (Barfoot's ordering): Exp(xi) =
/// (Exp(phi), J(phi) rho) where J is SO3::Jl. As in SE(2), rho is not the translation:
/// t = SO3::Jl(phi) rho.
class SE3 {
 public:
  using Tangent = Eigen::Matrix<double, 6, 1>;
  using Jacobian = Eigen::Matrix<double, 6, 6>;

  /// The identity pose.
  SE3() = default;

  /// Pose from a rotation and a translation.
  SE3(const SO3& rotation, const Eigen::Vector3d& translation);

  /// Pose from a quaternion (normalized as in SO3's constructor) and a translation.
  SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation);

  /// The identity pose.
  static SE3 Identity() { return SE3(); }

  /// From a 4x4 homogeneous matrix (rotation block as in SO3(Matrix3d); last row ignored).
  static SE3 FromMatrix(const Eigen::Matrix4d& T);

  /// Exp(xi) = (Exp(phi), Jl(phi) rho). Barfoot 2017, Sec. 7.1 (SE(3) exponential map);
  /// Sola 2018, App. "SE(3)". Cost: two sin/cos pairs + ~90 flops.
  static SE3 Exp(const Tangent& xi);

  /// Log: phi = Log(R) (angle in [0, pi], see SO3::Log) and rho = JlInv(phi) t.
  /// Cost: atan2 + sin/cos + ~90 flops.
  Tangent Log() const;

  /// The inverse pose (R^T, -R^T t). Cost: ~35 flops.
  SE3 Inverse() const;

  /// Composition (R1 R2, R1 t2 + t1). Cost: ~70 flops.
  SE3 operator*(const SE3& other) const;

  /// Applies the pose to a point: R p + t. Cost: ~33 flops.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return Act(p); }
  Eigen::Vector3d Act(const Eigen::Vector3d& p) const;

  /// The 4x4 homogeneous matrix [R t; 0 0 0 1].
  Eigen::Matrix4d Matrix() const;

  /// Ad = [R, [t]x R; 0, R] for the (rho; phi) ordering, so that
  /// T Exp(xi) T^-1 = Exp(Ad xi). Barfoot 2017, Sec. 7.1 (adjoint of SE(3)).
  Jacobian Adjoint() const;

  /// Hat(xi) = [[phi]x rho; 0 0 0 0].
  static Eigen::Matrix4d Hat(const Tangent& xi);

  /// Vee: (M(0..2, 3); SO3::Vee(M(0..2, 0..2))); Vee(Hat(xi)) = xi.
  static Tangent Vee(const Eigen::Matrix4d& M);

  /// Left Jacobian: Exp(xi + d) ~= Exp(Jl(xi) d) Exp(xi). Jl = [J, Q; 0, J] with
  /// J = SO3::Jl(phi) and Barfoot's block (Barfoot 2017, Sec. 7.1, SE(3) Jacobian;
  /// Barfoot & Furgale, IEEE T-RO 2014):
  ///   Q(rho, phi) = 1/2 P + (theta - sin theta)/theta^3 (F P + P F + F P F)
  ///       + (theta^2 + 2 cos theta - 2)/(2 theta^4) (F F P + P F F - 3 F P F)
  ///       + (2 theta - 3 sin theta + theta cos theta)/(2 theta^5) (F P F F + F F P F),
  /// P = [rho]x, F = [phi]x, theta = |phi|. Cost: one sin/cos pair + ~500 flops.
  static Jacobian Jl(const Tangent& xi);

  /// Right Jacobian: Exp(xi + d) ~= Exp(xi) Exp(Jr(xi) d); Jr(xi) = Jl(-xi).
  static Jacobian Jr(const Tangent& xi);

  /// Inverse of Jl by its block-triangular structure: [J^-1, -J^-1 Q J^-1; 0, J^-1]
  /// (J^-1 = SO3::JlInv). Singular where SO3::JlInv is; intended for |phi| <= pi.
  static Jacobian JlInv(const Tangent& xi);

  /// Inverse of Jr; JrInv(xi) = JlInv(-xi).
  static Jacobian JrInv(const Tangent& xi);

  /// The Q(rho, phi) block of Jl alone (top-right 3x3), for code that assembles its own
  /// Jacobians.
  static Eigen::Matrix3d QLeft(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi);

  const SO3& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }

  /// True when every entry of Matrix() differs from `other`'s by at most `tol`.
  bool IsApprox(const SE3& other, double tol) const;

 private:
  SO3 rotation_;
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
};

}  // namespace strnav::opt
