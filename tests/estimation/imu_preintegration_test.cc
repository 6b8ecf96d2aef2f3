// IMU preintegration (Forster et al. 2017) against closed forms, re-integration and an
// optimization that must recover the predicted state.
#include "strnav/estimation/imu_preintegration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <ceres/ceres.h>

#include "strnav/optimization/lie_manifolds.h"

namespace strnav::estimation {
namespace {

using opt::SE3;
using opt::SO3;

const Eigen::Vector3d kGravity(0, 0, -9.81);

ImuPreintegration Constant(const Eigen::Vector3d& w, const Eigen::Vector3d& a, double T, int n,
                           const ImuBias& bias = {}) {
  ImuPreintegration p(bias, ImuNoise{});
  for (int k = 0; k < n; ++k) p.Integrate(w, a, T / n);
  return p;
}

TEST(ImuPreintegration, ConstantAccelerationIntegratesExactly) {
  const Eigen::Vector3d a(0.7, -0.3, 1.2);
  const ImuPreintegration p = Constant(Eigen::Vector3d::Zero(), a, 2.0, 200);
  EXPECT_NEAR(p.dt(), 2.0, 1e-12);
  EXPECT_TRUE(p.delta_R().isApprox(Eigen::Matrix3d::Identity(), 1e-12));
  EXPECT_LT((p.delta_v() - a * 2.0).norm(), 1e-12);
  EXPECT_LT((p.delta_p() - 0.5 * a * 4.0).norm(), 1e-12);
}

TEST(ImuPreintegration, ConstantRateAndAccelerationMatchTheClosedForm) {
  // Rotation about z at rate w with a constant body acceleration a: R(t) = Rz(w t),
  // dv = int R a, dp = int int R a (closed forms below).
  const double w = 0.8, T = 1.5;
  const Eigen::Vector3d a(0.4, 0.9, -0.2);
  const ImuPreintegration p = Constant(Eigen::Vector3d(0, 0, w), a, T, 30000);
  const double c = std::cos(w * T), s = std::sin(w * T);
  EXPECT_TRUE(p.delta_R().isApprox(
      Eigen::AngleAxisd(w * T, Eigen::Vector3d::UnitZ()).toRotationMatrix(), 1e-9));
  const Eigen::Vector3d dv((s * a.x() + (c - 1) * a.y()) / w, ((1 - c) * a.x() + s * a.y()) / w,
                           a.z() * T);
  const Eigen::Vector3d dp((a.x() * (1 - c) / w + a.y() * (s / w - T)) / w,
                           (a.x() * (T - s / w) + a.y() * (1 - c) / w) / w, 0.5 * a.z() * T * T);
  // The iterative (rectangle) rule is first order in dt = 5e-5 s.
  EXPECT_LT((p.delta_v() - dv).norm(), 1e-4);
  EXPECT_LT((p.delta_p() - dp).norm(), 1e-4);
}

TEST(ImuPreintegration, CovarianceOfWhiteNoiseAtRest) {
  // w = a = 0: Cov(dphi) = sg^2 T, Cov(dv) = sa^2 T, Cov(dp) = sa^2 sum_k (k dt)^2 dt + the
  // half-step terms -> sa^2 T^3 / 3 as dt -> 0.
  const ImuNoise n;
  const double T = 1.0;
  const ImuPreintegration p = Constant(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), T, 2000);
  const double sg2 = n.gyro_noise_density * n.gyro_noise_density;
  const double sa2 = n.accel_noise_density * n.accel_noise_density;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(p.covariance()(k, k), sg2 * T, 1e-9 * sg2);
    EXPECT_NEAR(p.covariance()(3 + k, 3 + k), sa2 * T, 1e-9 * sa2);
    EXPECT_NEAR(p.covariance()(6 + k, 6 + k), sa2 * T * T * T / 3.0, 1e-3 * sa2);
    EXPECT_NEAR(p.covariance()(3 + k, 6 + k), sa2 * T * T / 2.0, 1e-3 * sa2);
  }
  EXPECT_NEAR(p.covariance()(0, 3), 0.0, 1e-15);
}

