#include "strnav/estimation/imu_preintegration.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "strnav/common/params.h"
#include "strnav/optimization/lie_manifolds.h"
#include "strnav/optimization/so3.h"

namespace strnav::estimation {
namespace {

using Matrix9 = ImuPreintegration::Matrix9;
using opt::SO3;

// The square root of the information: U with U^T U = covariance^-1.
Matrix9 SqrtInformation(const Matrix9& covariance) {
  const Eigen::LLT<Matrix9> cov_llt(covariance);
  if (cov_llt.info() != Eigen::Success) {
    throw std::invalid_argument(
        "MakeImuFactor: the preintegrated covariance is not positive "
        "definite");
  }
  const Matrix9 info = cov_llt.solve(Matrix9::Identity());
  const Eigen::LLT<Matrix9> info_llt(0.5 * (info + info.transpose()));
  return info_llt.matrixU();
}

// Forster et al. 2017, Eq. 45, on Ceres parameter blocks (see the header), whitened.
class ImuFactorFunctor {
 public:
  ImuFactorFunctor(const ImuPreintegration& p, const Eigen::Vector3d& g)
      : p_(p), g_(g), sqrt_info_(SqrtInformation(p.covariance())) {
    const Eigen::Quaterniond q(p.delta_R());
    dq_ = q.normalized();
  }

  template <typename T>
  bool operator()(const T* pose_i, const T* v_i, const T* b_i, const T* pose_j, const T* v_j,
                  const T* /*b_j*/, T* residual) const {
    using Vec3 = Eigen::Matrix<T, 3, 1>;
    using Quat = Eigen::Quaternion<T>;
    Quat qi(pose_i[6], pose_i[3], pose_i[4], pose_i[5]);
    Quat qj(pose_j[6], pose_j[3], pose_j[4], pose_j[5]);
    qi.normalize();
    qj.normalize();
    const Eigen::Map<const Vec3> ti(pose_i), tj(pose_j), vi(v_i), vj(v_j);
    const ImuBias& lin = p_.linearization_bias();
    const Vec3 dbg = Eigen::Map<const Vec3>(b_i) - lin.gyro.cast<T>();
    const Vec3 dba = Eigen::Map<const Vec3>(b_i + 3) - lin.accel.cast<T>();

    // dR(b_i) = dR Exp(dR/dbg dbg) (Eq. 44).
    const Vec3 phi = p_.dR_dbg().cast<T>() * dbg;
    T qc[4];
    ceres::AngleAxisToQuaternion(phi.data(), qc);
    const Quat dR_b = dq_.cast<T>() * Quat(qc[0], qc[1], qc[2], qc[3]);
    const Quat e = dR_b.conjugate() * (qi.conjugate() * qj);
    T qe[4] = {e.w(), e.x(), e.y(), e.z()};
    if (qe[0] < T(0.0)) {
      for (T& c : qe) c = -c;
    }
    Eigen::Matrix<T, 9, 1> r;
    ceres::QuaternionToAngleAxis(qe, r.data());

    const T dt(p_.dt());
    const Vec3 g = g_.cast<T>();
    const Quat qi_inv = qi.conjugate();
    const Vec3 dv =
        p_.delta_v().cast<T>() + p_.dv_dbg().cast<T>() * dbg + p_.dv_dba().cast<T>() * dba;
    const Vec3 dp =
        p_.delta_p().cast<T>() + p_.dp_dbg().cast<T>() * dbg + p_.dp_dba().cast<T>() * dba;
    r.template segment<3>(3) = qi_inv * Vec3(vj - vi - g * dt) - dv;
    r.template segment<3>(6) = qi_inv * Vec3(tj - ti - vi * dt - T(0.5) * g * dt * dt) - dp;
    Eigen::Map<Eigen::Matrix<T, 9, 1>> out(residual);
    out = sqrt_info_.cast<T>() * r;
    return true;
  }

 private:
  ImuPreintegration p_;
  Eigen::Vector3d g_;
  Matrix9 sqrt_info_;
  Eigen::Quaterniond dq_;
};

class BiasWalkFunctor {
 public:
  BiasWalkFunctor(const ImuNoise& n, double dt) {
    const double s = std::sqrt(dt);
    w_.head<3>().setConstant(1.0 / (n.gyro_random_walk * s));
    w_.tail<3>().setConstant(1.0 / (n.accel_random_walk * s));
  }
  template <typename T>
  bool operator()(const T* b_i, const T* b_j, T* residual) const {
    for (int k = 0; k < 6; ++k) residual[k] = T(w_[k]) * (b_j[k] - b_i[k]);
    return true;
  }

