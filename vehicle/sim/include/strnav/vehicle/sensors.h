// Sensor models of the simulator: wheel encoders (+ the wheel odometry integrated
// from them), IMU, 2D and 3D LiDAR, GPS. Each has a rate, a mounting pose in the base
// frame and its noise, and draws all its randomness from its own std::mt19937_64,
// seeded with SensorSeed(scenario seed, sensor) so that runs are reproducible.
//
// Frames: base_link is the rear-axle midpoint on the ground, x forward, y left, z up.
// The plant is planar: the base never rolls or pitches, and its height is 0.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strnav/common/messages.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/world.h"

namespace strnav::vehicle {

/// The pose of a sensor in the base frame.
struct Mount {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  /// Rotation Rz(yaw) Ry(pitch) Rx(roll) (the ROS fixed-axis roll-pitch-yaw), then
  /// the translation (x, y, z).
  Eigen::Isometry3d T_base_sensor() const;
};

/// Which sensor a seed is for (the values are part of the seed derivation).
enum class SensorId : std::uint64_t {
  kEncoders = 1,
  kImu = 2,
  kLidar2d = 3,
  kLidar3d = 4,
  kGps = 5,
  kFeedback = 6
};

/// A sensor's seed: SplitMix64 (Steele et al. 2014) of seed + id * 2^32, so every
/// sensor has its own stream and changing one sensor leaves the others unchanged.
std::uint64_t SensorSeed(std::uint64_t scenario_seed, SensorId id);

// ---- parameters -------------------------------------------------------------------

struct EncoderParams {
  bool enabled = false;
  double rate_hz = 50.0;
  double speed_sigma_mps = 0.01;   ///< white noise on the measured speed
  double steer_sigma_rad = 0.002;  ///< white noise on the measured steering angle
};

/// Continuous-time noise densities, the convention of Kalibr and most IMU data
/// sheets: per sample the white noise has sigma = density * sqrt(rate_hz), and the
/// bias does a random walk b_k = b_{k-1} + random_walk / sqrt(rate_hz) * N(0, 1).
struct ImuParams {
  bool enabled = false;
  double rate_hz = 200.0;
  Mount mount;
  double gyro_noise_density = 1.7e-4;   ///< rad/s/sqrt(Hz)
  double gyro_random_walk = 2.0e-5;     ///< rad/s^2/sqrt(Hz)
  double accel_noise_density = 2.0e-3;  ///< m/s^2/sqrt(Hz)
  double accel_random_walk = 3.0e-3;    ///< m/s^3/sqrt(Hz)
  double gravity_mps2 = 9.80665;
};

/// A spinning LiDAR: `rings` beams at elevations evenly spread over
/// [min_elevation_rad, max_elevation_rad] (ring 0 the lowest), turning
/// counter-clockwise at rate_hz. Column k of a sweep has azimuth
/// azimuth_min + k * resolution_rad (azimuth_min = -fov/2, or -pi for a full turn) and
/// is measured at time sweep_start + k * time_increment, time_increment = 1 /
/// (rate_hz * 2 pi / resolution_rad): a moving sensor sees the motion distortion. A
/// 2D LiDAR is the one-ring case (elevation 0: the sensor's horizontal plane).
struct LidarParams {
  bool enabled = false;
  double rate_hz = 10.0;
  Mount mount;
  int rings = 1;
  double min_elevation_rad = 0.0, max_elevation_rad = 0.0;
  double fov_rad = 2.0 * M_PI;           ///< horizontal field of view
  double resolution_rad = M_PI / 180.0;  ///< horizontal angle between columns
  double min_range_m = 0.1, max_range_m = 30.0;
  double range_sigma_m = 0.01;  ///< Gaussian noise on each range
  int columns() const;          ///< columns per sweep
  bool full_turn() const;       ///< fov covers 2 pi: no duplicate last column
  double azimuth_min_rad() const;
  double time_increment_s() const;
};

/// GPS fixes from the antenna's true position plus white noise, converted to
/// latitude/longitude with the local tangent-plane (equirectangular) approximation
/// around the world origin's geodetic position: lat = lat0 + y / R, lon = lon0 + x /
/// (R cos lat0), R = 6378137 m (WGS-84 equatorial radius); good to ~1e-6 over a few km.
struct GpsParams {
  bool enabled = false;
  double rate_hz = 5.0;
  Mount mount;                    ///< the antenna (only the position matters)
  double position_sigma_m = 0.5;  ///< horizontal, per axis
  double altitude_sigma_m = 1.0;
  double origin_latitude_deg = 48.137, origin_longitude_deg = 11.575, origin_altitude_m = 520.0;
};

struct SensorSuite {
  EncoderParams encoders;
  ImuParams imu;
  LidarParams lidar_2d;
  LidarParams lidar_3d;
  GpsParams gps;
  double ground_truth_rate_hz = 100.0;  ///< ground-truth pose messages
};

// ---- messages (times in seconds of simulation time) -------------------------------
// The sensors make the common messages (strnav/common/messages.h) in the frames of
// bag_layout.h; two are the simulator's own:

/// What the wheel encoders measure (the layout of bag_layout.h's JointState).
struct EncoderMsg {
  double t_s = 0.0;
  double speed_mps = 0.0;  ///< rear-axle speed
  double steer_rad = 0.0;  ///< road-wheel angle
};

struct GroundTruthMsg {
  double t_s = 0.0;
  PlantState state;  ///< the true state (world frame), its t_s set to t_s
};

// ---- models -----------------------------------------------------------------------

class EncoderModel {
 public:
  EncoderModel(const EncoderParams& params, std::uint64_t seed);
  EncoderMsg Measure(double t_s, const PlantState& truth);

