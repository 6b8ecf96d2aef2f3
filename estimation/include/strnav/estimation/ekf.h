// A 15-state EKF with robot_localization's motion model and measurement handling
// (T. Moore and D. Stouch, "A generalized extended Kalman filter implementation for
// the Robot Operating System", IAS-13, 2014), for offline runs on recorded data.
//
// State (robot_localization's order): x y z, roll pitch yaw (world frame), vx vy vz,
// vroll vpitch vyaw (body frame), ax ay az (body frame). Motion model: the
// omnidirectional constant-acceleration model of robot_localization's ekf.cpp
// (Moore 2014, Sec. III-A): p += R(rpy) (v dt + a dt^2 / 2), rpy += T(rpy) w dt,
// v += a dt; P = J P J^T + Q dt.
// Measurements select state variables with a boolean mask of 15 (the
// `<sensor>_config` arrays); update with the Joseph form, innovation angles wrapped,
// optional Mahalanobis gating (Moore 2014, Sec. III-B).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strnav/common/messages.h"

namespace strnav::estimation {

inline constexpr int kEkfStateSize = 15;
using EkfVector = Eigen::Matrix<double, kEkfStateSize, 1>;
using EkfMatrix = Eigen::Matrix<double, kEkfStateSize, kEkfStateSize>;
using EkfMask = std::array<bool, kEkfStateSize>;

enum EkfIndex : int {
  kX = 0,
  kY,
  kZ,
  kRoll,
  kPitch,
  kYaw,
  kVx,
  kVy,
  kVz,
  kVroll,
  kVpitch,
  kVyaw,
  kAx,
  kAy,
  kAz
};

/// A measurement of some state variables: `mask` selects them, `z` and `R` hold
/// values for all 15 (only the selected ones are read).
struct EkfMeasurement {
  double t_s = 0.0;
  EkfVector z = EkfVector::Zero();
  EkfMatrix R = EkfMatrix::Zero();
  EkfMask mask{};
  double mahalanobis_threshold = 0.0;  ///< <= 0: no gating
  int sensor = 0;                      ///< index into the sensor list, for statistics
};

struct EkfOptions {
  EkfMatrix process_noise = EkfMatrix::Identity() * 1e-3;  ///< Q (per second)
  EkfMatrix initial_covariance = EkfMatrix::Identity() * 1e-9;
  bool two_d_mode = false;  ///< z, roll, pitch and their rates/accel. held at 0
};

class Ekf {
 public:
  explicit Ekf(const EkfOptions& options);

  /// Processes one measurement (in time order; an older one is corrected without
  /// prediction, as robot_localization does). The first measurement initializes the
  /// selected variables. Returns false when gated out.
  bool Process(const EkfMeasurement& m);
  /// Predicts to t_s (no measurement); used for sensor timeouts.
  void PredictTo(double t_s);

  const EkfVector& state() const { return x_; }
  const EkfMatrix& covariance() const { return P_; }
  bool initialized() const { return initialized_; }
  double time_s() const { return t_s_; }
  /// T_world_base from the state.
  Eigen::Isometry3d Pose() const;