 private:
  Eigen::Matrix<double, 6, 1> w_;
};

}  // namespace

const params::Schema<ImuNoise>& ImuNoiseSchema() {
  using N = ImuNoise;
  using params::AboveUpTo;
  static const params::Schema<N> s =
      params::Schema<N>("imu_noise",
                        "The IMU's continuous-time noise (Kalibr's model): the "
                        "preintegration's covariance.")
          .Number("gyro_noise_density", &N::gyro_noise_density, "rad/s/sqrt(Hz)",
                  AboveUpTo(0.0, 1.0), "white noise of the gyro")
          .Number("accel_noise_density", &N::accel_noise_density, "m/s^2/sqrt(Hz)",
                  AboveUpTo(0.0, 10.0), "white noise of the accelerometer")
          .Number("gyro_random_walk", &N::gyro_random_walk, "rad/s^2/sqrt(Hz)", AboveUpTo(0.0, 1.0),
                  "the gyro bias's random walk")
          .Number("accel_random_walk", &N::accel_random_walk, "m/s^3/sqrt(Hz)",
                  AboveUpTo(0.0, 10.0), "the accelerometer bias's random walk");
  return s;
}

void ValidateImuNoise(const ImuNoise& n) { ImuNoiseSchema().Validate(n); }

ImuPreintegration::ImuPreintegration(const ImuBias& bias, const ImuNoise& noise)
    : bias_(bias), noise_(noise) {
  ValidateImuNoise(noise);
}

void ImuPreintegration::Integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                                  double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("ImuPreintegration::Integrate: dt_s = " + params::Shortest(dt_s) +
                                " must be finite and > 0");
  }
  if (!gyro.allFinite() || !accel.allFinite()) {
    throw std::invalid_argument("ImuPreintegration::Integrate: a non-finite IMU sample");
  }
  const Eigen::Vector3d w = gyro - bias_.gyro, a = accel - bias_.accel;
  const double dt = dt_s, dt2 = dt_s * dt_s;
  const Eigen::Vector3d theta = w * dt;
  const Eigen::Matrix3d dRk = SO3::Exp(theta).Matrix();
  const Eigen::Matrix3d Jr = SO3::Jr(theta);
  const Eigen::Matrix3d ax = SO3::Hat(a);
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();

  // Noise propagation (Eq. 62-63): A, B, C of the header, on (dphi, dv, dp).
  Matrix9 A = Matrix9::Identity();
  A.block<3, 3>(0, 0) = dRk.transpose();
  A.block<3, 3>(3, 0) = -dR_ * ax * dt;
  A.block<3, 3>(6, 0) = -0.5 * dR_ * ax * dt2;
  A.block<3, 3>(6, 3) = I * dt;
  Eigen::Matrix<double, 9, 3> B = Eigen::Matrix<double, 9, 3>::Zero();
  Eigen::Matrix<double, 9, 3> C = Eigen::Matrix<double, 9, 3>::Zero();
  B.block<3, 3>(0, 0) = Jr * dt;
  C.block<3, 3>(3, 0) = dR_ * dt;
  C.block<3, 3>(6, 0) = 0.5 * dR_ * dt2;
  const double qg = noise_.gyro_noise_density * noise_.gyro_noise_density / dt;
  const double qa = noise_.accel_noise_density * noise_.accel_noise_density / dt;
  cov_ = A * cov_ * A.transpose() + qg * B * B.transpose() + qa * C * C.transpose();

  // Bias Jacobians (appendix B), with the values before this sample's update.
  dp_dba_ += dv_dba_ * dt - 0.5 * dR_ * dt2;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dR_ * ax * dR_dbg_ * dt2;
  dv_dba_ -= dR_ * dt;
  dv_dbg_ -= dR_ * ax * dR_dbg_ * dt;
  dR_dbg_ = dRk.transpose() * dR_dbg_ - Jr * dt;

  // The deltas (Eq. 33-35, iterative).
  dp_ += dv_ * dt + 0.5 * dR_ * a * dt2;
  dv_ += dR_ * a * dt;
  dR_ = SO3(Eigen::Matrix3d(dR_ * dRk)).Matrix();  // re-orthonormalized
  dt_ += dt;
}

