// Tests of SO2, SE2, SO3 and SE3 (strnav/optimization/{so2,se2,so3,se3}.h).
//
// References used here are independent of the implementation: matrix exponentials and
// left Jacobians are summed as power series, exp(Hat(xi)) = sum Hat^n / n! and
// Jl(xi) = sum ad_xi^n / (n+1)!, in long double; inverse Jacobians are the long double
// inverses of those; Jacobians are also checked against central differences of their
// defining relations Exp(xi + d) ~= Exp(xi) Exp(Jr d) ~= Exp(Jl d) Exp(xi).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "strnav/optimization/se2.h"
#include "strnav/optimization/se3.h"
#include "strnav/optimization/so2.h"
#include "strnav/optimization/so3.h"

namespace strnav::opt {
namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;
constexpr unsigned kSeed = 7;
constexpr int kTrials = 300;
constexpr double kNumericJacobianTol = 1e-6;
constexpr double kEdgeTol = 1e-14;  // edge-angle accuracy against long double references
constexpr double kRelTol = 1e-14;   // relative accuracy of small quantities at edge angles

using LD = long double;
template <int N>
using MatLD = Eigen::Matrix<LD, N, N>;

// ----------------------------------------------------------------------------------------
// Helpers
// ----------------------------------------------------------------------------------------

template <typename A, typename B>
double MaxAbsDiff(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  return static_cast<double>((a.template cast<LD>() - b.template cast<LD>()).cwiseAbs().maxCoeff());
}

class RandomLie {
 public:
  explicit RandomLie(unsigned seed) : rng_(seed) {}

  double Uniform(double lo, double hi) {
    std::uniform_real_distribution<double> dist(lo, hi);
    return dist(rng_);
  }
  Eigen::Vector3d UnitVector() {
    std::normal_distribution<double> normal(0.0, 1.0);
    for (;;) {
      const Eigen::Vector3d v(normal(rng_), normal(rng_), normal(rng_));
      if (v.norm() > 1e-3) return v.normalized();
    }
  }
  Eigen::Vector3d Vector3(double half_range) {
    return Eigen::Vector3d(Uniform(-half_range, half_range), Uniform(-half_range, half_range),
                           Uniform(-half_range, half_range));
  }
  Eigen::Vector3d RotationVector(double min_angle, double max_angle) {
    return Uniform(min_angle, max_angle) * UnitVector();
  }
  // Uniform on SO(3), quaternions of both signs.
  SO3 AnySO3() {
    std::normal_distribution<double> normal(0.0, 1.0);
    return SO3(Eigen::Quaterniond(normal(rng_), normal(rng_), normal(rng_), normal(rng_)));
  }
  SE2 AnySE2() { return SE2(Uniform(-5, 5), Uniform(-5, 5), Uniform(-kPi, kPi)); }
  SE3 AnySE3() { return SE3(AnySO3(), Vector3(5.0)); }
  SE2::Tangent SE2Tangent(double max_abs_theta) {
    return SE2::Tangent(Uniform(-3, 3), Uniform(-3, 3), Uniform(-max_abs_theta, max_abs_theta));
  }
  SE3::Tangent SE3Tangent(double max_angle) {
    SE3::Tangent xi;
    xi << Vector3(3.0), RotationVector(0.0, max_angle);
    return xi;
  }

