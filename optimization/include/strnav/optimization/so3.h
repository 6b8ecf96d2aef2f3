// SO(3): rotations of space. Conventions: see so2.h.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace strnav::opt {

/// A 3D rotation, stored as a unit quaternion (Eigen, Hamilton convention, p -> q p q*).
/// Tangent: the rotation vector phi = theta * axis (rad), theta = |phi|.
class SO3 {
 public:
  /// The identity rotation.
  SO3() = default;

  /// From a quaternion of any length: it is normalized (falling back to Eigen's
  /// overflow-safe stableNorm when the squared norm overflows). The zero quaternion
  /// gives the identity. Cost: ~12 flops + one sqrt.
  explicit SO3(const Eigen::Quaterniond& q);

  /// From a rotation matrix via Eigen's quaternion extraction (Shepperd's method, which
  /// is well conditioned at every angle), then normalized. For a matrix that is not
  /// orthonormal the result is a rotation but not the nearest one. Cost: ~30 flops + sqrt.
  explicit SO3(const Eigen::Matrix3d& R);

  /// The identity rotation.
  static SO3 Identity() { return SO3(); }

  /// Exp(phi) = quaternion (cos(theta/2), sin(theta/2) phi / theta). Sola 2018, App. "SO(3)",
  /// quaternion exponential; sin(theta/2)/theta is evaluated without a 0/0 at theta = 0. Any finite
  /// phi, including |phi| > pi. Cost: one sin/cos pair + one sqrt + ~10 flops.
  static SO3 Exp(const Eigen::Vector3d& phi);

  /// Log: the rotation vector with angle in [0, pi]. Computed from the quaternion (w, v),
  /// after flipping it to w >= 0, as phi = 2 atan2(|v|, w) v / |v|. This one formula is
  /// well conditioned at every angle, which is why it is used instead of the rotation
  /// matrix: there, theta = acos((trace - 1) / 2) loses half the digits near 0 and near pi,
  /// and near pi the axis can no longer be read from the antisymmetric part (it vanishes
  /// like sin theta), so a dedicated branch on the symmetric part would be needed. With the
  /// quaternion, atan2 is accurate everywhere and |v| ~= 1 near pi carries the axis. Near 0
  /// the ratio atan2(n, w) / n is smooth; for |v| < 1e-5 a short Taylor series avoids the
  /// 0/0. At exactly pi, +phi and -phi are the same rotation; the sign of the stored
  /// quaternion decides. Cost: one atan2 + one sqrt + ~10 flops.
  Eigen::Vector3d Log() const;

  /// The inverse rotation (conjugate quaternion). Cost: 3 negations.
  SO3 Inverse() const;

  /// Composition (quaternion product), re-normalized to first order so that long chains
  /// do not drift. Cost: ~28 mul/add + a 10-flop rescale.
  SO3 operator*(const SO3& other) const;

  /// Rotates the point `p`. Cost: ~30 flops (two cross products).
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return Act(p); }
  Eigen::Vector3d Act(const Eigen::Vector3d& p) const;

  /// The 3x3 rotation matrix. Cost: ~30 flops.
  Eigen::Matrix3d Matrix() const;

  /// The adjoint of SO(3) is the rotation matrix itself: R Exp(phi) R^T = Exp(R phi).
  Eigen::Matrix3d Adjoint() const { return Matrix(); }

  /// Hat(phi) = [phi]x, the skew-symmetric matrix with Hat(a) b = a x b.
  static Eigen::Matrix3d Hat(const Eigen::Vector3d& phi);

  /// Vee of the skew-symmetric part of M: ((M21 - M12), (M02 - M20), (M10 - M01)) / 2.
  static Eigen::Vector3d Vee(const Eigen::Matrix3d& M);

  /// Left Jacobian: Exp(phi + d) ~= Exp(Jl(phi) d) Exp(phi).
  /// Jl = I + ((1 - cos theta)/theta^2) [phi]x + ((theta - sin theta)/theta^3) [phi]x^2,
  /// Sola 2018, eq. (145); Barfoot 2017, Sec. 7.1 (SO(3) Jacobian, written with the unit
  /// axis). Evaluated with the unit axis a = phi/theta so that no power of theta can
  /// overflow; the coefficients use Taylor series below their cancellation thresholds.
  /// Cost: one sin/cos pair + ~60 flops.
  static Eigen::Matrix3d Jl(const Eigen::Vector3d& phi);

  /// Right Jacobian: Exp(phi + d) ~= Exp(phi) Exp(Jr(phi) d); Jr(phi) = Jl(-phi).
  /// Sola 2018, eq. (143).
  static Eigen::Matrix3d Jr(const Eigen::Vector3d& phi);

  /// Inverse of Jl: I - [phi]x / 2 + ((1 - (theta/2) cot(theta/2)) / theta^2) [phi]x^2.
  /// Sola 2018, eq. (146). Singular at theta = 2 pi k, k >= 1 (entries grow without bound
  /// there); intended for theta <= pi, the range of Log. Cost: as Jl.
  static Eigen::Matrix3d JlInv(const Eigen::Vector3d& phi);

  /// Inverse of Jr; JrInv(phi) = JlInv(-phi). Sola 2018, eq. (144).
  static Eigen::Matrix3d JrInv(const Eigen::Vector3d& phi);

  /// The unit quaternion (its sign is whatever the construction produced; q and -q are
  /// the same rotation).
  const Eigen::Quaterniond& quaternion() const { return q_; }

  /// Rotation angle in [0, pi]. Cost: as Log().
  double angle() const;

  /// True when every entry of Matrix() differs from `other`'s by at most `tol` (so q and
  /// -q compare equal).
  bool IsApprox(const SO3& other, double tol) const;

 private:
  struct UnitTag {};
  SO3(const Eigen::Quaterniond& unit_q, UnitTag) : q_(unit_q) {}

  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
};

}  // namespace strnav::opt
