// SO(2): the group of planar rotations.
//
// Conventions shared by the four Lie groups of strnav::opt (so2.h, se2.h, so3.h, se3.h):
//  - A group element is a plain value (copyable, no heap, default = identity).
//  - Tangent vectors are Lie-algebra coordinates at the identity. `Exp` maps a tangent
//    vector to the group, `Log` maps back; `Hat` / `Vee` convert between the vector and
//    its matrix form.
//  - Composition `A * B` is the matrix product A.Matrix() * B.Matrix(); `T * p` applies
//    T to a point. Frames: `T_a_b` is the pose of frame b in frame a, so
//    `T_a_c = T_a_b * T_b_c` and `p_a = T_a_b * p_b`.
//  - `Adjoint()` satisfies T * Exp(xi) * T^-1 = Exp(T.Adjoint() * xi).
//  - Jacobians: Exp(xi + d) ~= Exp(xi) * Exp(Jr(xi) d)   (right Jacobian),
//               Exp(xi + d) ~= Exp(Jl(xi) d) * Exp(xi)   (left Jacobian), Jr(xi) = Jl(-xi).
//    Right perturbations T * Exp(d) are the convention used by the Ceres manifolds.
//  - Every function is total on finite input: no NaN, no exception, no assertion.
//
// References: J. Sola, J. Deray, D. Atchuthan, "A micro Lie theory for state estimation
// in robotics", arXiv:1812.01537 (2018), cited as "Sola 2018"; T. D. Barfoot, "State
// Estimation for Robotics", Cambridge University Press (2017), cited as "Barfoot 2017".
#pragma once

#include <Eigen/Core>

namespace strnav::opt {

/// A planar rotation, stored as the unit complex number (cos(theta), sin(theta)).
/// Tangent: the scalar angle theta (rad). Sola 2018, Sec. "The rotation group SO(2)".
class SO2 {
 public:
  /// The identity rotation.
  SO2() = default;

  /// Rotation by `angle_rad` (any finite value). Cost: one sin/cos pair.
  explicit SO2(double angle_rad);

  /// The identity rotation.
  static SO2 Identity() { return SO2(); }

  /// Exp(theta) = rotation by theta (same as the constructor). Cost: one sin/cos pair.
  static SO2 Exp(double theta);

  /// From a (cos, sin) pair of any length: it is normalized (std::hypot, safe against
  /// overflow). The pair (0, 0) gives the identity. Cost: one hypot, two divisions.
  static SO2 FromCosSin(double cos_theta, double sin_theta);

  /// From a 2x2 matrix: the nearest rotation in the Frobenius norm, i.e. the normalized
  /// pair ((R00 + R11) / 2, (R10 - R01) / 2). Exact for a rotation matrix.
  static SO2 FromMatrix(const Eigen::Matrix2d& R);

  /// Log: the angle in (-pi, pi] (atan2; the value -pi is returned as +pi). Cost: one atan2.
  double Log() const;

  /// Same as Log(): the angle in (-pi, pi].
  double angle() const { return Log(); }
  double cos_angle() const { return cos_; }
  double sin_angle() const { return sin_; }

  /// The inverse (transpose) rotation. Cost: one negation.
  SO2 Inverse() const;

  /// Composition (complex product), re-normalized to first order so that long chains of
  /// products do not drift off the unit circle. Cost: 4 mul + 2 add + a 5-flop rescale.
  SO2 operator*(const SO2& other) const;

  /// Rotates the point `p`. Cost: 4 mul + 2 add.
  Eigen::Vector2d operator*(const Eigen::Vector2d& p) const { return Act(p); }
  Eigen::Vector2d Act(const Eigen::Vector2d& p) const;

  /// The 2x2 rotation matrix [c -s; s c].
  Eigen::Matrix2d Matrix() const;

  /// The adjoint of SO(2) is the scalar 1 (the group is commutative).
  double Adjoint() const { return 1.0; }

  /// Hat(theta) = [0 -theta; theta 0].
  static Eigen::Matrix2d Hat(double theta);

  /// Vee: the angle of the skew-symmetric part, (M(1,0) - M(0,1)) / 2; Vee(Hat(t)) = t.
  static double Vee(const Eigen::Matrix2d& M);

  /// True when every entry of Matrix() differs from `other`'s by at most `tol`.
  bool IsApprox(const SO2& other, double tol) const;

 private:
  SO2(double cos_theta, double sin_theta, int /*unchecked_tag*/)
      : cos_(cos_theta), sin_(sin_theta) {}

  double cos_ = 1.0;
  double sin_ = 0.0;
};

}  // namespace strnav::opt