 private:
  std::mt19937 rng_;
};

// Central differences of the defining relations of Jr and Jl.
template <typename Group, typename Tangent>
Eigen::Matrix<double, Tangent::RowsAtCompileTime, Tangent::RowsAtCompileTime> NumericJr(
    const Tangent& xi) {
  constexpr int n = Tangent::RowsAtCompileTime;
  constexpr double h = 1e-5;
  const Group x_inv = Group::Exp(xi).Inverse();
  Eigen::Matrix<double, n, n> J;
  for (int j = 0; j < n; ++j) {
    Tangent d = Tangent::Zero();
    d(j) = h;
    const Tangent plus = (x_inv * Group::Exp(Tangent(xi + d))).Log();
    const Tangent minus = (x_inv * Group::Exp(Tangent(xi - d))).Log();
    J.col(j) = (plus - minus) / (2.0 * h);
  }
  return J;
}

template <typename Group, typename Tangent>
Eigen::Matrix<double, Tangent::RowsAtCompileTime, Tangent::RowsAtCompileTime> NumericJl(
    const Tangent& xi) {
  constexpr int n = Tangent::RowsAtCompileTime;
  constexpr double h = 1e-5;
  const Group x_inv = Group::Exp(xi).Inverse();
  Eigen::Matrix<double, n, n> J;
  for (int j = 0; j < n; ++j) {
    Tangent d = Tangent::Zero();
    d(j) = h;
    const Tangent plus = (Group::Exp(Tangent(xi + d)) * x_inv).Log();
    const Tangent minus = (Group::Exp(Tangent(xi - d)) * x_inv).Log();
    J.col(j) = (plus - minus) / (2.0 * h);
  }
  return J;
}

// exp(M) = sum_n M^n / n!, in long double.
template <int N>
MatLD<N> ExpSeries(const MatLD<N>& M) {
  MatLD<N> sum = MatLD<N>::Identity();
  MatLD<N> term = MatLD<N>::Identity();
  for (int n = 1; n < 90; ++n) {
    term = (term * M) / static_cast<LD>(n);
    sum += term;
  }
  return sum;
}

// Jl = sum_n ad^n / (n+1)!, in long double (Barfoot 2017; Sola 2018).
template <int N>
MatLD<N> LeftJacobianSeries(const MatLD<N>& ad) {
  MatLD<N> sum = MatLD<N>::Identity();
  MatLD<N> term = MatLD<N>::Identity();
  for (int n = 1; n < 90; ++n) {
    term = (term * ad) / static_cast<LD>(n + 1);
    sum += term;
  }
  return sum;
}

MatLD<3> SkewLD(const Eigen::Vector3d& v) {
  MatLD<3> M;
  M << 0, -LD(v.z()), LD(v.y()), LD(v.z()), 0, -LD(v.x()), -LD(v.y()), LD(v.x()), 0;
  return M;
}

MatLD<3> SE2HatLD(const SE2::Tangent& xi) {
  MatLD<3> M;
  M << 0, -LD(xi.z()), LD(xi.x()), LD(xi.z()), 0, LD(xi.y()), 0, 0, 0;
  return M;
}

// ad_xi = [theta [1]x, (rho_y, -rho_x); 0 0 0].
MatLD<3> SE2AdLD(const SE2::Tangent& xi) {
  MatLD<3> M;
  M << 0, -LD(xi.z()), LD(xi.y()), LD(xi.z()), 0, -LD(xi.x()), 0, 0, 0;
  return M;
}

MatLD<4> SE3HatLD(const SE3::Tangent& xi) {
  MatLD<4> M = MatLD<4>::Zero();
  M.topLeftCorner<3, 3>() = SkewLD(xi.tail<3>());
  M.topRightCorner<3, 1>() = xi.head<3>().cast<LD>();
  return M;
}

// ad_xi = [[phi]x, [rho]x; 0, [phi]x].
MatLD<6> SE3AdLD(const SE3::Tangent& xi) {
  MatLD<6> M = MatLD<6>::Zero();
  M.topLeftCorner<3, 3>() = SkewLD(xi.tail<3>());
  M.topRightCorner<3, 3>() = SkewLD(xi.head<3>());
  M.bottomRightCorner<3, 3>() = SkewLD(xi.tail<3>());
  return M;
}

// Angles at and around every branch switch of the implementation (Taylor thresholds at
// 1e-4 for theta and theta/2, 1.5 for theta and theta/2, 1e-5 for sin(theta/2) in
// SO3::Log) plus the interesting ends 0 and pi.
std::vector<double> EdgeAngles() {
  const double e = 1e-13;
  return {0.0,      1e-15,    1e-12,    1e-9,    1e-6,       2e-5 - e,   2e-5 + e, 1e-4 - e,
          1e-4 + e, 2e-4 - e, 2e-4 + e, 1e-3,    0.1,        0.5,        1.0,      1.5 - e,
          1.5 + e,  2.0,      3.0 - e,  3.0 + e, kPi - 1e-6, kPi - 1e-9, kPi};
}

std::vector<Eigen::Vector3d> EdgeAxes() {
  return {Eigen::Vector3d::UnitX(),
          Eigen::Vector3d::UnitY(),
          Eigen::Vector3d::UnitZ(),
          -Eigen::Vector3d::UnitY(),
          Eigen::Vector3d(1, 1, 1).normalized(),
          Eigen::Vector3d(0.3, -0.5, 0.81).normalized()};
}

// ----------------------------------------------------------------------------------------
// SO2
// ----------------------------------------------------------------------------------------

TEST(SO2Test, ExpLogRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const double theta = rnd.Uniform(-kPi, kPi);
    EXPECT_NEAR(SO2::Exp(theta).Log(), theta, 1e-15) << theta;
    const SO2 R(rnd.Uniform(-100, 100));
    EXPECT_TRUE(SO2::Exp(R.Log()).IsApprox(R, 1e-15));
  }
}

TEST(SO2Test, LogIsInHalfOpenRangeAndWraps) {
  EXPECT_EQ(SO2(kPi).Log(), kPi);
  EXPECT_EQ(SO2(-kPi).Log(), kPi);  // -pi is reported as +pi
  EXPECT_EQ(SO2::FromCosSin(-1.0, -0.0).Log(), kPi);
  EXPECT_NEAR(SO2(3.0 * kPi / 2.0).Log(), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(SO2(-3.0 * kPi / 2.0).Log(), kPi / 2.0, 1e-15);
  EXPECT_NEAR(SO2(2.0 * kPi + 0.25).Log(), 0.25, 1e-15);
  EXPECT_NEAR(SO2(0.0).Log(), 0.0, 0.0);
  for (int k = -50; k <= 50; ++k) {
    for (const double offset : {-1e-12, 0.0, 1e-12, 0.5}) {
      const double theta = k * kPi + offset;
      const double log = SO2(theta).Log();
      EXPECT_GT(log, -kPi) << theta;
      EXPECT_LE(log, kPi) << theta;
      EXPECT_TRUE(SO2(log).IsApprox(SO2(theta), 1e-14)) << theta;
    }
  }
}

TEST(SO2Test, GroupOperationsMatchMatrices) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SO2 A(rnd.Uniform(-kPi, kPi));
    const SO2 B(rnd.Uniform(-kPi, kPi));
    const Eigen::Vector2d p(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5));
    EXPECT_LE(MaxAbsDiff((A * B).Matrix(), A.Matrix() * B.Matrix()), 1e-15);
    EXPECT_TRUE((A * A.Inverse()).IsApprox(SO2::Identity(), 1e-15));
    EXPECT_TRUE((A.Inverse() * A).IsApprox(SO2::Identity(), 1e-15));
    EXPECT_LE(MaxAbsDiff(A.Inverse().Matrix(), A.Matrix().transpose()), 0.0);
    EXPECT_LE(MaxAbsDiff(A * p, A.Matrix() * p), 1e-14);
    EXPECT_LE(MaxAbsDiff(A.Act(p), A * p), 0.0);
    EXPECT_NEAR((A * B).Log(), SO2(A.Log() + B.Log()).Log(), 1e-14);
    EXPECT_EQ(A.angle(), A.Log());
    EXPECT_EQ(A.cos_angle(), A.Matrix()(0, 0));
    EXPECT_EQ(A.sin_angle(), A.Matrix()(1, 0));
  }
}