TEST(ImuPreintegration, FirstOrderBiasCorrectionMatchesReintegration) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector3d> w, a;
  for (int k = 0; k < 100; ++k) {  // 0.5 s of varied motion at 200 Hz
    w.emplace_back(0.3 * n(rng), 0.3 * n(rng), 1.0 + 0.5 * n(rng));
    a.emplace_back(1.0 + n(rng), n(rng), 9.81 + 0.5 * n(rng));
  }
  ImuBias b0;
  b0.gyro = Eigen::Vector3d(0.01, -0.02, 0.005);
  b0.accel = Eigen::Vector3d(0.05, 0.1, -0.08);
  ImuBias b1 = b0;
  b1.gyro += Eigen::Vector3d(2e-3, -1e-3, 3e-3);
  b1.accel += Eigen::Vector3d(-0.02, 0.03, 0.01);
  ImuPreintegration p0(b0, ImuNoise{}), p1(b1, ImuNoise{});
  for (size_t k = 0; k < w.size(); ++k) {
    p0.Integrate(w[k], a[k], 0.005);
    p1.Integrate(w[k], a[k], 0.005);
  }
  const double change_R = SO3(Eigen::Matrix3d(p0.delta_R().transpose() * p1.delta_R())).angle();
  const double err_R =
      SO3(Eigen::Matrix3d(p0.CorrectedDeltaR(b1).transpose() * p1.delta_R())).angle();
  const double change_v = (p1.delta_v() - p0.delta_v()).norm();
  const double err_v = (p0.CorrectedDeltaV(b1) - p1.delta_v()).norm();
  const double change_p = (p1.delta_p() - p0.delta_p()).norm();
  const double err_p = (p0.CorrectedDeltaP(b1) - p1.delta_p()).norm();
  ASSERT_GT(change_R, 1e-3);
  ASSERT_GT(change_v, 5e-3);
  ASSERT_GT(change_p, 1e-3);
  // The correction removes (almost) all of the change: what is left is second order.
  EXPECT_LT(err_R, 0.01 * change_R);
  EXPECT_LT(err_v, 0.02 * change_v);
  EXPECT_LT(err_p, 0.02 * change_p);
  // With the linearization bias the correction is the identity.
  EXPECT_TRUE(p0.CorrectedDeltaR(b0).isApprox(p0.delta_R(), 1e-14));
}

// A true motion: R(t) = Exp(w t), p(t) = (sin t, t^2, 0.3 t); the IMU measures w and
// R^T (p'' - g) plus the bias, sampled at the middle of each interval.
struct TrueMotion {
  Eigen::Vector3d w{0.2, -0.1, 0.7};
  SO3 R(double t) const { return SO3::Exp(w * t); }
  Eigen::Vector3d p(double t) const { return {std::sin(t), t * t, 0.3 * t}; }
  Eigen::Vector3d v(double t) const { return {std::cos(t), 2 * t, 0.3}; }
  Eigen::Vector3d acc(double t) const { return {-std::sin(t), 2.0, 0.0}; }
  NavState State(double t, const ImuBias& b) const {
    NavState s;
    s.pose = SE3(R(t), p(t));
    s.velocity = v(t);
    s.bias = b;
    return s;
  }
};

ImuPreintegration IntegrateMotion(const TrueMotion& m, double t0, double t1, int n,
                                  const ImuBias& b) {
  ImuPreintegration p(b, ImuNoise{});
  const double dt = (t1 - t0) / n;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + (k + 0.5) * dt;
    p.Integrate(m.w + b.gyro, m.R(t).Inverse() * (m.acc(t) - kGravity) + b.accel, dt);
  }
  return p;
}

