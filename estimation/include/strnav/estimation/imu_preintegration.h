// IMU preintegration on the manifold (Forster, Carlone, Dellaert & Scaramuzza, "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", IEEE T-RO 33(1), 2017), and its
// Ceres costs: the preintegrated IMU factor over (pose_i, v_i, b_i, pose_j, v_j, b_j) and
// the bias random walk between b_i and b_j.
//
// Conventions. World frame W with gravity g_W (e.g. (0, 0, -9.81): the accelerometer
// measures the specific force a - g, so +9.81 on z at rest). Body frame B = the IMU frame.
// A state is (R_WB, p_WB, v_WB, b = (b_g, b_a)); poses are opt::SE3 (R, p). In Ceres a pose
// is the SE3Manifold block [t, qx, qy, qz, qw], a velocity [vx, vy, vz], a bias
// [bgx, bgy, bgz, bax, bay, baz].
//
// Preintegration (Forster Eq. 33-35 in iterative form, Sec. V-A), with w~ = w - b_g,
// a~ = a - b_a held over each sample interval dt:
//   dp <- dp + dv dt + 1/2 dR a~ dt^2,  dv <- dv + dR a~ dt,  dR <- dR Exp(w~ dt).
// Noise propagation (Eq. 62-63, appendix A) on eta = (dphi, dv, dp) (this order):
//   eta <- A eta + B eta_gd + C eta_ad,
//   A = [dRk^T, 0, 0; -dR [a~]x dt, I, 0; -1/2 dR [a~]x dt^2, I dt, I],
//   B = [Jr(w~ dt) dt; 0; 0],  C = [0; dR dt; 1/2 dR dt^2],
//   Cov(eta_gd) = sigma_g^2 / dt I, Cov(eta_ad) = sigma_a^2 / dt I (sigma: the noise
//   densities, Kalibr's convention as in vehicle::ImuParams).
// Bias Jacobians (appendix B), updated with the deltas:
//   dR/dbg <- dRk^T dR/dbg - Jr(w~ dt) dt,
//   dv/dba <- dv/dba - dR dt,          dv/dbg <- dv/dbg - dR [a~]x dR/dbg dt,
//   dp/dba <- dp/dba + dv/dba dt - 1/2 dR dt^2,
//   dp/dbg <- dp/dbg + dv/dbg dt - 1/2 dR [a~]x dR/dbg dt^2   (dR/dbg before its update).
// First-order bias correction (Eq. 44), for b = b_lin + db:
//   dR(b) = dR Exp(dR/dbg db_g), dv(b) = dv + dv/dbg db_g + dv/dba db_a, dp(b) likewise.
// Residuals (Eq. 45), in this order (rotation, velocity, position; 9 rows):
//   r_R = Log(dR(b_i)^T R_i^T R_j),
//   r_v = R_i^T (v_j - v_i - g dt) - dv(b_i),
//   r_p = R_i^T (p_j - p_i - v_i dt - 1/2 g dt^2) - dp(b_i),
// whitened with the square root of the inverse of the propagated covariance. The bias
// random walk (Eq. 48): r_b = b_j - b_i, whitened with sigma_rw^2 * dt per axis.
#pragma once

#include <Eigen/Core>

#include "strnav/common/params.h"
#include "strnav/optimization/se3.h"

namespace ceres {
class CostFunction;
}

namespace strnav::estimation {

/// Continuous-time IMU noise densities (the units of vehicle::ImuParams).
struct ImuNoise {
  double gyro_noise_density = 1.7e-4;   ///< rad/s/sqrt(Hz)
  double accel_noise_density = 2.0e-3;  ///< m/s^2/sqrt(Hz)
  double gyro_random_walk = 2.0e-5;     ///< rad/s^2/sqrt(Hz)
  double accel_random_walk = 3.0e-3;    ///< m/s^3/sqrt(Hz)
};
/// Its keys (the LIO config's `imu_noise:`), units and ranges.
const params::Schema<ImuNoise>& ImuNoiseSchema();
/// Throws std::invalid_argument "imu_noise: key: what" for a density out of range.
void ValidateImuNoise(const ImuNoise& noise);

struct ImuBias {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2
};

/// A navigation state: the IMU pose in the world, its world velocity, the biases.
struct NavState {
  opt::SE3 pose;  ///< T_WB
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  ImuBias bias;
};

/// The preintegrated measurements between two times (Forster et al. 2017, Sec. V).
class ImuPreintegration {
 public:
  using Matrix9 = Eigen::Matrix<double, 9, 9>;

