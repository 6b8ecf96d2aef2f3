// Tests of SE2Manifold and SE3Manifold (strnav/optimization/lie_manifolds.h): Ceres' own
// invariant checker (ceres/manifold_test_utils.h), agreement with the Lie groups, and
// small pose-estimation problems with known answers.
#include <ceres/autodiff_cost_function.h>
#include <ceres/manifold_test_utils.h>
#include <ceres/problem.h>
#include <ceres/solver.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "strnav/optimization/lie_manifolds.h"

namespace strnav::opt {
namespace {

// Names the EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD macro uses unqualified.
using ceres::HasCorrectMinusJacobianAt;
using ceres::HasCorrectPlusJacobianAt;
using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
using ceres::Matrix;
using ceres::MinusPlusIsIdentityAt;
using ceres::MinusPlusJacobianIsIdentityAt;
using ceres::PlusMinusIsIdentityAt;
using ceres::Vector;
using ceres::XMinusXIsZeroAt;
using ceres::XPlusZeroIsXAt;

constexpr double kPi = 3.14159265358979323846264338327950288;
constexpr unsigned kSeed = 7;
constexpr double kInvariantTol = 1e-9;

double WrapAngle(double a) {
  double w = std::remainder(a, 2.0 * kPi);
  return w <= -kPi ? kPi : w;
}

Vector SE2Parameters(double x, double y, double theta) {
  Vector v(3);
  v << x, y, theta;
  return v;
}

Vector Plus(const ceres::Manifold& manifold, const Vector& x, const Vector& delta) {
  Vector out(manifold.AmbientSize());
  EXPECT_TRUE(manifold.Plus(x.data(), delta.data(), out.data()));
  return out;
}

Vector Minus(const ceres::Manifold& manifold, const Vector& y, const Vector& x) {
  Vector out(manifold.TangentSize());
  EXPECT_TRUE(manifold.Minus(y.data(), x.data(), out.data()));
  return out;
}

class RandomPoses {
 public:
  explicit RandomPoses(unsigned seed) : rng_(seed) {}
  double Uniform(double lo, double hi) {
    std::uniform_real_distribution<double> dist(lo, hi);
    return dist(rng_);
  }
  double Normal(double sigma) {
    std::normal_distribution<double> dist(0.0, sigma);
    return dist(rng_);
  }
  Vector UniformVector(int n, double half_range) {
    Vector v(n);
    for (int i = 0; i < n; ++i) v(i) = Uniform(-half_range, half_range);
    return v;
  }
  Eigen::Quaterniond AnyQuaternion() {  // both signs of w
    Eigen::Quaterniond q(Normal(1.0), Normal(1.0), Normal(1.0), Normal(1.0));
    q.normalize();
    return q;
  }
  Vector SE3Parameters() {
    Vector v(7);
    const Eigen::Quaterniond q = AnyQuaternion();
    v << Uniform(-5, 5), Uniform(-5, 5), Uniform(-5, 5), q.x(), q.y(), q.z(), q.w();
    return v;
  }

 private:
  std::mt19937 rng_;
};

// ----------------------------------------------------------------------------------------
// SE2Manifold
// ----------------------------------------------------------------------------------------

TEST(SE2ManifoldTest, InvariantsHold) {
  const SE2Manifold manifold;
  RandomPoses rnd(kSeed);
  std::vector<Vector> points = {SE2Parameters(0, 0, 0), SE2Parameters(1, -2, kPi),
                                SE2Parameters(1, -2, -kPi + 1e-3),
                                SE2Parameters(3, 4, 7.5)};  // theta unwrapped
  for (int i = 0; i < 50; ++i) {
    points.push_back(SE2Parameters(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5), rnd.Uniform(-9, 9)));
  }
  for (const Vector& x : points) {
    SCOPED_TRACE(testing::Message() << "x = " << x.transpose());
    Vector delta = rnd.UniformVector(3, 2.0);
    Vector y = Plus(manifold, x, rnd.UniformVector(3, 2.5));  // within pi of x's heading
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kInvariantTol);
  }
}

