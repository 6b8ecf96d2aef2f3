// Dual-layer localization (the paper's Section III-D) for a planar robot, online:
//
//   local layer  the EKF (ekf.h, 2D mode) in the odom frame at the sensors' rates:
//                wheel odometry (forward speed, yaw rate, and the non-holonomic
//                constraint v_y = 0 as a pseudo-measurement), the IMU's yaw rate, and
//                scan odometry (each scan, or every k-th, matched to the previous
//                one used by the point-to-line ICP of scan_matching.h, its motion over
//                the interval fused as the body twist); smooth and continuous, drifting;
//   map layer    every map_period_s, a scan (deskewed with the EKF's twist) matched
//                against the map by a MapMatcher (scan-to-map, e.g. Ceres on a distance
//                field), from the prediction T_map_odom T_odom_base; an accepted match
//                gives the correction
//                   T_map_odom = T_map_base(match) T_odom_base^-1,
//                and the pose for the planner and the controller is
//                   T_map_base = T_map_odom T_odom_base.
//
// The map layer's matcher is a function, so any registration (or a GPS, or a test's
// oracle) can stand in. When no usable match came for lost_after_s the localizer
// reports itself lost (the robot must stop: its pose is then dead reckoning only).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "strnav/common/messages.h"
#include "strnav/common/params.h"

#include "strnav/estimation/ekf.h"
#include "strnav/estimation/scan_matching.h"
#include "strnav/estimation/scan_to_map.h"
#include "strnav/optimization/se2.h"

namespace strnav::estimation {

/// One map-layer registration: the scan's pose in the map, or why not.
struct MapMatch {
  bool usable = false;
  opt::SE2 T_map_scan;  ///< the pose of the scan's frame in the map (when usable)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double inlier_fraction = 0.0;
  std::string status;  ///< the matcher's status name
  /// Set by DualLayerLocalizer::AddScan, not by the matcher: the map layer's
  /// correction of the robot's pose by this match (the map->odom jump),
  /// prediction^-1 T_map_scan in the predicted base frame; identity when not usable.
  opt::SE2 correction;
  /// Its size: the jump of the position (m) and of the heading (rad, in (-pi, pi]).
  double correction_m() const { return correction.translation().norm(); }
  double correction_rad() const { return correction.angle(); }
};
/// points: the scan's returns in its own frame; prediction: that frame's pose in the map.
using MapMatcher =
    std::function<MapMatch(const std::vector<Eigen::Vector2d>& points, const opt::SE2& prediction)>;
/// The map layer's usual matcher: MatchScanToMap on `field` (scan_to_map.h), its result
/// as a MapMatch.
MapMatch MatchOnMap(const DistanceGrid& field, const std::vector<Eigen::Vector2d>& points,
                    const opt::SE2& prediction, const ScanToMapOptions& options);

struct LocalizerOptions {
  double odom_speed_sigma_mps = 0.05;
  double odom_yaw_rate_sigma_radps = 0.05;
  double nonholonomic_sigma_mps = 0.02;  ///< the v_y = 0 pseudo-measurement
  double imu_yaw_rate_sigma_radps = 0.01;
  /// Scan odometry (scan-to-scan ICP) fused into the local EKF as a twist.
  bool scan_odometry = true;
  /// Match every k-th scan to the k-th before it (k = 1: every scan): the ICP is
  /// about half of a simulated mission's cost, and the twist over 2 scan periods is
  /// as good for the EKF (see `strnav bench navigation --scan-odometry-every`).
  int scan_odometry_every = 1;
  double scan_odometry_sigma_mps = 0.05;
  double scan_odometry_sigma_radps = 0.05;
  /// Mahalanobis gate (sigmas) on odometry and IMU measurements: a spike or a frozen
  /// encoder is rejected, not fused (<= 0: no gate).
  double gate_sigmas = 5.0;
  double map_period_s = 0.2;  ///< the map layer matches a scan at most this often
  double lost_after_s = 3.0;  ///< no usable match for this long: lost
  double min_range_m = 0.1, max_range_m = 25.0;
  int beam_stride = 1;  ///< use every k-th beam
};
/// Its keys, units, ranges and meaning (`strnav config describe localizer`).
const params::Schema<LocalizerOptions>& LocalizerOptionsSchema();
/// Throws std::invalid_argument "localizer: key: what" for options out of range.
void ValidateLocalizerOptions(const LocalizerOptions& o);

enum class LocalizationStatus {
  kTracking,  ///< a usable match within lost_after_s
  kLost,      ///< none for lost_after_s (dead reckoning only)
};
const char* ToString(LocalizationStatus s);

class DualLayerLocalizer {
 public:
  /// `T_map_base0`: the initial pose (the odom frame starts there). `matcher` may be
  /// empty: then the map layer never runs (odometry only; never reported lost).
  DualLayerLocalizer(const opt::SE2& T_map_base0, MapMatcher matcher,
                     const LocalizerOptions& options = {});

  /// Wheel odometry: the twist's forward speed (linear x) and yaw rate (angular z) in
  /// its child frame, the base, at header.stamp_s; the pose is not used.
  void AddOdometry(const msg::Odometry& odometry);
  /// The gyro's yaw rate at header.stamp_s: the angular velocity turned into the base
  /// frame by the IMU's mount (q_base_imu) and its z component.
  void AddImu(const msg::Imu& imu,
              const Eigen::Quaterniond& q_base_imu = Eigen::Quaterniond::Identity());
  /// A planar scan (beam i at angle_min + i increment, measured at stamp + i
  /// time_increment) from a laser at T_base_laser. Runs the map layer when its period
  /// is due and returns its result (with the correction it made, MapMatch::correction);
  /// std::nullopt when it did not run. Non-finite or out-of-range returns are dropped.
  std::optional<MapMatch> AddScan(const msg::LaserScan& scan, const opt::SE2& T_base_laser);
  /// Declares the localizer lost when no usable match came for lost_after_s by t_s
  /// (counted from the first Update before the first match).
  void Update(double t_s);

  opt::SE2 T_odom_base() const;
  const opt::SE2& T_map_odom() const { return T_map_odom_; }
  opt::SE2 T_map_base() const { return T_map_odom_ * T_odom_base(); }
  LocalizationStatus status() const { return status_; }
  double last_match_time_s() const { return last_match_s_; }
  int matches() const { return matches_; }
  int rejected() const { return rejected_; }
  /// Odometry and IMU measurements rejected by the gate.
  int gated() const { return gated_; }
  /// Scan-odometry increments fused (accepted scan-to-scan matches).
  int scan_odometry_updates() const { return scan_updates_; }
  const Ekf& ekf() const { return ekf_; }

 private:
  LocalizerOptions o_;
  MapMatcher matcher_;
  Ekf ekf_;
  opt::SE2 T_map_odom_;
  LocalizationStatus status_ = LocalizationStatus::kTracking;
  double last_match_s_ = 0.0, last_attempt_s_ = -1e18;
  bool updated_ = false;  // Update has run
  int matches_ = 0, rejected_ = 0, gated_ = 0, scan_updates_ = 0;
  std::vector<Eigen::Vector2d> points_;
  // Scan odometry: the previous scan (deskewed, base frame) and the EKF pose then.
  std::unique_ptr<ScanReference> prev_scan_;
  opt::SE2 prev_scan_pose_;
  double prev_scan_t_ = 0.0;
  long scans_ = 0;  ///< scans received (for scan_odometry_every)
  void ScanOdometry(double t_ref);
};

}  // namespace strnav::estimation
