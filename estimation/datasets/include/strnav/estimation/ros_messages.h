// ROS 1 messages into strnav's message set (strnav/common/messages.h): one conversion
// for the bag reader (bag_reader.h) and the navigator's ROS node (apps/ros). Stamps are
// ROS times in seconds. This header includes ROS message headers: it is not installed.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include "strnav/common/messages.h"

namespace strnav::estimation::ros_in {

msg::Header Header(const std_msgs::Header& h);
/// A pose from a message's translation and quaternion; a zero quaternion (unset) is the
/// identity, any other is normalized.
Eigen::Isometry3d Pose(const geometry_msgs::Point& p, const geometry_msgs::Quaternion& q);
Eigen::Isometry3d Pose(const geometry_msgs::Vector3& p, const geometry_msgs::Quaternion& q);

msg::Imu Imu(const sensor_msgs::Imu& m);
msg::Odometry Odometry(const nav_msgs::Odometry& m);
msg::GpsFix Gps(const sensor_msgs::NavSatFix& m);
msg::LaserScan Scan(const sensor_msgs::LaserScan& m);
/// x, y, z (float32) required; intensity (float32), ring (uint16) and time (float32 or
/// float64) read when present. Throws std::runtime_error for big-endian data, data
/// shorter than the layout says, an unsupported field type or a field outside the point.
msg::PointCloud Cloud(const sensor_msgs::PointCloud2& m);
msg::Transform Transform(const geometry_msgs::TransformStamped& m);
msg::Pose Pose(const geometry_msgs::PoseStamped& m);
msg::Pose Pose(const geometry_msgs::PoseWithCovarianceStamped& m);

}  // namespace strnav::estimation::ros_in
