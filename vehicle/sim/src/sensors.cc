#include "strnav/vehicle/sensors.h"

#include <algorithm>
#include <cmath>

#include "strnav/vehicle/bag_layout.h"
#include "strnav/vehicle/models.h"

namespace strnav::vehicle {

Eigen::Isometry3d Mount::T_base_sensor() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x_m, y_m, z_m);
  return T;
}

std::uint64_t SensorSeed(std::uint64_t scenario_seed, SensorId id) {
  // SplitMix64 finalizer (Steele, Lea & Flood, OOPSLA 2014).
  std::uint64_t z = scenario_seed + (static_cast<std::uint64_t>(id) << 32) + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// ---- LidarParams ------------------------------------------------------------------

namespace {
int ColumnsPerTurn(const LidarParams& p) {
  return std::max(1, static_cast<int>(std::lround(2.0 * M_PI / p.resolution_rad)));
}
}  // namespace

bool LidarParams::full_turn() const { return fov_rad >= 2.0 * M_PI - 1e-9; }

int LidarParams::columns() const {
  if (full_turn()) return ColumnsPerTurn(*this);
  return static_cast<int>(std::floor(fov_rad / resolution_rad + 1e-9)) + 1;
}

double LidarParams::azimuth_min_rad() const { return full_turn() ? -M_PI : -0.5 * fov_rad; }

double LidarParams::time_increment_s() const { return 1.0 / (rate_hz * ColumnsPerTurn(*this)); }

// ---- encoders and odometry --------------------------------------------------------

EncoderModel::EncoderModel(const EncoderParams& params, std::uint64_t seed)
    : p_(params), rng_(seed) {}

EncoderMsg EncoderModel::Measure(double t_s, const PlantState& s) {
  EncoderMsg m;
  m.t_s = t_s;
  m.speed_mps = s.v_mps + p_.speed_sigma_mps * n_(rng_);
  m.steer_rad = s.steer_rad + p_.steer_sigma_rad * n_(rng_);
  return m;
}

msg::Odometry WheelOdometry::Update(const EncoderMsg& m) {
  if (started_) {
    // The new measurement acts over the interval since the previous one.
    pose_ = KinematicStep(p_, pose_, m.speed_mps, m.steer_rad, m.t_s - t_s_);
  }
  started_ = true;
  v_ = m.speed_mps;
  steer_ = m.steer_rad;
  t_s_ = m.t_s;
  msg::Odometry o;
  o.header = {m.t_s, bag::kOdomFrame};
  o.child_frame_id = bag::kBaseFrame;
  o.T_frame_child = msg::PlanarPose(pose_.x_m, pose_.y_m, pose_.yaw_rad);
  o.linear_velocity_mps.x() = v_;
  o.angular_velocity_radps.z() = YawRateFromSteering(p_, v_, steer_);
  return o;
}

// ---- IMU --------------------------------------------------------------------------

ImuModel::ImuModel(const ImuParams& params, std::uint64_t seed)
    : p_(params), T_base_imu_(params.mount.T_base_sensor()), rng_(seed) {}

msg::Imu ImuModel::Measure(double t_s, const PlantState& s, double yaw_accel_radps2) {
  const Eigen::Vector3d omega(0.0, 0.0, s.yaw_rate_radps);
  const Eigen::Vector3d alpha(0.0, 0.0, yaw_accel_radps2);
  const Eigen::Vector3d p = T_base_imu_.translation();
  // Rigid body: a_p = a_o + alpha x p + omega x (omega x p); specific force f = a - g.
  const Eigen::Vector3d a_p = Eigen::Vector3d(s.accel_x_mps2, s.accel_y_mps2, 0.0) +
                              alpha.cross(p) + omega.cross(omega.cross(p));
  const Eigen::Vector3d f_base = a_p + Eigen::Vector3d(0.0, 0.0, p_.gravity_mps2);
  const Eigen::Matrix3d R_imu_base = T_base_imu_.linear().transpose();
  const double sqrt_rate = std::sqrt(p_.rate_hz);
  auto gauss3 = [this] { return Eigen::Vector3d(n_(rng_), n_(rng_), n_(rng_)); };
  // Discrete-time noise from the densities (Kalibr's IMU noise model).
  gyro_bias_ += (p_.gyro_random_walk / sqrt_rate) * gauss3();
  accel_bias_ += (p_.accel_random_walk / sqrt_rate) * gauss3();
  msg::Imu m;
  m.header = {t_s, bag::kImuFrame};
  m.angular_velocity_radps =
      R_imu_base * omega + gyro_bias_ + (p_.gyro_noise_density * sqrt_rate) * gauss3();
  m.linear_acceleration_mps2 =
      R_imu_base * f_base + accel_bias_ + (p_.accel_noise_density * sqrt_rate) * gauss3();
  return m;
}

// ---- GPS --------------------------------------------------------------------------

GpsModel::GpsModel(const GpsParams& params, std::uint64_t seed) : p_(params), rng_(seed) {}

msg::GpsFix GpsModel::Measure(double t_s, const PlantState& s) {
  const double c = std::cos(s.pose.yaw_rad), sn = std::sin(s.pose.yaw_rad);
  const Mount& m = p_.mount;
  const Eigen::Vector3d fix(s.pose.x_m + c * m.x_m - sn * m.y_m + p_.position_sigma_m * n_(rng_),
                            s.pose.y_m + sn * m.x_m + c * m.y_m + p_.position_sigma_m * n_(rng_),
                            m.z_m + p_.altitude_sigma_m * n_(rng_));
  msg::GpsFix g;
  g.header = {t_s, bag::kGpsFrame};
  g.status = 0;   // a fix
  g.service = 1;  // GPS
  constexpr double kEarthRadiusM = 6378137.0, kDeg = M_PI / 180.0;
  const double lat0 = p_.origin_latitude_deg * kDeg;
  g.latitude_deg = p_.origin_latitude_deg + fix.y() / kEarthRadiusM / kDeg;
  g.longitude_deg = p_.origin_longitude_deg + fix.x() / (kEarthRadiusM * std::cos(lat0)) / kDeg;
  g.altitude_m = p_.origin_altitude_m + fix.z();
  const double h = p_.position_sigma_m * p_.position_sigma_m;
  g.position_covariance_m2.diagonal() << h, h, p_.altitude_sigma_m * p_.altitude_sigma_m;
  g.position_covariance_type = 2;  // diagonal known
  return g;
}

// ---- LiDAR ------------------------------------------------------------------------

LidarModel::LidarModel(const LidarParams& params, std::uint64_t seed)
    : p_(params), T_base_sensor_(params.mount.T_base_sensor()), rng_(seed) {
  const int cols = p_.columns(), rings = std::max(1, p_.rings);
  p_.rings = rings;
  dir_sensor_.resize(static_cast<size_t>(cols) * rings);
  dir_base_.resize(dir_sensor_.size());
  for (int c = 0; c < cols; ++c) {
    const double az = p_.azimuth_min_rad() + c * p_.resolution_rad;
    for (int r = 0; r < rings; ++r) {
      const double el = rings == 1
                            ? p_.min_elevation_rad
                            : p_.min_elevation_rad +
                                  r * (p_.max_elevation_rad - p_.min_elevation_rad) / (rings - 1);
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      dir_sensor_[static_cast<size_t>(c) * rings + r] = d.cast<float>();
      dir_base_[static_cast<size_t>(c) * rings + r] = T_base_sensor_.linear() * d;
    }
  }
  Reset();
}

void LidarModel::Reset() {
  sweep_ = 0;
  column_ = 0;
  current_.range_m.assign(dir_sensor_.size(), std::numeric_limits<float>::infinity());
  dirs_world_.resize(p_.rings);
  hits_.resize(p_.rings);
  current_.intensity.assign(dir_sensor_.size(), 0.0f);
}

void LidarModel::Advance(const Scene& scene, double t0, const Pose2& pose0, double t1,
                         const Pose2& pose1, const std::function<void(const LidarSweep&)>& done) {
  const int cols = p_.columns(), rings = p_.rings;
  const double dti = p_.time_increment_s();
  const Eigen::Vector3d tb = T_base_sensor_.translation();
  const float inf = std::numeric_limits<float>::infinity();
  for (;;) {
    const double tc = static_cast<double>(sweep_) / p_.rate_hz + column_ * dti;
    if (tc >= t1 - 1e-9) return;
    const double a = t1 > t0 ? std::clamp((tc - t0) / (t1 - t0), 0.0, 1.0) : 1.0;
    const double x = pose0.x_m + a * (pose1.x_m - pose0.x_m);
    const double y = pose0.y_m + a * (pose1.y_m - pose0.y_m);
    const double yaw = pose0.yaw_rad + a * (pose1.yaw_rad - pose0.yaw_rad);
    const double c = std::cos(yaw), s = std::sin(yaw);
    const Eigen::Vector3d origin(x + c * tb.x() - s * tb.y(), y + s * tb.x() + c * tb.y(), tb.z());
    if (column_ == 0) current_.t_s = tc;
    scene.AgentPositions(tc, &agents_);
    const size_t base = static_cast<size_t>(column_) * rings;
    for (int r = 0; r < rings; ++r) {
      const Eigen::Vector3d& db = dir_base_[base + r];
      dirs_world_[r] = Eigen::Vector3d(c * db.x() - s * db.y(), s * db.x() + c * db.y(), db.z());
    }
    scene.CastFan(origin, dirs_world_.data(), rings, p_.max_range_m, agents_, hits_.data());
    for (int r = 0; r < rings; ++r) {
      const RayHit& hit = hits_[r];
      float range = inf;
      if (hit.kind != HitKind::kNone) {
        const double noisy = hit.range_m + p_.range_sigma_m * n_(rng_);
        if (noisy >= p_.min_range_m && noisy <= p_.max_range_m) range = static_cast<float>(noisy);
      }
      current_.range_m[base + r] = range;
      current_.intensity[base + r] = range < inf ? hit.reflectivity : 0.0f;
    }
    if (++column_ == cols) {
      current_.end_t_s = tc;
      done(current_);
      ++sweep_;
      column_ = 0;
    }
  }
}

msg::LaserScan LidarModel::MakeScan(const LidarSweep& sweep, const char* frame_id) const {
  msg::LaserScan m;
  m.header = {sweep.t_s, frame_id};
  m.angle_min_rad = p_.azimuth_min_rad();
  m.angle_increment_rad = p_.resolution_rad;
  m.angle_max_rad = m.angle_min_rad + m.angle_increment_rad * (p_.columns() - 1);
  m.time_increment_s = p_.time_increment_s();
  m.scan_time_s = 1.0 / p_.rate_hz;
  m.range_min_m = p_.min_range_m;
  m.range_max_m = p_.max_range_m;
  const int cols = p_.columns();
  m.ranges_m.resize(cols);
  m.intensities.resize(cols);
  for (int c = 0; c < cols; ++c) {
    m.ranges_m[c] = sweep.range_m[static_cast<size_t>(c) * p_.rings];
    m.intensities[c] = sweep.intensity[static_cast<size_t>(c) * p_.rings];
  }
  return m;
}

void LidarModel::MakeCloud(const LidarSweep& sweep, const char* frame_id,
                           msg::PointCloud* cloud) const {
  cloud->header.stamp_s = sweep.t_s;
  cloud->header.frame_id = frame_id;
  cloud->has_intensity = cloud->has_ring = cloud->has_time = true;
  cloud->points.clear();
  const int cols = p_.columns(), rings = p_.rings;
  const double dti = p_.time_increment_s();
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rings; ++r) {
      const size_t k = static_cast<size_t>(c) * rings + r;
      const float range = sweep.range_m[k];
      if (!std::isfinite(range)) continue;
      const Eigen::Vector3f q = range * dir_sensor_[k];
      cloud->points.push_back({q.x(), q.y(), q.z(), sweep.intensity[k],
                               static_cast<std::uint16_t>(r), static_cast<float>(c * dti)});
    }
  }
}

}  // namespace strnav::vehicle