TEST(SE2ManifoldTest, PlusAndMinusMatchTheGroup) {
  const SE2Manifold manifold;
  RandomPoses rnd(kSeed);
  for (int i = 0; i < 200; ++i) {
    const Vector x = SE2Parameters(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5), rnd.Uniform(-9, 9));
    const Vector y = SE2Parameters(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5), rnd.Uniform(-9, 9));
    const Vector delta = rnd.UniformVector(3, 3.0);
    const SE2 X = SE2ParametersToPose(x.data());
    const SE2 Y = SE2ParametersToPose(y.data());
    const SE2 expected_plus = X * SE2::Exp(SE2::Tangent(delta(0), delta(1), delta(2)));
    const Vector plus = Plus(manifold, x, delta);
    EXPECT_TRUE(SE2ParametersToPose(plus.data()).IsApprox(expected_plus, 1e-13));
    EXPECT_DOUBLE_EQ(plus(2), x(2) + delta(2));  // heading not wrapped
    const Vector minus = Minus(manifold, y, x);
    const SE2::Tangent expected_minus = (X.Inverse() * Y).Log();
    EXPECT_LE((minus - Vector(expected_minus)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT(minus(2), -kPi);
    EXPECT_LE(minus(2), kPi);
  }
}

TEST(SE2ManifoldTest, MinusWrapsHeadingDifference) {
  const SE2Manifold manifold;
  const Vector x = SE2Parameters(0.0, 0.0, 3.0);
  const Vector y = SE2Parameters(0.0, 0.0, 3.0 + 2.0 * kPi + 0.1);
  EXPECT_NEAR(Minus(manifold, y, x)(2), 0.1, 1e-14);
  const Vector z = SE2Parameters(0.0, 0.0, 3.0 - kPi);
  EXPECT_NEAR(Minus(manifold, z, x)(2), kPi, 1e-15);  // -pi reported as +pi
}

TEST(SE2ManifoldTest, PoseParameterHelpersRoundTrip) {
  const SE2 T(1.5, -2.0, 3.0 * kPi / 2.0);
  double x[3];
  SE2PoseToParameters(T, x);
  EXPECT_EQ(x[0], 1.5);
  EXPECT_EQ(x[1], -2.0);
  EXPECT_NEAR(x[2], -kPi / 2.0, 1e-15);
  EXPECT_TRUE(SE2ParametersToPose(x).IsApprox(T, 1e-15));
}

// ----------------------------------------------------------------------------------------
// SE3Manifold
// ----------------------------------------------------------------------------------------

TEST(SE3ManifoldTest, InvariantsHold) {
  const SE3Manifold manifold;
  RandomPoses rnd(kSeed);
  std::vector<Vector> points;
  Vector identity(7);
  identity << 0, 0, 0, 0, 0, 0, 1;
  points.push_back(identity);
  Vector negative_w(7);
  negative_w << 1, 2, 3, 0, 0, 0, -1;  // identity rotation, quaternion sign -1
  points.push_back(negative_w);
  for (int i = 0; i < 50; ++i) points.push_back(rnd.SE3Parameters());
  for (const Vector& x : points) {
    SCOPED_TRACE(testing::Message() << "x = " << x.transpose());
    Vector delta(6);
    delta << rnd.UniformVector(3, 2.0), rnd.UniformVector(3, 1.5);
    Vector y_delta(6);
    y_delta << rnd.UniformVector(3, 3.0), rnd.UniformVector(3, 1.5);  // angle < pi
    Vector y = Plus(manifold, x, y_delta);
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kInvariantTol);
  }
}

