// The dual-layer localizer (localizer.h: the local EKF on odometry, IMU and scan
// odometry; scan-to-map on a fixed map) run offline over a recorded ROS1 bag.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "strnav/estimation/localizer.h"
#include "strnav/estimation/scan_to_map.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/occupancy_grid.h"

namespace strnav::estimation {

struct LocalizerBagOptions {
  LocalizerOptions localizer;
  ScanToMapOptions matcher;
  /// The distance field's truncation (m): farther scan points do not pull.
  double field_truncation_m = 1.0;
  std::string scan_topic = "/scan";           ///< sensor_msgs/LaserScan
  std::string odom_topic = "/odom";           ///< nav_msgs/Odometry (its twist is used)
  std::string imu_topic = "/imu/data";        ///< sensor_msgs/Imu; "" or absent: none
  std::string truth_topic = "/ground_truth";  ///< nav_msgs/Odometry; "" or absent: none
  std::string base_frame = "base_link";       ///< the mounts are base_frame -> sensor frames
  /// The robot's pose in the map at the first scan; none: the first ground-truth pose
  /// (when the bag has one), else the map's origin.
  std::optional<opt::SE2> start;
};

/// The map layer at one scan.
struct LocalizerHealth {
  double t_s = 0.0;
  bool matched = false;  ///< the map layer ran at this scan
  bool usable = false;   ///< its match was used
  double inlier_fraction = 0.0;
  double correction_m = 0.0;  ///< the map->odom jump it made
  std::string status;         ///< the matcher's status ("" when it did not run)
  bool lost = false;          ///< the localizer's status after the scan
};

struct LocalizerBagRun {
  std::vector<StampedPose> trajectory;  ///< T_map_base at each scan's stamp
  std::vector<LocalizerHealth> health;  ///< one per scan
  std::vector<StampedPose> truth;       ///< the bag's ground truth (when it has one)
  opt::SE2 start;                       ///< the pose it started from
  int scans = 0, odometry = 0, imu = 0;
  int matches = 0, rejected = 0, gated = 0;
  double duration_s = 0.0;  ///< of the data: last scan - first scan
  /// Messages left out, and the first of them ("topic #index: why"): a header stamp more
  /// than kMaxStampSkew_s from the bag's record time; a scan whose angle_min or
  /// angle_increment exceeds 2 pi rad, time_increment 1 s, range_min or range_max 1e4 m (or
  /// not finite; ranges that are NaN or infinite are no returns, as REP 117 has them); an
  /// odometry speed above 100 m/s or yaw rate above 100 rad/s, an IMU rate above 100 rad/s,
  /// a ground-truth coordinate above 1e7 m (or not finite).
  long skipped = 0;
  std::string first_skipped;
};

/// Reads the scan, odometry, IMU (and ground truth) topics and the base -> laser and base
/// -> IMU mounts (/tf_static, else /tf; identity for a sensor frame equal to base_frame),
/// and feeds the localizer in header-time order. Throws std::runtime_error naming the
/// bag and what is wrong: a missing scan or odometry topic, no scan (of those kept), a
/// missing mount, time going backwards on a topic (of the messages kept; see `skipped`
/// for those left out); std::invalid_argument for
/// options out of range or a map the distance field cannot take.
LocalizerBagRun RunLocalizerOnBag(const std::string& bag_path, const planning::OccupancyGrid& map,
                                  const LocalizerBagOptions& options = {});

}  // namespace strnav::estimation