  /// Integrates at the linearization bias `bias` (held fixed: corrections to first
  /// order through the bias Jacobians). Throws as ValidateImuNoise.
  ImuPreintegration(const ImuBias& bias, const ImuNoise& noise);

  /// Adds one sample held over dt_s (> 0, else std::invalid_argument; non-finite values
  /// too): gyro (rad/s) and specific force (m/s^2) in the body frame.
  void Integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt_s);

  double dt() const { return dt_; }
  const Eigen::Matrix3d& delta_R() const { return dR_; }
  const Eigen::Vector3d& delta_v() const { return dv_; }
  const Eigen::Vector3d& delta_p() const { return dp_; }
  /// Covariance of (dphi, dv, dp).
  const Matrix9& covariance() const { return cov_; }
  const ImuBias& linearization_bias() const { return bias_; }
  const ImuNoise& noise() const { return noise_; }
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  /// The deltas corrected to first order for `bias` (Eq. 44).
  Eigen::Matrix3d CorrectedDeltaR(const ImuBias& bias) const;
  Eigen::Vector3d CorrectedDeltaV(const ImuBias& bias) const;
  Eigen::Vector3d CorrectedDeltaP(const ImuBias& bias) const;

  /// The state at the end from the state at the start (Eq. 38 with the corrected deltas;
  /// the bias is carried over).
  NavState Predict(const NavState& start, const Eigen::Vector3d& gravity_w) const;

  /// The 9 unwhitened residuals (r_R, r_v, r_p) of Eq. 45 at the states.
  Eigen::Matrix<double, 9, 1> Residual(const NavState& i, const NavState& j,
                                       const Eigen::Vector3d& gravity_w) const;

 private:
  ImuBias bias_;
  ImuNoise noise_;
  double dt_ = 0.0;
  Eigen::Matrix3d dR_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d dv_ = Eigen::Vector3d::Zero(), dp_ = Eigen::Vector3d::Zero();
  Matrix9 cov_ = Matrix9::Zero();
  Eigen::Matrix3d dR_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg_ = Eigen::Matrix3d::Zero(), dv_dba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg_ = Eigen::Matrix3d::Zero(), dp_dba_ = Eigen::Matrix3d::Zero();
};

/// The preintegrated IMU factor as a Ceres cost (9 residuals, whitened by the inverse
/// square root of covariance()): parameter blocks pose_i (7, SE3Manifold), v_i (3),
/// b_i (6), pose_j (7), v_j (3), b_j (6) (b_j is unused by Eq. 45 but kept so the block
/// layout matches the window). Automatic differentiation (exact Jacobians). The
/// preintegration is copied. Throws std::invalid_argument when dt() == 0 or the
/// covariance is not positive definite.
ceres::CostFunction* MakeImuFactor(const ImuPreintegration& preintegration,
                                   const Eigen::Vector3d& gravity_w);

/// The bias random walk between b_i and b_j over dt_s (6 residuals, parameter blocks
/// b_i, b_j): (b_j - b_i) / (sigma_rw sqrt(dt)) per axis. Throws std::invalid_argument
/// for dt_s <= 0.
ceres::CostFunction* MakeBiasRandomWalkFactor(const ImuNoise& noise, double dt_s);

/// The whitened 9-vector of MakeImuFactor evaluated in plain doubles (for tests and
/// diagnostics).
Eigen::Matrix<double, 9, 1> WhitenedImuResidual(const ImuPreintegration& preintegration,
                                                const Eigen::Vector3d& gravity_w, const NavState& i,
                                                const NavState& j);

}  // namespace strnav::estimation
