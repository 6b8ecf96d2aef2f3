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
/// time field, no scan, a non-finite sample, a missing mount of a sensor frame.
LioSequence ReadLioBag(const std::string& path, bool require_imu = true,
                       const std::string& imu_topic = "/imu/data",
                       const std::string& cloud_topic = "/points");

}  // namespace strnav::estimation
