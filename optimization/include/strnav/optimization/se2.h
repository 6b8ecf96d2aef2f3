// SE(2): rigid motions of the plane. Conventions: see so2.h.
#pragma once

#include <Eigen/Core>

#include "strnav/optimization/so2.h"

namespace strnav::opt {

/// A planar pose (R, t): p -> R p + t.
///
/// Tangent vector xi = (rho_x, rho_y, theta), translation part first. For a pose error
/// xi = Log(T_ref^-1 * T) this is [e_x, e_y, e_psi] as used by the A-GMPC controller.
/// Note that rho is not the translation of T_ref^-1 * T: t = V(theta) rho with
/// V(theta) = (sin theta / theta) I + ((1 - cos theta) / theta) [0 -1; 1 0]
/// (Sola 2018, App. "SE(2)"; V is the upper-left 2x2 block of Jl).
class SE2 {
 public:
  using Tangent = Eigen::Vector3d;
  using Jacobian = Eigen::Matrix3d;

  /// The identity pose.
  SE2() = default;

  /// Pose at (x, y) with heading `theta` (rad, any finite value). Cost: one sin/cos pair.
  SE2(double x, double y, double theta);

  /// Pose from a rotation and a translation.
  SE2(const SO2& rotation, const Eigen::Vector2d& translation);

  /// The identity pose.
  static SE2 Identity() { return SE2(); }

  /// From a 3x3 homogeneous matrix; the rotation block is projected as in
  /// SO2::FromMatrix, the last row is ignored.
  static SE2 FromMatrix(const Eigen::Matrix3d& T);

  /// Exp(xi) = (Exp(theta), V(theta) rho). Sola 2018, App. "SE(2)", exponential map;
  /// E. Eade, "Lie groups for 2D and 3D transformations", Sec. "SE(2)", exponential map.
  /// Cost: ~2 sin/cos pairs + 10 flops.
  static SE2 Exp(const Tangent& xi);

  /// Log: theta in (-pi, pi] and rho = V(theta)^-1 t with
  /// V^-1 = (theta/2) cot(theta/2) I - (theta/2) [0 -1; 1 0]. Cost: atan2 + sin/cos + 10 flops.
  Tangent Log() const;

  /// The inverse pose (R^T, -R^T t). Cost: ~8 flops.
  SE2 Inverse() const;

  /// Composition (R1 R2, R1 t2 + t1). Cost: ~20 flops.
  SE2 operator*(const SE2& other) const;

  /// Applies the pose to a point: R p + t. Cost: 6 flops.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return Act(p); }
  Eigen::Vector2d Act(const Eigen::Vector2d& p) const;

  /// The 3x3 homogeneous matrix [R t; 0 0 1].
  Eigen::Matrix3d Matrix() const;

  /// Ad = [R, (t_y, -t_x)^T; 0 0 1], so that T Exp(xi) T^-1 = Exp(Ad xi). Sola 2018,
  /// App. "SE(2)", Adjoint.
  Jacobian Adjoint() const;

  /// Hat(xi) = [0 -theta rho_x; theta 0 rho_y; 0 0 0].
  static Eigen::Matrix3d Hat(const Tangent& xi);

  /// Vee: (M(0,2), M(1,2), (M(1,0) - M(0,1)) / 2); Vee(Hat(xi)) = xi.
  static Tangent Vee(const Eigen::Matrix3d& M);

  /// Left Jacobian: Exp(xi + d) ~= Exp(Jl(xi) d) Exp(xi).
  /// Jl = [V(theta), w; 0 0 1], w = [c1 c2; -c2 c1] rho, c1 = (theta - sin theta)/theta^2,
  /// c2 = (1 - cos theta)/theta^2. Sola 2018, eq. (164). Cost: ~2 sin/cos pairs + 15 flops.
  static Jacobian Jl(const Tangent& xi);

  /// Right Jacobian: Exp(xi + d) ~= Exp(xi) Exp(Jr(xi) d); Jr(xi) = Jl(-xi).
  /// Sola 2018, eq. (163).
  static Jacobian Jr(const Tangent& xi);

  /// Inverse of Jl: [V^-1, -V^-1 w; 0 0 1] (block-triangular inverse). Singular at
  /// |theta| = 2 pi k, k >= 1 (entries grow without bound there); intended for
  /// |theta| <= pi, the range of Log.
  static Jacobian JlInv(const Tangent& xi);

  /// Inverse of Jr; JrInv(xi) = JlInv(-xi).
  static Jacobian JrInv(const Tangent& xi);

  const SO2& rotation() const { return rotation_; }
  const Eigen::Vector2d& translation() const { return translation_; }
  double x() const { return translation_.x(); }
  double y() const { return translation_.y(); }
  /// Heading in (-pi, pi]. Cost: one atan2.
  double angle() const { return rotation_.angle(); }

  /// True when every entry of Matrix() differs from `other`'s by at most `tol`.
  bool IsApprox(const SE2& other, double tol) const;

 private:
  SO2 rotation_;
  Eigen::Vector2d translation_ = Eigen::Vector2d::Zero();
};

}  // namespace strnav::opt
