#include "strnav/estimation/ekf.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>

namespace strnav::estimation {
namespace {

double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

bool IsAngle(int i) { return i == kRoll || i == kPitch || i == kYaw; }

// The transfer function of robot_localization's ekf.cpp: x' = F(x) x.
EkfMatrix Transfer(const EkfVector& x, double dt) {
  const double sr = std::sin(x(kRoll)), cr = std::cos(x(kRoll));
  const double sp = std::sin(x(kPitch)), cp = std::cos(x(kPitch));
  const double sy = std::sin(x(kYaw)), cy = std::cos(x(kYaw));
  const double tp = sp / cp, cpi = 1.0 / cp;
  EkfMatrix F = EkfMatrix::Identity();
  Eigen::Matrix3d R;  // body -> world, Rz(yaw) Ry(pitch) Rx(roll)
  R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,  //
      sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,   //
      -sp, cp * sr, cp * cr;
  F.block<3, 3>(kX, kVx) = R * dt;
  F.block<3, 3>(kX, kAx) = 0.5 * R * dt * dt;
  // Euler angle rates from body rates.
  F(kRoll, kVroll) = dt;
  F(kRoll, kVpitch) = sr * tp * dt;
  F(kRoll, kVyaw) = cr * tp * dt;
  F(kPitch, kVpitch) = cr * dt;
  F(kPitch, kVyaw) = -sr * dt;
  F(kYaw, kVpitch) = sr * cpi * dt;
  F(kYaw, kVyaw) = cr * cpi * dt;
  F.block<3, 3>(kVx, kAx) = Eigen::Matrix3d::Identity() * dt;
  return F;
}

EkfVector Propagate(const EkfVector& x, double dt) { return Transfer(x, dt) * x; }

constexpr int k2dFixed[] = {kZ, kRoll, kPitch, kVz, kVroll, kVpitch, kAz};

}  // namespace

Ekf::Ekf(const EkfOptions& options) : options_(options), P_(options.initial_covariance) {}

void Ekf::Enforce2d() {
  if (!options_.two_d_mode) return;
  for (int i : k2dFixed) {
    x_(i) = 0.0;
    P_.row(i).setZero();
    P_.col(i).setZero();
    P_(i, i) = 1e-9;
  }
}

void Ekf::Predict(double dt) {
  // The Jacobian of f(x) = F(x) x by central differences (f is smooth; this keeps
  // the model in one place).
  EkfMatrix J;
  for (int k = 0; k < kEkfStateSize; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(x_(k)));
    EkfVector a = x_, b = x_;
    a(k) += h;
    b(k) -= h;
    J.col(k) = (Propagate(a, dt) - Propagate(b, dt)) / (2.0 * h);
  }
  x_ = Propagate(x_, dt);
  for (int i : {kRoll, kPitch, kYaw}) x_(i) = Wrap(x_(i));
  P_ = J * P_ * J.transpose() + options_.process_noise * dt;
  Enforce2d();
}

void Ekf::PredictTo(double t_s) {
  if (!initialized_ || t_s <= t_s_) return;
  Predict(t_s - t_s_);
  t_s_ = t_s;
}

bool Ekf::Process(const EkfMeasurement& m) {
  std::vector<int> idx;
  for (int i = 0; i < kEkfStateSize; ++i) {
    const bool fixed = options_.two_d_mode &&
                       std::find(std::begin(k2dFixed), std::end(k2dFixed), i) != std::end(k2dFixed);
    if (m.mask[i] && !fixed && std::isfinite(m.z(i))) idx.push_back(i);
  }
  if (!initialized_) {
    for (int i : idx) {
      x_(i) = m.z(i);
      P_(i, i) = std::max(std::abs(m.R(i, i)), 1e-9);
    }
    initialized_ = true;
    t_s_ = m.t_s;
    Enforce2d();
    return true;
  }
  if (m.t_s > t_s_) {
    Predict(m.t_s - t_s_);
    t_s_ = m.t_s;
  }
  if (idx.empty()) return true;
  const int n = static_cast<int>(idx.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, kEkfStateSize), R(n, n);
  Eigen::VectorXd y(n);
  for (int a = 0; a < n; ++a) {
    H(a, idx[a]) = 1.0;
    y(a) = m.z(idx[a]) - x_(idx[a]);
    if (IsAngle(idx[a])) y(a) = Wrap(y(a));
    for (int b = 0; b < n; ++b) R(a, b) = m.R(idx[a], idx[b]);
    // As robot_localization: negative variances made positive, tiny ones 1e-9.
    R(a, a) = std::max(std::abs(R(a, a)), 1e-9);
  }
  const Eigen::MatrixXd PHt = P_ * H.transpose();
  const Eigen::MatrixXd S = H * PHt + R;
  const Eigen::MatrixXd S_inv = S.inverse();
  if (m.mahalanobis_threshold > 0.0 && std::sqrt(y.dot(S_inv * y)) > m.mahalanobis_threshold) {
    return false;
  }
  const Eigen::MatrixXd K = PHt * S_inv;
  x_ += K * y;
  for (int i : {kRoll, kPitch, kYaw}) x_(i) = Wrap(x_(i));
  // Joseph form: P = (I - K H) P (I - K H)^T + K R K^T.
  const EkfMatrix I_KH = EkfMatrix::Identity() - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();
  Enforce2d();
  return true;
}