TEST(SO2Test, HatVeeExpAndAdjoint) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const double theta = rnd.Uniform(-kPi, kPi);
    EXPECT_EQ(SO2::Vee(SO2::Hat(theta)), theta);
    const MatLD<2> hat = SO2::Hat(theta).cast<LD>();
    EXPECT_LE(MaxAbsDiff(SO2::Exp(theta).Matrix(), ExpSeries<2>(hat)), 1e-15);
    const SO2 R(rnd.Uniform(-kPi, kPi));
    EXPECT_EQ(R.Adjoint(), 1.0);
    EXPECT_TRUE((R * SO2::Exp(theta) * R.Inverse()).IsApprox(SO2::Exp(R.Adjoint() * theta), 1e-15));
  }
}

TEST(SO2Test, FromCosSinAndFromMatrixNormalize) {
  EXPECT_TRUE(SO2::FromCosSin(0.0, 0.0).IsApprox(SO2::Identity(), 0.0));
  EXPECT_NEAR(SO2::FromCosSin(3.0, 3.0).Log(), kPi / 4.0, 1e-15);
  EXPECT_NEAR(SO2::FromCosSin(1e300, 1e300).Log(), kPi / 4.0, 1e-15);
  EXPECT_NEAR(SO2::FromCosSin(-1e-310, 1e-310).Log(), 3.0 * kPi / 4.0, 1e-15);
  const SO2 R(0.7);
  EXPECT_TRUE(SO2::FromMatrix(R.Matrix()).IsApprox(R, 1e-16));
  EXPECT_TRUE(SO2::FromMatrix(2.5 * R.Matrix()).IsApprox(R, 1e-15));
  const SO2 F = SO2::FromCosSin(0.6, 0.8);
  EXPECT_NEAR(F.cos_angle() * F.cos_angle() + F.sin_angle() * F.sin_angle(), 1.0, 1e-16);
  EXPECT_TRUE(SO2::FromMatrix(Eigen::Matrix2d::Zero()).IsApprox(SO2::Identity(), 0.0));
}

TEST(SO2Test, LongProductsStayOnTheCircle) {
  SO2 R;
  const SO2 step(1e-3 + 1e-9);
  for (int i = 0; i < 1000000; ++i) R = R * step;
  EXPECT_NEAR(R.cos_angle() * R.cos_angle() + R.sin_angle() * R.sin_angle(), 1.0, 1e-15);
  EXPECT_TRUE(R.IsApprox(SO2(1e6 * (1e-3 + 1e-9)), 1e-9));
}

TEST(SO2Test, IsApproxRejectsDifferentRotations) {
  EXPECT_TRUE(SO2(0.3).IsApprox(SO2(0.3 + 1e-10), 1e-9));
  EXPECT_FALSE(SO2(0.3).IsApprox(SO2(0.3 + 1e-6), 1e-9));
  EXPECT_TRUE(SO2(kPi).IsApprox(SO2(-kPi), 1e-15));
}

// ----------------------------------------------------------------------------------------
// SE2
// ----------------------------------------------------------------------------------------

TEST(SE2Test, ExpLogRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE2::Tangent xi = rnd.SE2Tangent(kPi);
    EXPECT_LE(MaxAbsDiff(SE2::Exp(xi).Log(), xi), 1e-13) << xi.transpose();
    const SE2 T = rnd.AnySE2();
    EXPECT_TRUE(SE2::Exp(T.Log()).IsApprox(T, 1e-14));
  }
}

TEST(SE2Test, LogWrapsTheta) {
  const SE2 T(1.0, 2.0, 3.0 * kPi / 2.0);
  const SE2::Tangent xi = T.Log();
  EXPECT_NEAR(xi.z(), -kPi / 2.0, 1e-15);
  EXPECT_NEAR(T.angle(), -kPi / 2.0, 1e-15);
  EXPECT_TRUE(SE2::Exp(xi).IsApprox(T, 1e-15));
  EXPECT_EQ(SE2(1.0, 2.0, -kPi).Log().z(), kPi);
  EXPECT_NEAR(std::abs(SE2(0.0, 0.0, 7.0 * kPi).Log().z()), kPi, 1e-14);
  EXPECT_NEAR(SE2(0.0, 0.0, -5.5 * kPi).Log().z(), kPi / 2.0, 1e-14);
  EXPECT_EQ(T.x(), 1.0);
  EXPECT_EQ(T.y(), 2.0);
}

TEST(SE2Test, GroupOperationsMatchMatrices) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE2 A = rnd.AnySE2();
    const SE2 B = rnd.AnySE2();
    const SE2 C = rnd.AnySE2();
    const Eigen::Vector2d p(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5));
    EXPECT_TRUE((A * A.Inverse()).IsApprox(SE2::Identity(), 1e-14));
    EXPECT_TRUE((A.Inverse() * A).IsApprox(SE2::Identity(), 1e-14));
    EXPECT_LE(MaxAbsDiff((A * B).Matrix(), A.Matrix() * B.Matrix()), 1e-14);
    EXPECT_LE(MaxAbsDiff(A.Inverse().Matrix(), A.Matrix().inverse()), 1e-14);
    EXPECT_TRUE(((A * B) * C).IsApprox(A * (B * C), 1e-13));
    const Eigen::Vector3d p_h = A.Matrix() * Eigen::Vector3d(p.x(), p.y(), 1.0);
    EXPECT_LE(MaxAbsDiff(A * p, p_h.head<2>()), 1e-14);
    EXPECT_LE(MaxAbsDiff(A.Act(p), A * p), 0.0);
    EXPECT_TRUE(SE2::FromMatrix(A.Matrix()).IsApprox(A, 1e-15));
    EXPECT_TRUE(SE2(A.rotation(), A.translation()).IsApprox(A, 0.0));
  }
}