Eigen::Matrix3d ImuPreintegration::CorrectedDeltaR(const ImuBias& b) const {
  return dR_ * SO3::Exp(dR_dbg_ * (b.gyro - bias_.gyro)).Matrix();
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaV(const ImuBias& b) const {
  return dv_ + dv_dbg_ * (b.gyro - bias_.gyro) + dv_dba_ * (b.accel - bias_.accel);
}

Eigen::Vector3d ImuPreintegration::CorrectedDeltaP(const ImuBias& b) const {
  return dp_ + dp_dbg_ * (b.gyro - bias_.gyro) + dp_dba_ * (b.accel - bias_.accel);
}

NavState ImuPreintegration::Predict(const NavState& s, const Eigen::Vector3d& g) const {
  const Eigen::Matrix3d Ri = s.pose.rotation().Matrix();
  const Eigen::Vector3d& pi = s.pose.translation();
  NavState out;
  out.bias = s.bias;
  out.velocity = s.velocity + g * dt_ + Ri * CorrectedDeltaV(s.bias);
  const Eigen::Vector3d pj =
      pi + s.velocity * dt_ + 0.5 * g * dt_ * dt_ + Ri * CorrectedDeltaP(s.bias);
  out.pose = opt::SE3(SO3(Eigen::Matrix3d(Ri * CorrectedDeltaR(s.bias))), pj);
  return out;
}

Eigen::Matrix<double, 9, 1> ImuPreintegration::Residual(const NavState& i, const NavState& j,
                                                        const Eigen::Vector3d& g) const {
  const Eigen::Matrix3d RiT = i.pose.rotation().Matrix().transpose();
  const Eigen::Matrix3d Rj = j.pose.rotation().Matrix();
  Eigen::Matrix<double, 9, 1> r;
  r.head<3>() = SO3(Eigen::Matrix3d(CorrectedDeltaR(i.bias).transpose() * RiT * Rj)).Log();
  r.segment<3>(3) = RiT * (j.velocity - i.velocity - g * dt_) - CorrectedDeltaV(i.bias);
  r.tail<3>() =
      RiT * (j.pose.translation() - i.pose.translation() - i.velocity * dt_ - 0.5 * g * dt_ * dt_) -
      CorrectedDeltaP(i.bias);
  return r;
}

ceres::CostFunction* MakeImuFactor(const ImuPreintegration& p, const Eigen::Vector3d& g) {
  if (!(p.dt() > 0.0)) throw std::invalid_argument("MakeImuFactor: no IMU sample integrated");
  return new ceres::AutoDiffCostFunction<ImuFactorFunctor, 9, 7, 3, 6, 7, 3, 6>(
      new ImuFactorFunctor(p, g));
}

ceres::CostFunction* MakeBiasRandomWalkFactor(const ImuNoise& noise, double dt_s) {
  ValidateImuNoise(noise);
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) {
    throw std::invalid_argument("MakeBiasRandomWalkFactor: dt_s = " + params::Shortest(dt_s) +
                                " must be finite and > 0");
  }
  return new ceres::AutoDiffCostFunction<BiasWalkFunctor, 6, 6, 6>(
      new BiasWalkFunctor(noise, dt_s));
}

Eigen::Matrix<double, 9, 1> WhitenedImuResidual(const ImuPreintegration& p,
                                                const Eigen::Vector3d& g, const NavState& i,
                                                const NavState& j) {
  const ImuFactorFunctor f(p, g);
  double pi[7], pj[7], bi[6], bj[6];
  opt::SE3PoseToParameters(i.pose, pi);
  opt::SE3PoseToParameters(j.pose, pj);
  for (int k = 0; k < 3; ++k) {
    bi[k] = i.bias.gyro[k];
    bi[k + 3] = i.bias.accel[k];
    bj[k] = j.bias.gyro[k];
    bj[k + 3] = j.bias.accel[k];
  }
  Eigen::Matrix<double, 9, 1> r;
  f(pi, i.velocity.data(), bi, pj, j.velocity.data(), bj, r.data());
  return r;
}

}  // namespace strnav::estimation