TEST(SE3ManifoldTest, PlusAndMinusMatchTheGroup) {
  const SE3Manifold manifold;
  RandomPoses rnd(kSeed);
  for (int i = 0; i < 200; ++i) {
    const Vector x = rnd.SE3Parameters();
    const Vector y = rnd.SE3Parameters();
    Vector delta(6);
    delta << rnd.UniformVector(3, 3.0), rnd.UniformVector(3, 2.0);
    const SE3 X = SE3ParametersToPose(x.data());
    const SE3 Y = SE3ParametersToPose(y.data());
    const Vector plus = Plus(manifold, x, delta);
    EXPECT_TRUE(
        SE3ParametersToPose(plus.data()).IsApprox(X * SE3::Exp(SE3::Tangent(delta)), 1e-13));
    EXPECT_NEAR(plus.tail<4>().norm(), 1.0, 1e-15);
    const Vector minus = Minus(manifold, y, x);
    EXPECT_LE((minus - Vector((X.Inverse() * Y).Log())).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE(minus.tail<3>().norm(), kPi + 1e-15);
  }
}

TEST(SE3ManifoldTest, PlusNormalizesADriftedQuaternion) {
  const SE3Manifold manifold;
  Vector x(7);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 2, -1).normalized()));
  x << 1, 2, 3, 1.001 * q.x(), 1.001 * q.y(), 1.001 * q.z(), 1.001 * q.w();
  const Vector out = Plus(manifold, x, Vector::Zero(6));
  EXPECT_NEAR(out.tail<4>().norm(), 1.0, 1e-15);
  EXPECT_LE((out.tail<4>() - Vector(q.coeffs())).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LE(Minus(manifold, out, x).norm(), 1e-15);
}

TEST(SE3ManifoldTest, PoseParameterHelpersRoundTrip) {
  const SE3 T(Eigen::Quaterniond(0.5, -0.5, 0.5, 0.5), Eigen::Vector3d(1, -2, 3));
  double x[7];
  SE3PoseToParameters(T, x);
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[3], -0.5);  // qx
  EXPECT_EQ(x[6], 0.5);   // qw last
  EXPECT_TRUE(SE3ParametersToPose(x).IsApprox(T, 0.0));
}

// ----------------------------------------------------------------------------------------
// Small Ceres problems with known answers
// ----------------------------------------------------------------------------------------

struct SE2PointResidual {
  SE2PointResidual(const Eigen::Vector2d& p_body, const Eigen::Vector2d& p_world)
      : p_body(p_body), p_world(p_world) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    using std::cos;
    using std::sin;
    const T c = cos(pose[2]);
    const T s = sin(pose[2]);
    residual[0] = c * p_body.x() - s * p_body.y() + pose[0] - p_world.x();
    residual[1] = s * p_body.x() + c * p_body.y() + pose[1] - p_world.y();
    return true;
  }
  Eigen::Vector2d p_body;
  Eigen::Vector2d p_world;
};

struct SE3PointResidual {
  SE3PointResidual(const Eigen::Vector3d& p_body, const Eigen::Vector3d& p_world)
      : p_body(p_body), p_world(p_world) {}
  template <typename T>
  bool operator()(const T* pose, T* residual) const {
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose);
    const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
    const Eigen::Matrix<T, 3, 1> predicted = q * p_body.cast<T>() + t;
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residual);
    r = predicted - p_world.cast<T>();
    return true;
  }
  Eigen::Vector3d p_body;
  Eigen::Vector3d p_world;
};

ceres::Solver::Options TightOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  options.logging_type = ceres::SILENT;
  return options;
}

TEST(CeresSE2Test, PoseFromSymmetricNoisyCorrespondencesIsExact) {
  // Each body point is observed twice, with noise +n and -n: the least-squares optimum is
  // then exactly the true pose, whatever the noise.
  const SE2 T_world_body(1.5, -2.0, 2.8);
  RandomPoses rnd(kSeed);
  ceres::Problem problem;
  double pose[3] = {0.0, 0.0, -2.5};  // far: heading off by ~5.3 rad
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector2d p_body(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5));
    const Eigen::Vector2d noise(rnd.Normal(0.05), rnd.Normal(0.05));
    const Eigen::Vector2d p_world = T_world_body * p_body;
    for (const double sign : {1.0, -1.0}) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SE2PointResidual, 2, 3>(
                                   new SE2PointResidual(p_body, p_world + sign * noise)),
                               nullptr, pose);
    }
  }
  problem.SetManifold(pose, new SE2Manifold);
  ceres::Solver::Summary summary;
  ceres::Solve(TightOptions(), &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_NEAR(pose[0], 1.5, 1e-6) << summary.BriefReport();
  EXPECT_NEAR(pose[1], -2.0, 1e-6);
  EXPECT_NEAR(WrapAngle(pose[2] - 2.8), 0.0, 1e-6);
}