TEST(SE2Test, ExpMatchesMatrixExponential) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE2::Tangent xi = rnd.SE2Tangent(6.0);
    EXPECT_LE(MaxAbsDiff(SE2::Exp(xi).Matrix(), ExpSeries<3>(SE2HatLD(xi))), 1e-14)
        << xi.transpose();
  }
}

TEST(SE2Test, HatVeeRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE2::Tangent xi = rnd.SE2Tangent(kPi);
    EXPECT_LE(MaxAbsDiff(SE2::Vee(SE2::Hat(xi)), xi), 0.0);
    EXPECT_LE(MaxAbsDiff(SE2::Hat(xi), SE2HatLD(xi)), 0.0);
  }
}

TEST(SE2Test, AdjointConjugatesExp) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE2 T = rnd.AnySE2();
    const SE2::Tangent xi = rnd.SE2Tangent(kPi);
    EXPECT_TRUE((T * SE2::Exp(xi) * T.Inverse()).IsApprox(SE2::Exp(T.Adjoint() * xi), 1e-13));
    EXPECT_LE(
        MaxAbsDiff(T.Matrix() * SE2::Hat(xi) * T.Inverse().Matrix(), SE2::Hat(T.Adjoint() * xi)),
        1e-13);
    EXPECT_LE(MaxAbsDiff(T.Inverse().Adjoint(), T.Adjoint().inverse()), 1e-13);
  }
}

TEST(SE2Test, JacobiansMatchNumericDifferentiation) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE2::Tangent xi = rnd.SE2Tangent(6.0);  // also beyond pi: the relations hold for all xi
    EXPECT_LE(MaxAbsDiff(SE2::Jr(xi), NumericJr<SE2>(xi)), kNumericJacobianTol) << xi.transpose();
    EXPECT_LE(MaxAbsDiff(SE2::Jl(xi), NumericJl<SE2>(xi)), kNumericJacobianTol) << xi.transpose();
  }
}

TEST(SE2Test, JacobianIdentities) {
  RandomLie rnd(kSeed);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (int i = 0; i < kTrials; ++i) {
    const SE2::Tangent xi = rnd.SE2Tangent(5.5);
    EXPECT_LE(MaxAbsDiff(SE2::Jl(xi) * SE2::JlInv(xi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SE2::JlInv(xi) * SE2::Jl(xi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SE2::Jr(xi) * SE2::JrInv(xi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SE2::Jr(xi), SE2::Jl(-xi)), 0.0);
    EXPECT_LE(MaxAbsDiff(SE2::JrInv(xi), SE2::JlInv(-xi)), 0.0);
    // Jl(xi) = Ad_{Exp(xi)} Jr(xi).
    EXPECT_LE(MaxAbsDiff(SE2::Jl(xi), SE2::Exp(xi).Adjoint() * SE2::Jr(xi)), 1e-13);
    // Jl(xi) xi = xi.
    EXPECT_LE(MaxAbsDiff(SE2::Jl(xi) * xi, xi), 1e-13);
  }
}

TEST(SE2Test, NumericCheckCanFail) {
  // For a generic xi, Jl and Jr differ by far more than the tolerance, so swapping them
  // (or dropping a term) would be caught by JacobiansMatchNumericDifferentiation.
  const SE2::Tangent xi(1.0, -2.0, 1.2);
  EXPECT_GT(MaxAbsDiff(SE2::Jl(xi), NumericJr<SE2>(xi)), 0.1);
  EXPECT_GT(MaxAbsDiff(SE2::Jr(xi), NumericJl<SE2>(xi)), 0.1);
  EXPECT_GT(MaxAbsDiff(SE2::Jl(xi), Eigen::Matrix3d::Identity()), 0.1);
}

TEST(SE2Test, EdgeAnglesAgainstLongDoubleReferences) {
  for (const double magnitude : EdgeAngles()) {
    for (const double sign : {1.0, -1.0}) {
      const double theta = sign * magnitude;
      const SE2::Tangent xi(0.7, -1.3, theta);
      SCOPED_TRACE(testing::Message() << "theta = " << theta);
      const SE2 T = SE2::Exp(xi);
      EXPECT_TRUE(T.Matrix().allFinite());
      EXPECT_LE(MaxAbsDiff(T.Matrix(), ExpSeries<3>(SE2HatLD(xi))), kEdgeTol);
      const SE2::Tangent log = T.Log();
      EXPECT_TRUE(log.allFinite());
      if (theta > -kPi) {
        EXPECT_LE(MaxAbsDiff(log, xi), kEdgeTol);
        EXPECT_LE(std::abs(log.z() - theta), kRelTol * std::abs(theta));  // relative
      } else {
        EXPECT_EQ(log.z(), kPi);
        EXPECT_LE(MaxAbsDiff(log.head<2>(), -xi.head<2>()), kEdgeTol);  // see V(+-pi)
      }
      EXPECT_TRUE(SE2::Exp(log).IsApprox(T, kEdgeTol));
      const MatLD<3> jl_ref = LeftJacobianSeries<3>(SE2AdLD(xi));
      const MatLD<3> jr_ref = LeftJacobianSeries<3>(SE2AdLD(-xi));
      EXPECT_LE(MaxAbsDiff(SE2::Jl(xi), jl_ref), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SE2::Jr(xi), jr_ref), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SE2::JlInv(xi), MatLD<3>(jl_ref.inverse())), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SE2::JrInv(xi), MatLD<3>(jr_ref.inverse())), kEdgeTol);
    }
  }
}

