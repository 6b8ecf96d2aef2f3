// The LIO's inputs (lio.h's LioSequence) read from a ROS1 bag.
#pragma once

#include <string>

#include "strnav/estimation/lio.h"

namespace strnav::estimation {

/// Reads /imu/data (sensor_msgs/Imu), /points (sensor_msgs/PointCloud2 with a per-point
/// `time`), /tf_static (the base -> imu and base -> lidar mounts) and, when present,
/// /ground_truth (nav_msgs/Odometry) and /odom (nav_msgs/Odometry, the wheel odometry:
/// its twist's forward speed, in the base frame, for the optional wheel factor) from a ROS1 bag
/// (the layout of strnav/vehicle/bag_layout.h). The IMU is optional when require_imu is false.
/// Throws std::runtime_error naming the bag and what is wrong: a missing topic, a cloud without the
/// time field, no scan, a missing mount of a sensor frame, and a message (by topic, index and
/// stamp) whose header stamp lies more than kMaxStampSkew_s from the bag's record time or behind
/// the previous one's, an IMU rate above 100 rad/s or specific force above 1000 m/s^2, a point's
/// time more than 1 s from its cloud's stamp (NaN: no return), a wheel speed above 100 m/s, a
/// ground-truth coordinate above 1e7 m, or any of these not finite.
LioSequence ReadLioBag(const std::string& path, bool require_imu = true,
                       const std::string& imu_topic = "/imu/data",
                       const std::string& cloud_topic = "/points");

}  // namespace strnav::estimation