TEST(ImuPreintegration, ResidualVanishesAtTheTrueStates) {
  const TrueMotion m;
  ImuBias b;
  b.gyro = Eigen::Vector3d(0.003, -0.002, 0.001);
  b.accel = Eigen::Vector3d(0.05, -0.04, 0.1);
  const ImuPreintegration p = IntegrateMotion(m, 0.3, 0.8, 20000, b);
  const NavState i = m.State(0.3, b), j = m.State(0.8, b);
  const Eigen::Matrix<double, 9, 1> r = p.Residual(i, j, kGravity);
  EXPECT_LT(r.head<3>().norm(), 1e-9);  // constant rate: the rotation is exact
  // The rectangle rule holds dR at the start of each 25 us step: first order in dt.
  EXPECT_LT(r.tail<6>().norm(), 1e-4);
  const NavState predicted = p.Predict(i, kGravity);
  EXPECT_LT((predicted.pose.translation() - j.pose.translation()).norm(), 1e-4);
  EXPECT_LT((predicted.velocity - j.velocity).norm(), 1e-4);
  // Whitened: the true states are well inside the noise, 1 cm off is far outside.
  const double at_truth = WhitenedImuResidual(p, kGravity, i, j).norm();
  NavState off = j;
  off.pose = SE3(j.pose.rotation(), j.pose.translation() + Eigen::Vector3d(0.01, 0, 0));
  const double at_off = WhitenedImuResidual(p, kGravity, i, off).norm();
  EXPECT_LT(at_truth, 0.1);
  EXPECT_GT(at_off, 20.0 * at_truth);
  // The Ceres cost evaluates the same whitened residual.
  std::unique_ptr<ceres::CostFunction> cost(MakeImuFactor(p, kGravity));
  double pi[7], pj[7],
      bi[6] = {b.gyro.x(), b.gyro.y(), b.gyro.z(), b.accel.x(), b.accel.y(), b.accel.z()};
  opt::SE3PoseToParameters(i.pose, pi);
  opt::SE3PoseToParameters(off.pose, pj);
  Eigen::Vector3d vi = i.velocity, vj = off.velocity;
  const double* params[] = {pi, vi.data(), bi, pj, vj.data(), bi};
  Eigen::Matrix<double, 9, 1> rc;
  ASSERT_TRUE(cost->Evaluate(params, rc.data(), nullptr));
  EXPECT_LT((rc - WhitenedImuResidual(p, kGravity, i, off)).norm(), 1e-9 * at_off);
}

TEST(ImuPreintegration, CeresRecoversTheStateAndTheBiasFromTheFactor) {
  // State i and j both known but the bias of i wrong: with pose_i, v_i, pose_j, v_j held
  // and only b_i free, the factor's bias Jacobians must lead back to the true bias
  // (6 unknowns, 9 residuals, noise-free data).
  const TrueMotion m;
  ImuBias truth;
  truth.gyro = Eigen::Vector3d(0.004, -0.003, 0.002);
  truth.accel = Eigen::Vector3d(0.08, -0.05, 0.06);
  ImuBias lin;  // integrated at zero bias
  ImuPreintegration p(lin, ImuNoise{});
  const double t0 = 0.0, t1 = 1.0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double t = t0 + (k + 0.5) * (t1 - t0) / n;
    p.Integrate(m.w + truth.gyro, m.R(t).Inverse() * (m.acc(t) - kGravity) + truth.accel,
                (t1 - t0) / n);
  }
  const NavState i = m.State(t0, truth), j = m.State(t1, truth);
  double pi[7], pj[7], vi[3], vj[3], bi[6] = {0, 0, 0, 0, 0, 0}, bj[6] = {0, 0, 0, 0, 0, 0};
  opt::SE3PoseToParameters(i.pose, pi);
  opt::SE3PoseToParameters(j.pose, pj);
  for (int k = 0; k < 3; ++k) {
    vi[k] = i.velocity[k];
    vj[k] = j.velocity[k];
  }
  ceres::Problem problem;
  problem.AddParameterBlock(pi, 7, new opt::SE3Manifold);
  problem.AddParameterBlock(pj, 7, new opt::SE3Manifold);
  problem.AddResidualBlock(MakeImuFactor(p, kGravity), nullptr, pi, vi, bi, pj, vj, bj);
  for (double* b : {pi, pj, vi, vj, bj}) problem.SetParameterBlockConstant(b);
  ceres::Solver::Options o;
  o.max_num_iterations = 20;
  ceres::Solver::Summary s;
  ceres::Solve(o, &problem, &s);
  const Eigen::Map<const Eigen::Vector3d> bg(bi), ba(bi + 3);
  // Second-order effects of the 8 cm/s^2 bias change remain.
  EXPECT_LT((bg - truth.gyro).norm(), 2e-4);
  EXPECT_LT((ba - truth.accel).norm(), 5e-3);
}

TEST(ImuPreintegration, RejectsBadInput) {
  ImuPreintegration p(ImuBias{}, ImuNoise{});
  EXPECT_THROW(p.Integrate(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), 0.0),
               std::invalid_argument);
  EXPECT_THROW(p.Integrate(Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero(), 0.01),
               std::invalid_argument);
  EXPECT_THROW(MakeImuFactor(p, kGravity), std::invalid_argument);  // nothing integrated
  ImuNoise bad;
  bad.accel_random_walk = -1.0;
  EXPECT_THROW(ImuPreintegration(ImuBias{}, bad), std::invalid_argument);
  EXPECT_THROW(MakeBiasRandomWalkFactor(ImuNoise{}, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace strnav::estimation