TEST(SE2Test, FiniteForExtremeInputs) {
  const std::vector<SE2::Tangent> xis = {
      SE2::Tangent(1e300, -1e300, 1e300), SE2::Tangent(1e-310, -1e-310, 1e-310),
      SE2::Tangent(0.0, 0.0, 1e6),        SE2::Tangent(5.0, 5.0, 2.0 * kPi),
      SE2::Tangent(-1e6, 1e6, -1e6),      SE2::Tangent(0.0, 0.0, 0.0)};
  for (const SE2::Tangent& xi : xis) {
    SCOPED_TRACE(testing::Message() << xi.transpose());
    const SE2 T = SE2::Exp(xi);
    EXPECT_TRUE(T.Matrix().allFinite());
    EXPECT_TRUE(T.Log().allFinite());
    EXPECT_TRUE(T.Inverse().Matrix().allFinite());
    EXPECT_TRUE(T.Adjoint().allFinite());
    EXPECT_TRUE(SE2::Jl(xi).allFinite());
    EXPECT_TRUE(SE2::Jr(xi).allFinite());
    if (xi.head<2>().norm() < 1e7) {  // the inverses grow with theta * rho
      EXPECT_TRUE(SE2::JlInv(xi).allFinite());
      EXPECT_TRUE(SE2::JrInv(xi).allFinite());
    }
  }
  EXPECT_TRUE(SE2(1e300, -1e300, 1e300).Log().allFinite());
}

// ----------------------------------------------------------------------------------------
// SO3
// ----------------------------------------------------------------------------------------

TEST(SO3Test, ExpLogRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d phi = rnd.RotationVector(0.0, kPi - 1e-6);
    EXPECT_LE(MaxAbsDiff(SO3::Exp(phi).Log(), phi), 1e-14) << phi.transpose();
    const SO3 R = rnd.AnySO3();
    const Eigen::Vector3d log = R.Log();
    EXPECT_LE(log.norm(), kPi + 1e-15);
    EXPECT_NEAR(R.angle(), log.norm(), 1e-15);
    EXPECT_TRUE(SO3::Exp(log).IsApprox(R, 1e-14));
  }
}

TEST(SO3Test, ExpBeyondPiGivesTheEquivalentShortRotation) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const double theta = 4.0;
  const SO3 R = SO3::Exp(theta * axis);
  EXPECT_LE(MaxAbsDiff(R.Log(), -(2.0 * kPi - theta) * axis), 1e-14);
}

TEST(SO3Test, GroupOperationsMatchMatrices) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SO3 A = rnd.AnySO3();
    const SO3 B = rnd.AnySO3();
    const SO3 C = rnd.AnySO3();
    const Eigen::Vector3d p = rnd.Vector3(5.0);
    const Eigen::Matrix3d R = A.Matrix();
    EXPECT_LE(MaxAbsDiff(R.transpose() * R, Eigen::Matrix3d::Identity()), 4e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 4e-15);
    EXPECT_TRUE((A * A.Inverse()).IsApprox(SO3::Identity(), 1e-15));
    EXPECT_TRUE((A.Inverse() * A).IsApprox(SO3::Identity(), 1e-15));
    // A few ulps: the quaternion product and the matrix product round differently, and
    // by how much depends on the compiler's code (clang's differs from gcc's).
    EXPECT_LE(MaxAbsDiff((A * B).Matrix(), A.Matrix() * B.Matrix()), 4e-15);
    EXPECT_LE(MaxAbsDiff(A.Inverse().Matrix(), R.transpose()), 4e-15);
    EXPECT_TRUE(((A * B) * C).IsApprox(A * (B * C), 4e-15));
    EXPECT_LE(MaxAbsDiff(A * p, R * p), 1e-14);
    EXPECT_LE(MaxAbsDiff(A.Act(p), A * p), 0.0);
    EXPECT_TRUE(SO3(R).IsApprox(A, 1e-15));
    EXPECT_NEAR(A.quaternion().norm(), 1.0, 1e-15);
  }
}

TEST(SO3Test, ExpMatchesMatrixExponential) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d phi = rnd.RotationVector(0.0, 6.0);
    EXPECT_LE(MaxAbsDiff(SO3::Exp(phi).Matrix(), ExpSeries<3>(SkewLD(phi))), 1e-14)
        << phi.transpose();
  }
}

TEST(SO3Test, HatVeeRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d a = rnd.Vector3(3.0);
    const Eigen::Vector3d b = rnd.Vector3(3.0);
    EXPECT_LE(MaxAbsDiff(SO3::Vee(SO3::Hat(a)), a), 0.0);
    EXPECT_LE(MaxAbsDiff(SO3::Hat(a) * b, a.cross(b)), 1e-14);
  }
}

TEST(SO3Test, AdjointConjugatesExp) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SO3 R = rnd.AnySO3();
    const Eigen::Vector3d phi = rnd.RotationVector(0.0, kPi);
    EXPECT_TRUE((R * SO3::Exp(phi) * R.Inverse()).IsApprox(SO3::Exp(R.Adjoint() * phi), 1e-14));
    EXPECT_LE(MaxAbsDiff(R.Adjoint(), R.Matrix()), 0.0);
  }
}

TEST(SO3Test, JacobiansMatchNumericDifferentiation) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d phi = rnd.RotationVector(0.0, 6.0);
    EXPECT_LE(MaxAbsDiff(SO3::Jr(phi), NumericJr<SO3>(phi)), kNumericJacobianTol)
        << phi.transpose();
    EXPECT_LE(MaxAbsDiff(SO3::Jl(phi), NumericJl<SO3>(phi)), kNumericJacobianTol)
        << phi.transpose();
  }
}