 private:
  void Predict(double dt);
  void Enforce2d();
  EkfOptions options_;
  EkfVector x_ = EkfVector::Zero();
  EkfMatrix P_;
  double t_s_ = 0.0;
  bool initialized_ = false;
};

/// A sensor of the configuration (robot_localization's odomN / imuN parameters).
struct EkfSensorConfig {
  enum class Kind { kOdometry, kImu } kind = Kind::kOdometry;
  std::string name;           ///< e.g. "odom0"
  std::string topic;          ///< the bag topic
  EkfMask mask{};             ///< `<name>_config`
  bool differential = false;  ///< pose variables fused as their rate of change
  bool relative = false;      ///< pose variables relative to the first measurement
  bool remove_gravitational_acceleration = false;
  double pose_rejection_threshold = 0.0;  ///< Mahalanobis; <= 0: none
  double twist_rejection_threshold = 0.0;
  double linear_acceleration_rejection_threshold = 0.0;
  /// T_base_sensor: the static mounting transform (identity by default).
  Eigen::Isometry3d T_base_sensor = Eigen::Isometry3d::Identity();
};

struct EkfConfig {
  double frequency_hz = 30.0;
  double sensor_timeout_s = 0.1;
  double gravity_mps2 = 9.80665;
  EkfOptions options;
  std::vector<EkfSensorConfig> sensors;
};

/// Loads a YAML file with robot_localization's parameter names: frequency,
/// sensor_timeout, two_d_mode, process_noise_covariance, initial_estimate_covariance
/// (225 numbers or 15 diagonal), odomN / imuN (topics) with _config (15 booleans),
/// _differential, _relative, _remove_gravitational_acceleration (imu),
/// _pose/_twist/_linear_acceleration_rejection_threshold; the frame names of
/// robot_localization (map_frame, odom_frame, base_link_frame, world_frame) are
/// accepted. strnav's addition: `<sensor>_mount: [x, y, z, roll, pitch, yaw]`, the
/// static transform base_link -> sensor (what a static_transform_publisher gives).
/// Throws std::runtime_error naming the file and the key for a missing file, an
/// unknown key, or a value of the wrong type or size.
EkfConfig LoadEkfConfig(const std::string& path);

struct EkfRunResult {
  std::vector<double> t_s;               ///< after each processed measurement
  std::vector<Eigen::Isometry3d> poses;  ///< T_world_base
  EkfVector final_state = EkfVector::Zero();
  long measurements = 0;
  long rejected = 0;
  long timeout_predictions = 0;
  double duration_s = 0.0;  ///< bag time covered
  /// Messages left out by RunEkfOnBag (a header stamp more than kMaxStampSkew_s from the
  /// bag's record time, a value not finite or beyond kMaxEkfValue), and the first of
  /// them ("topic #index: why").
  long skipped = 0;
  std::string first_skipped;
};
/// The largest difference between a message's header stamp and its record time that
/// RunEkfOnBag accepts (s).
inline constexpr double kMaxStampSkew_s = 10.0;
/// The largest magnitude of a message value (position m, velocity m/s, rate rad/s,
/// acceleration m/s^2, covariance entry) RunEkfOnBag accepts; beyond, or not finite, the
/// message is left out and counted in `skipped`.
inline constexpr double kMaxEkfValue = 1e7;
/// The most filter periods RunEkfOnMeasurements runs (span x frequency_hz).
inline constexpr double kMaxEkfPeriods = 1e7;

/// robot_localization's differential and relative modes on a pose measurement (the
/// pose variables x..yaw): `relative` subtracts the sensor's first pose
/// (T_first^-1 T); `differential` replaces the pose by its rate of change since the
/// sensor's previous measurement, D = T_prev^-1 T over dt, fused as body velocities
/// (the pose mask moves to the matching velocity entries, variances 2 R / dt^2); the
/// first differential measurement fuses nothing. Sets m->z's pose entries from T.
struct PoseModeState {
  bool have_first = false, have_prev = false;
  Eigen::Isometry3d T_first, T_prev;
  double t_prev = 0.0;
};
void ApplyPoseModes(const EkfSensorConfig& sensor, const Eigen::Isometry3d& T, PoseModeState* state,
                    EkfMeasurement* m);

/// The sensors' messages as measurements for the sensors of a config: odometry (its pose
/// in its frame, its twist in its child frame) and IMU (orientation, angular velocity
/// and linear acceleration turned from the sensor's mount into base_link, gravity
/// removed with the IMU's own orientation), with each sensor's differential and
/// relative modes. RunEkfOnBag and a live node (apps/ros) make them alike.
class EkfMeasurements {
 public:
  explicit EkfMeasurements(const EkfConfig& config);
  /// The measurement of sensor `k` (an odometry sensor); nullopt with `why` when the
  /// message has a non-finite value or one beyond kMaxEkfValue.
  std::optional<EkfMeasurement> FromOdometry(size_t k, const msg::Odometry& o, std::string* why);
  /// The same for an IMU sensor.
  std::optional<EkfMeasurement> FromImu(size_t k, const msg::Imu& i, std::string* why);

 private:
  const EkfConfig& config_;
  std::vector<PoseModeState> modes_;  // per sensor
};

/// The filter's loop, one measurement at a time (in time order): before each, at
/// frequency_hz, a prediction alone wherever no measurement came for sensor_timeout_s.
class EkfLoop {
 public:
  explicit EkfLoop(const EkfConfig& config);
  /// Returns false when the measurement was gated out. Throws std::invalid_argument for
  /// a non-finite time or a jump of more than kMaxEkfPeriods filter periods.
  bool Process(const EkfMeasurement& m);
  const Ekf& ekf() const { return ekf_; }
  long timeout_predictions() const { return timeout_predictions_; }

 private:
  const EkfConfig& config_;
  Ekf ekf_;
  double tick_ = 0.0;
  bool started_ = false;
  long timeout_predictions_ = 0;
};

/// The filter loop (RunEkfOnBag, ekf_bag.h) over measurements sorted by time: each processed
/// in order; between them, at frequency_hz, a prediction alone wherever no measurement
/// came for sensor_timeout_s (counted in timeout_predictions). Throws
/// std::invalid_argument for a non-finite time, or when the measurements span more than
/// kMaxEkfPeriods filter periods (a bad stamp, not a run to wait for).
EkfRunResult RunEkfOnMeasurements(const std::vector<EkfMeasurement>& sorted,
                                  const EkfConfig& config);

}  // namespace strnav::estimation