TEST(CeresSE2Test, PoseFromNoisyCorrespondencesMatchesClosedForm) {
  // Generic noise: the answer is the closed-form least-squares (2D Procrustes) solution,
  // theta = atan2(sum(q'_y p'_x - q'_x p'_y), sum(q'_x p'_x + q'_y p'_y)) on centred
  // points, t = mean(q) - R mean(p).
  const SE2 T_world_body(-3.0, 0.5, -1.9);
  RandomPoses rnd(kSeed + 1);
  std::vector<Eigen::Vector2d> body, world;
  for (int i = 0; i < 40; ++i) {
    body.emplace_back(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5));
    world.push_back(T_world_body * body.back() + Eigen::Vector2d(rnd.Normal(0.1), rnd.Normal(0.1)));
  }
  Eigen::Vector2d mean_body = Eigen::Vector2d::Zero(), mean_world = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < body.size(); ++i) {
    mean_body += body[i] / static_cast<double>(body.size());
    mean_world += world[i] / static_cast<double>(body.size());
  }
  double sum_cos = 0.0, sum_sin = 0.0;
  for (size_t i = 0; i < body.size(); ++i) {
    const Eigen::Vector2d p = body[i] - mean_body;
    const Eigen::Vector2d q = world[i] - mean_world;
    sum_cos += q.x() * p.x() + q.y() * p.y();
    sum_sin += q.y() * p.x() - q.x() * p.y();
  }
  const SO2 R_best(std::atan2(sum_sin, sum_cos));
  const Eigen::Vector2d t_best = mean_world - R_best * mean_body;

  ceres::Problem problem;
  double pose[3] = {2.0, 2.0, 1.0};
  for (size_t i = 0; i < body.size(); ++i) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SE2PointResidual, 2, 3>(
                                 new SE2PointResidual(body[i], world[i])),
                             nullptr, pose);
  }
  problem.SetManifold(pose, new SE2Manifold);
  ceres::Solver::Summary summary;
  ceres::Solve(TightOptions(), &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_NEAR(pose[0], t_best.x(), 1e-6) << summary.BriefReport();
  EXPECT_NEAR(pose[1], t_best.y(), 1e-6);
  EXPECT_NEAR(WrapAngle(pose[2] - R_best.angle()), 0.0, 1e-6);
  // And the closed form is within the noise of the truth.
  EXPECT_NEAR(WrapAngle(R_best.angle() + 1.9), 0.0, 0.05);
}

TEST(CeresSE3Test, PoseFromSymmetricNoisyCorrespondencesIsExact) {
  const SE3 T_world_body(
      Eigen::Quaterniond(Eigen::AngleAxisd(2.5, Eigen::Vector3d(0.2, -1, 0.4).normalized())),
      Eigen::Vector3d(1.0, -2.0, 0.5));
  RandomPoses rnd(kSeed);
  ceres::Problem problem;
  double pose[7] = {0, 0, 0, 0, 0, 0, 1};
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d p_body(rnd.Uniform(-5, 5), rnd.Uniform(-5, 5), rnd.Uniform(-5, 5));
    const Eigen::Vector3d noise(rnd.Normal(0.05), rnd.Normal(0.05), rnd.Normal(0.05));
    const Eigen::Vector3d p_world = T_world_body * p_body;
    for (const double sign : {1.0, -1.0}) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<SE3PointResidual, 3, 7>(
                                   new SE3PointResidual(p_body, p_world + sign * noise)),
                               nullptr, pose);
    }
  }
  problem.SetManifold(pose, new SE3Manifold);
  ceres::Solver::Summary summary;
  ceres::Solve(TightOptions(), &problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  EXPECT_NEAR(Eigen::Vector4d(pose[3], pose[4], pose[5], pose[6]).norm(), 1.0, 1e-12);
  const SE3 estimate = SE3ParametersToPose(pose);
  EXPECT_LE((estimate.Inverse() * T_world_body).Log().norm(), 1e-6) << summary.BriefReport();
}

}  // namespace
}  // namespace strnav::opt