TEST(SO3Test, JacobianIdentities) {
  RandomLie rnd(kSeed);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  for (int i = 0; i < kTrials; ++i) {
    const Eigen::Vector3d phi = rnd.RotationVector(0.0, 5.5);
    EXPECT_LE(MaxAbsDiff(SO3::Jl(phi) * SO3::JlInv(phi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SO3::JlInv(phi) * SO3::Jl(phi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SO3::Jr(phi) * SO3::JrInv(phi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SO3::Jr(phi), SO3::Jl(-phi)), 0.0);
    EXPECT_LE(MaxAbsDiff(SO3::JrInv(phi), SO3::JlInv(-phi)), 0.0);
    EXPECT_LE(MaxAbsDiff(SO3::Jl(phi), SO3::Exp(phi).Matrix() * SO3::Jr(phi)), 1e-14);
    EXPECT_LE(MaxAbsDiff(SO3::Jl(phi), SO3::Jr(phi).transpose()), 1e-15);
    EXPECT_LE(MaxAbsDiff(SO3::Jl(phi) * phi, phi), 1e-14);
  }
}

TEST(SO3Test, NumericCheckCanFail) {
  const Eigen::Vector3d phi(0.4, -0.9, 0.6);
  EXPECT_GT(MaxAbsDiff(SO3::Jl(phi), NumericJr<SO3>(phi)), 0.1);
  EXPECT_GT(MaxAbsDiff(SO3::Jr(phi), NumericJl<SO3>(phi)), 0.1);
}

TEST(SO3Test, EdgeAnglesAgainstLongDoubleReferences) {
  for (const Eigen::Vector3d& axis : EdgeAxes()) {
    for (const double theta : EdgeAngles()) {
      const Eigen::Vector3d phi = theta * axis;
      SCOPED_TRACE(testing::Message() << "phi = " << phi.transpose() << ", theta = " << theta);
      const SO3 R = SO3::Exp(phi);
      EXPECT_TRUE(R.Matrix().allFinite());
      EXPECT_LE(MaxAbsDiff(R.Matrix(), ExpSeries<3>(SkewLD(phi))), kEdgeTol);
      const Eigen::Vector3d log = R.Log();
      EXPECT_TRUE(log.allFinite());
      if (theta < kPi) {
        EXPECT_LE(MaxAbsDiff(log, phi), kEdgeTol);
        EXPECT_LE(MaxAbsDiff(log, phi), kRelTol * theta);  // relative, also for tiny angles
      } else {  // at pi, +phi and -phi are the same rotation
        EXPECT_LE(std::min(MaxAbsDiff(log, phi), MaxAbsDiff(log, -phi)), kEdgeTol);
      }
      EXPECT_TRUE(SO3::Exp(log).IsApprox(R, kEdgeTol));
      const MatLD<3> jl_ref = LeftJacobianSeries<3>(SkewLD(phi));
      const MatLD<3> jr_ref = LeftJacobianSeries<3>(SkewLD(-phi));
      EXPECT_LE(MaxAbsDiff(SO3::Jl(phi), jl_ref), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SO3::Jr(phi), jr_ref), kEdgeTol);
      // The skew part ((1 - cos)/theta) [a]x ~ [phi]x / 2 relative to its own size, so
      // that small-angle coefficients are checked beyond the absolute 1e-14.
      const Eigen::Matrix3d jl = SO3::Jl(phi);
      const MatLD<3> skew_ref = (jl_ref - jl_ref.transpose()) / 2;
      EXPECT_LE(MaxAbsDiff(Eigen::Matrix3d((jl - jl.transpose()) / 2), skew_ref),
                kRelTol * static_cast<double>(skew_ref.cwiseAbs().maxCoeff()));
      EXPECT_LE(MaxAbsDiff(SO3::JlInv(phi), MatLD<3>(jl_ref.inverse())), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SO3::JrInv(phi), MatLD<3>(jr_ref.inverse())), kEdgeTol);
    }
  }
}

TEST(SO3Test, LogNearPiFromRotationMatrix) {
  // Rotation matrices built by Rodrigues' formula in long double, then rounded: Log must
  // recover the rotation vector (axis sign included for theta < pi).
  for (const Eigen::Vector3d& axis : EdgeAxes()) {
    for (const double theta : {kPi - 1e-4, kPi - 1e-6, kPi - 1e-9, kPi - 1e-12, kPi}) {
      SCOPED_TRACE(testing::Message() << "axis = " << axis.transpose() << ", theta = " << theta);
      const MatLD<3> A = SkewLD(axis);
      const LD t = theta;
      const MatLD<3> R_ld = MatLD<3>::Identity() + std::sin(t) * A + (1 - std::cos(t)) * A * A;
      const Eigen::Matrix3d R = R_ld.cast<double>();
      const Eigen::Vector3d log = SO3(R).Log();
      EXPECT_TRUE(log.allFinite());
      if (theta < kPi) {
        EXPECT_LE(MaxAbsDiff(log, theta * axis), 1e-12);
      } else {
        EXPECT_LE(std::min(MaxAbsDiff(log, theta * axis), MaxAbsDiff(log, -theta * axis)), 1e-12);
      }
      EXPECT_LE(MaxAbsDiff(SO3::Exp(log).Matrix(), R), 1e-14);
    }
  }
}

TEST(SO3Test, ConstructorNormalizes) {
  EXPECT_TRUE(SO3(Eigen::Quaterniond(0, 0, 0, 0)).IsApprox(SO3::Identity(), 0.0));
  const SO3 R = SO3::Exp(Eigen::Vector3d(0.3, -0.2, 0.9));
  const Eigen::Quaterniond& q = R.quaternion();
  for (const double scale : {1e-200, 1e-5, 3.0, 1e200}) {
    const SO3 S(Eigen::Quaterniond(scale * q.w(), scale * q.x(), scale * q.y(), scale * q.z()));
    EXPECT_NEAR(S.quaternion().norm(), 1.0, 1e-15) << scale;
    EXPECT_TRUE(S.IsApprox(R, 1e-15)) << scale;
  }
  const SO3 flipped(Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z()));
  EXPECT_TRUE(flipped.IsApprox(R, 1e-15));
  EXPECT_LE(MaxAbsDiff(flipped.Log(), R.Log()), 1e-15);
  EXPECT_FALSE(SO3::Exp(Eigen::Vector3d(0.3, -0.2, 0.9 + 1e-6)).IsApprox(R, 1e-9));
}