 private:
  EncoderParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_;
};

/// Integrates encoder messages with the kinematic bicycle of the nominal vehicle
/// (KinematicStep, each measurement held until the next): what a robot's wheel
/// odometry does.
class WheelOdometry {
 public:
  explicit WheelOdometry(const AckermannParams& nominal) : p_(nominal) {}
  void Reset() { *this = WheelOdometry(p_); }
  /// The pose of base_link in odom and its twist (forward speed, yaw rate) at m.t_s.
  msg::Odometry Update(const EncoderMsg& m);

 private:
  AckermannParams p_;
  Pose2 pose_;
  double t_s_ = 0.0;
  bool started_ = false;
  double v_ = 0.0, steer_ = 0.0;
};

/// Gyro and accelerometer of a planar plant: omega_b = (0, 0, r); the specific force
/// at the mount point p is f = a_base + alpha x p + omega x (omega x p) - g_world
/// (rigid-body kinematics, the lever arm handled), with a_base = (accel_x, accel_y,
/// 0) from PlantState, alpha = (0, 0, dr/dt), g_world = (0, 0, -g); both are rotated
/// into the IMU frame, then bias and white noise are added (ImuParams). The simulator
/// passes the step's mean acceleration and yaw acceleration: under the ideal profile
/// (instant speed and steering changes) a speed step dv reads dv / dt for one sample
/// and a steering step adds (dr / dt) x the lever arm; actuator lags smooth both.
class ImuModel {
 public:
  ImuModel(const ImuParams& params, std::uint64_t seed);
  msg::Imu Measure(double t_s, const PlantState& truth, double yaw_accel_radps2);
  const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias() const { return accel_bias_; }

 private:
  ImuParams p_;
  Eigen::Isometry3d T_base_imu_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
};

class GpsModel {
 public:
  GpsModel(const GpsParams& params, std::uint64_t seed);
  /// A fix (status 0, GPS) with its diagonal covariance (position_sigma_m^2 east and
  /// north, altitude_sigma_m^2 up).
  msg::GpsFix Measure(double t_s, const PlantState& truth);

 private:
  GpsParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_;
};

/// One sweep's measurements: range_m[column * rings + ring] (+inf: no return).
struct LidarSweep {
  double t_s = 0.0;      ///< time of column 0
  double end_t_s = 0.0;  ///< time of the last column
  std::vector<float> range_m, intensity;
};

/// A spinning LiDAR (LidarParams). Ray directions are precomputed in the base frame;
/// each column is cast from the base pose interpolated at the column's own time, so
/// the per-point times and the motion distortion are those of a real spinning sensor.
/// A column is cast as one fan (Scene::CastFan) when the mount has no roll or pitch.
class LidarModel {
 public:
  LidarModel(const LidarParams& params, std::uint64_t seed);
  void Reset();
  /// Casts every column whose time falls in [t0_s, t1_s), with the base pose linearly
  /// interpolated between pose0 (at t0_s) and pose1 (at t1_s); calls `done` with
  /// each sweep that completes. No allocation after the first sweep.
  void Advance(const Scene& scene, double t0_s, const Pose2& pose0, double t1_s, const Pose2& pose1,
               const std::function<void(const LidarSweep&)>& done);
  /// Ring 0 as a scan in `frame_id`, stamped at the sweep's start.
  msg::LaserScan MakeScan(const LidarSweep& sweep, const char* frame_id) const;
  /// The returns in `frame_id`, each at range r along its direction in the sensor frame,
  /// with intensity, ring and time; stamped at the sweep's start.
  void MakeCloud(const LidarSweep& sweep, const char* frame_id, msg::PointCloud* cloud) const;
  const LidarParams& params() const { return p_; }
  /// Unit direction of (column, ring) in the sensor frame.
  const Eigen::Vector3f& direction(int column, int ring) const {
    return dir_sensor_[static_cast<size_t>(column) * p_.rings + ring];
  }

 private:
  LidarParams p_;
  Eigen::Isometry3d T_base_sensor_;
  std::vector<Eigen::Vector3f> dir_sensor_;
  std::vector<Eigen::Vector3d> dir_base_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> n_;
  long sweep_ = 0;
  int column_ = 0;
  LidarSweep current_;
  AgentSnapshot agents_;
  std::vector<Eigen::Vector3d> dirs_world_;  // one column's rays
  std::vector<RayHit> hits_;
};

}  // namespace strnav::vehicle