Eigen::Isometry3d Ekf::Pose() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(x_(kYaw), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(x_(kPitch), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(x_(kRoll), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = x_.head<3>();
  return T;
}

namespace {

Eigen::Vector3d Rpy(const Eigen::Matrix3d& R) {
  // Rz(yaw) Ry(pitch) Rx(roll).
  return {std::atan2(R(2, 1), R(2, 2)), std::asin(std::clamp(-R(2, 0), -1.0, 1.0)),
          std::atan2(R(1, 0), R(0, 0))};
}

}  // namespace

void ApplyPoseModes(const EkfSensorConfig& s, const Eigen::Isometry3d& T_in, PoseModeState* st,
                    EkfMeasurement* m) {
  Eigen::Isometry3d T = T_in;
  if (s.relative) {
    if (!st->have_first) st->T_first = T, st->have_first = true;
    T = st->T_first.inverse() * T;
  }
  m->z.head<3>() = T.translation();
  m->z.segment<3>(kRoll) = Rpy(T.linear());
  if (!s.differential) return;
  EkfMask pose_mask{};
  for (int i = 0; i < 6; ++i) std::swap(pose_mask[i], m->mask[i]);
  if (st->have_prev && m->t_s > st->t_prev) {
    const double dt = m->t_s - st->t_prev;
    const Eigen::Isometry3d D = st->T_prev.inverse() * T;  // motion in the previous body
    const Eigen::Vector3d v = D.translation() / dt;
    const Eigen::Vector3d w =
        Eigen::AngleAxisd(D.linear()).angle() * Eigen::AngleAxisd(D.linear()).axis() / dt;
    for (int i = 0; i < 3; ++i) {
      if (pose_mask[i]) m->z(kVx + i) = v(i), m->mask[kVx + i] = true;
      if (pose_mask[3 + i]) m->z(kVroll + i) = w(i), m->mask[kVroll + i] = true;
    }
    const Eigen::Matrix<double, 6, 6> cov = m->R.topLeftCorner<6, 6>() * (2.0 / (dt * dt));
    for (int i = 0; i < 6; ++i) {
      if (pose_mask[i]) m->R(kVx + i, kVx + i) = cov(i, i);
    }
  }
  st->T_prev = T;
  st->t_prev = m->t_s;
  st->have_prev = true;
}

namespace {
void SetBlock(EkfMeasurement* m, int at, const Eigen::Vector3d& v, const Eigen::Matrix3d& cov) {
  m->z.segment<3>(at) = v;
  m->R.block<3, 3>(at, at) = cov;
}

// True when every value is finite and within kMaxEkfValue; else `why` says so.
template <typename V>
bool Sane(const V& v, std::string* why) {
  if (v.allFinite() && v.cwiseAbs().maxCoeff() <= kMaxEkfValue) return true;
  if (why) *why = "a non-finite or absurd value";
  return false;
}

EkfMeasurement SensorMeasurement(const EkfSensorConfig& s, size_t k, double t_s) {
  EkfMeasurement m;
  m.t_s = t_s;
  m.mask = s.mask;
  m.sensor = static_cast<int>(k);
  return m;
}
}  // namespace

EkfMeasurements::EkfMeasurements(const EkfConfig& config)
    : config_(config), modes_(config.sensors.size()) {}

std::optional<EkfMeasurement> EkfMeasurements::FromOdometry(size_t k, const msg::Odometry& o,
                                                            std::string* why) {
  const EkfSensorConfig& s = config_.sensors.at(k);
  Eigen::Matrix<double, 6 + 6 + 36 + 36, 1> v;
  v << o.T_frame_child.translation(), o.linear_velocity_mps, o.angular_velocity_radps,
      o.T_frame_child.linear().col(0),
      Eigen::Map<const Eigen::Matrix<double, 36, 1>>(o.pose_covariance.data()),
      Eigen::Map<const Eigen::Matrix<double, 36, 1>>(o.twist_covariance.data());
  if (!Sane(v, why)) return std::nullopt;
  const Eigen::Matrix3d Rm = s.T_base_sensor.linear();  // R_base_sensor
  EkfMeasurement m = SensorMeasurement(s, k, o.header.stamp_s);
  m.R.topLeftCorner<6, 6>() = o.pose_covariance;
  m.R.block<6, 6>(kVx, kVx) = o.twist_covariance;
  ApplyPoseModes(s, o.T_frame_child * s.T_base_sensor.inverse(), &modes_[k], &m);
  if (!s.differential) {
    m.z.segment<3>(kVx) = Rm * o.linear_velocity_mps;
    m.z.segment<3>(kVroll) = Rm * o.angular_velocity_radps;
  }
  m.mahalanobis_threshold = std::max(s.pose_rejection_threshold, s.twist_rejection_threshold);
  return m;
}

std::optional<EkfMeasurement> EkfMeasurements::FromImu(size_t k, const msg::Imu& i,
                                                       std::string* why) {
  const EkfSensorConfig& s = config_.sensors.at(k);
  Eigen::Matrix<double, 4 + 3 + 3 + 27, 1> v;
  v << i.orientation.coeffs(), i.angular_velocity_radps, i.linear_acceleration_mps2,
      Eigen::Map<const Eigen::Matrix<double, 9, 1>>(i.orientation_covariance.data()),
      Eigen::Map<const Eigen::Matrix<double, 9, 1>>(i.angular_velocity_covariance.data()),
      Eigen::Map<const Eigen::Matrix<double, 9, 1>>(i.linear_acceleration_covariance.data());
  if (!Sane(v, why)) return std::nullopt;
  const Eigen::Matrix3d Rm = s.T_base_sensor.linear();  // R_base_sensor
  EkfMeasurement m = SensorMeasurement(s, k, i.header.stamp_s);
  if (!i.has_orientation)
    for (int a = kRoll; a <= kYaw; ++a) m.mask[a] = false;
  // q_world_base = q_world_imu q_base_imu^-1 (the mount removed).
  const Eigen::Matrix3d R_world_imu = i.orientation.toRotationMatrix();
  m.R.block<3, 3>(kRoll, kRoll) = Rm * i.orientation_covariance * Rm.transpose();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_world_imu * Rm.transpose();
  ApplyPoseModes(s, T, &modes_[k], &m);
  SetBlock(&m, kVroll, Rm * i.angular_velocity_radps,
           Rm * i.angular_velocity_covariance * Rm.transpose());
  Eigen::Vector3d acc = i.linear_acceleration_mps2;
  if (s.remove_gravitational_acceleration && i.has_orientation) {
    acc -= R_world_imu.transpose() * Eigen::Vector3d(0.0, 0.0, config_.gravity_mps2);
  }
  SetBlock(&m, kAx, Rm * acc, Rm * i.linear_acceleration_covariance * Rm.transpose());
  m.mahalanobis_threshold = std::max({s.pose_rejection_threshold, s.twist_rejection_threshold,
                                      s.linear_acceleration_rejection_threshold});
  return m;
}

EkfLoop::EkfLoop(const EkfConfig& config) : config_(config), ekf_(config.options) {}

bool EkfLoop::Process(const EkfMeasurement& m) {
  if (!std::isfinite(m.t_s))
    throw std::invalid_argument("ekf: a measurement without a finite time");
  const double period = 1.0 / config_.frequency_hz;
  if (!started_) {
    tick_ = m.t_s;
    started_ = true;
  }
  if ((m.t_s - tick_) * config_.frequency_hz > kMaxEkfPeriods) {
    throw std::invalid_argument(
        "ekf: a measurement " + std::to_string(m.t_s - tick_) + " s after the filter's time, " +
        "more than " + std::to_string(static_cast<long>(kMaxEkfPeriods)) + " filter periods at " +
        std::to_string(config_.frequency_hz) + " Hz (a bad stamp?)");
  }
  // The filter's periodic loop: with no measurement for sensor_timeout, predict alone.
  while (tick_ + period <= m.t_s) {
    tick_ += period;
    if (ekf_.initialized() && tick_ - ekf_.time_s() > config_.sensor_timeout_s) {
      ekf_.PredictTo(tick_);
      ++timeout_predictions_;
    }
  }
  return ekf_.Process(m);
}

EkfRunResult RunEkfOnMeasurements(const std::vector<EkfMeasurement>& all, const EkfConfig& config) {
  EkfRunResult r;
  if (all.empty()) return r;
  for (const EkfMeasurement& m : all) {
    if (!std::isfinite(m.t_s))
      throw std::invalid_argument("ekf: a measurement without a finite time");
  }
  const double span_s = all.back().t_s - all.front().t_s;
  if (span_s * config.frequency_hz > kMaxEkfPeriods) {
    throw std::invalid_argument(
        "ekf: the measurements span " + std::to_string(span_s) + " s, more than " +
        std::to_string(static_cast<long>(kMaxEkfPeriods)) + " filter periods at " +
        std::to_string(config.frequency_hz) + " Hz (a bad stamp?)");
  }
  EkfLoop loop(config);
  for (const EkfMeasurement& m : all) {
    if (!loop.Process(m)) ++r.rejected;
    ++r.measurements;
    r.t_s.push_back(loop.ekf().time_s());
    r.poses.push_back(loop.ekf().Pose());
  }
  r.timeout_predictions = loop.timeout_predictions();
  r.final_state = loop.ekf().state();
  r.duration_s = all.back().t_s - all.front().t_s;
  return r;
}

}  // namespace strnav::estimation