TEST(SO3Test, LongProductsStayUnit) {
  SO3 R;
  const SO3 step = SO3::Exp(Eigen::Vector3d(1e-3, -2e-3, 0.5e-3));
  for (int i = 0; i < 1000000; ++i) R = R * step;
  EXPECT_NEAR(R.quaternion().norm(), 1.0, 1e-15);
}

TEST(SO3Test, FiniteForExtremeInputs) {
  const std::vector<Eigen::Vector3d> phis = {
      Eigen::Vector3d(1e300, -2e299, 3e299), Eigen::Vector3d(1e-310, 0.0, -1e-310),
      Eigen::Vector3d(1e-160, 1e-160, 0.0),  Eigen::Vector3d(1e6, 0.0, 0.0),
      Eigen::Vector3d(0.0, 2.0 * kPi, 0.0),  Eigen::Vector3d::Zero()};
  for (const Eigen::Vector3d& phi : phis) {
    SCOPED_TRACE(testing::Message() << phi.transpose());
    const SO3 R = SO3::Exp(phi);
    EXPECT_NEAR(R.quaternion().norm(), 1.0, 1e-15);
    EXPECT_TRUE(R.Log().allFinite());
    EXPECT_TRUE(SO3::Jl(phi).allFinite());
    EXPECT_TRUE(SO3::Jr(phi).allFinite());
    if (phi.norm() < 1e7) {
      EXPECT_TRUE(SO3::JlInv(phi).allFinite());
      EXPECT_TRUE(SO3::JrInv(phi).allFinite());
    }
  }
  // Tiny rotation vectors are reproduced exactly (no 0/0, no underflow to zero).
  const Eigen::Vector3d tiny(1e-310, 0.0, -1e-310);
  EXPECT_LE(MaxAbsDiff(SO3::Exp(tiny).Log(), tiny), 1e-320);
  EXPECT_TRUE(SO3(Eigen::Matrix3d::Zero()).Matrix().allFinite());
}

// ----------------------------------------------------------------------------------------
// SE3
// ----------------------------------------------------------------------------------------

TEST(SE3Test, ExpLogRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE3::Tangent xi = rnd.SE3Tangent(kPi - 1e-6);
    EXPECT_LE(MaxAbsDiff(SE3::Exp(xi).Log(), xi), 1e-13) << xi.transpose();
    const SE3 T = rnd.AnySE3();
    EXPECT_TRUE(SE3::Exp(T.Log()).IsApprox(T, 1e-13));
  }
}

TEST(SE3Test, GroupOperationsMatchMatrices) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE3 A = rnd.AnySE3();
    const SE3 B = rnd.AnySE3();
    const SE3 C = rnd.AnySE3();
    const Eigen::Vector3d p = rnd.Vector3(5.0);
    EXPECT_TRUE((A * A.Inverse()).IsApprox(SE3::Identity(), 1e-14));
    EXPECT_TRUE((A.Inverse() * A).IsApprox(SE3::Identity(), 1e-14));
    EXPECT_LE(MaxAbsDiff((A * B).Matrix(), A.Matrix() * B.Matrix()), 1e-14);
    EXPECT_LE(MaxAbsDiff(A.Inverse().Matrix(), A.Matrix().inverse()), 1e-14);
    EXPECT_TRUE(((A * B) * C).IsApprox(A * (B * C), 1e-13));
    const Eigen::Vector4d p_h = A.Matrix() * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
    EXPECT_LE(MaxAbsDiff(A * p, p_h.head<3>()), 1e-14);
    EXPECT_LE(MaxAbsDiff(A.Act(p), A * p), 0.0);
    // A few ulps (the quaternion is normalized again; the rounding is the compiler's).
    EXPECT_TRUE(SE3::FromMatrix(A.Matrix()).IsApprox(A, 4e-15));
    EXPECT_TRUE(SE3(A.rotation().quaternion(), A.translation()).IsApprox(A, 4e-15));
  }
}

TEST(SE3Test, ExpMatchesMatrixExponential) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE3::Tangent xi = rnd.SE3Tangent(6.0);
    EXPECT_LE(MaxAbsDiff(SE3::Exp(xi).Matrix(), ExpSeries<4>(SE3HatLD(xi))), 1e-14)
        << xi.transpose();
  }
}

TEST(SE3Test, HatVeeRoundTrip) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE3::Tangent xi = rnd.SE3Tangent(kPi);
    EXPECT_LE(MaxAbsDiff(SE3::Vee(SE3::Hat(xi)), xi), 0.0);
    EXPECT_LE(MaxAbsDiff(SE3::Hat(xi), SE3HatLD(xi)), 0.0);
  }
}

TEST(SE3Test, AdjointConjugatesExp) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE3 T = rnd.AnySE3();
    const SE3::Tangent xi = rnd.SE3Tangent(kPi);
    EXPECT_TRUE((T * SE3::Exp(xi) * T.Inverse()).IsApprox(SE3::Exp(T.Adjoint() * xi), 1e-13));
    EXPECT_LE(
        MaxAbsDiff(T.Matrix() * SE3::Hat(xi) * T.Inverse().Matrix(), SE3::Hat(T.Adjoint() * xi)),
        1e-13);
    EXPECT_LE(MaxAbsDiff(T.Inverse().Adjoint(), T.Adjoint().inverse()), 1e-13);
    EXPECT_LE(MaxAbsDiff((T * T).Adjoint(), T.Adjoint() * T.Adjoint()), 1e-12);
  }
}

TEST(SE3Test, JacobiansMatchNumericDifferentiation) {
  RandomLie rnd(kSeed);
  for (int i = 0; i < kTrials; ++i) {
    const SE3::Tangent xi = rnd.SE3Tangent(6.0);
    EXPECT_LE(MaxAbsDiff(SE3::Jr(xi), NumericJr<SE3>(xi)), kNumericJacobianTol) << xi.transpose();
    EXPECT_LE(MaxAbsDiff(SE3::Jl(xi), NumericJl<SE3>(xi)), kNumericJacobianTol) << xi.transpose();
  }
}

TEST(SE3Test, JacobianIdentities) {
  RandomLie rnd(kSeed);
  const SE3::Jacobian I = SE3::Jacobian::Identity();
  for (int i = 0; i < kTrials; ++i) {
    const SE3::Tangent xi = rnd.SE3Tangent(5.5);
    EXPECT_LE(MaxAbsDiff(SE3::Jl(xi) * SE3::JlInv(xi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SE3::JlInv(xi) * SE3::Jl(xi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SE3::Jr(xi) * SE3::JrInv(xi), I), 1e-10);
    EXPECT_LE(MaxAbsDiff(SE3::Jr(xi), SE3::Jl(-xi)), 0.0);
    EXPECT_LE(MaxAbsDiff(SE3::JrInv(xi), SE3::JlInv(-xi)), 0.0);
    EXPECT_LE(MaxAbsDiff(SE3::Jl(xi), SE3::Exp(xi).Adjoint() * SE3::Jr(xi)), 1e-12);
    EXPECT_LE(MaxAbsDiff(SE3::Jl(xi) * xi, xi), 1e-13);
    EXPECT_LE(
        MaxAbsDiff(SE3::QLeft(xi.head<3>(), xi.tail<3>()), SE3::Jl(xi).topRightCorner<3, 3>()),
        0.0);
  }
}

TEST(SE3Test, NumericCheckCanFail) {
  SE3::Tangent xi;
  xi << 1.0, -0.5, 2.0, 0.4, -0.9, 0.6;
  EXPECT_GT(MaxAbsDiff(SE3::Jl(xi), NumericJr<SE3>(xi)), 0.1);
  EXPECT_GT(MaxAbsDiff(SE3::Jr(xi), NumericJl<SE3>(xi)), 0.1);
}

TEST(SE3Test, EdgeAnglesAgainstLongDoubleReferences) {
  const Eigen::Vector3d rho(0.4, -1.3, 2.2);
  for (const Eigen::Vector3d& axis : EdgeAxes()) {
    for (const double theta : EdgeAngles()) {
      SE3::Tangent xi;
      xi << rho, theta * axis;
      SCOPED_TRACE(testing::Message() << "xi = " << xi.transpose() << ", theta = " << theta);
      const SE3 T = SE3::Exp(xi);
      EXPECT_TRUE(T.Matrix().allFinite());
      EXPECT_LE(MaxAbsDiff(T.Matrix(), ExpSeries<4>(SE3HatLD(xi))), kEdgeTol);
      const SE3::Tangent log = T.Log();
      EXPECT_TRUE(log.allFinite());
      if (theta < kPi) {
        EXPECT_LE(MaxAbsDiff(log, xi), kEdgeTol);
        EXPECT_LE(MaxAbsDiff(log.tail<3>(), xi.tail<3>()), kRelTol * theta);  // relative
      }
      EXPECT_TRUE(SE3::Exp(log).IsApprox(T, kEdgeTol));
      const MatLD<6> jl_ref = LeftJacobianSeries<6>(SE3AdLD(xi));
      const MatLD<6> jr_ref = LeftJacobianSeries<6>(SE3AdLD(-xi));
      EXPECT_LE(MaxAbsDiff(SE3::Jl(xi), jl_ref), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SE3::Jr(xi), jr_ref), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SE3::JlInv(xi), MatLD<6>(jl_ref.inverse())), kEdgeTol);
      EXPECT_LE(MaxAbsDiff(SE3::JrInv(xi), MatLD<6>(jr_ref.inverse())), kEdgeTol);
    }
  }
}

TEST(SE3Test, FiniteForExtremeInputs) {
  std::vector<SE3::Tangent> xis;
  SE3::Tangent xi;
  xi << 1.0, 2.0, 3.0, 1e300, -2e299, 3e299;
  xis.push_back(xi);
  xi << 1e-310, 0.0, 1e-310, 1e-310, 0.0, -1e-310;
  xis.push_back(xi);
  xi << 1e6, -1e6, 1e6, 1e6, 0.0, 0.0;
  xis.push_back(xi);
  xi << 1.0, 1.0, 1.0, 0.0, 2.0 * kPi, 0.0;
  xis.push_back(xi);
  xis.push_back(SE3::Tangent::Zero());
  for (const SE3::Tangent& x : xis) {
    SCOPED_TRACE(testing::Message() << x.transpose());
    const SE3 T = SE3::Exp(x);
    EXPECT_TRUE(T.Matrix().allFinite());
    EXPECT_TRUE(T.Log().allFinite());
    EXPECT_TRUE(T.Adjoint().allFinite());
    EXPECT_TRUE(SE3::Jl(x).allFinite());
    EXPECT_TRUE(SE3::Jr(x).allFinite());
    if (x.norm() < 1e7) {
      EXPECT_TRUE(SE3::JlInv(x).allFinite());
      EXPECT_TRUE(SE3::JrInv(x).allFinite());
    }
  }
}

}  // namespace
}  // namespace strnav::opt
