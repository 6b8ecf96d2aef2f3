// The layout of the ROS1 bags that `strnav sim --record` writes and that the
// estimation module's bag reader reads: topics, message types, frames, the
// PointCloud2 fields. This header includes no ROS header (it is plain constants).
//
// Time: a message stamped at simulation time t has header.stamp = kEpochS + t (so a
// simulation starting at 0 begins at 1e9 s = 2001-09-09T01:46:40Z, far from ROS's
// zero time). The bag record time equals header.stamp, except for /points: a sweep is
// stamped at its first column and recorded at its last (when a real driver publishes
// it).
//
// Frames: kWorldFrame is the scenario's world (the map's frame); kOdomFrame is the
// base pose at time 0 (wheel odometry starts at identity there); kBaseFrame is the
// rear-axle midpoint on the ground, x forward, z up.
//
// Topics (type, header.frame_id -> child_frame_id, rate from the scenario):
//   /imu/data            sensor_msgs/Imu         imu_link; orientation unknown
//                        (orientation_covariance[0] = -1); angular_velocity and
//                        linear_acceleration (specific force, +g on z at rest)
//   /wheel/encoders      sensor_msgs/JointState  base_link; name = [kSpeedJoint,
//                        kSteerJoint], position = [0, steer_rad], velocity =
//                        [speed_mps, 0]
//   /odom                nav_msgs/Odometry       odom -> base_link; integrated from the
//                        encoders; twist in base_link
//   /tf                  tf2_msgs/TFMessage      odom -> base_link at the encoder rate
//   /tf_static           tf2_msgs/TFMessage      base_link -> each sensor frame, once at
//                        kEpochS (latched)
//   /scan                sensor_msgs/LaserScan   laser; time_increment > 0: beam k at
//                        stamp + k time_increment; +inf: no return
//   /points              sensor_msgs/PointCloud2 lidar; height 1, width N, dense,
//                        little-endian, fields kCloudFields, point_step kPointStep;
//                        `time` is the offset in seconds from header.stamp, `ring` 0 the
//                        lowest beam; points are in the sensor frame at their own time
//   /gps/fix             sensor_msgs/NavSatFix   gps; position_covariance diagonal
//   /ground_truth        nav_msgs/Odometry       map -> base_link; the true pose and
//                        body-frame twist (also written as TUM by `strnav sim`)
#pragma once

#include <cstdint>

namespace strnav::vehicle::bag {

inline constexpr double kEpochS = 1.0e9;

inline constexpr const char* kWorldFrame = "map";
inline constexpr const char* kOdomFrame = "odom";
inline constexpr const char* kBaseFrame = "base_link";
inline constexpr const char* kImuFrame = "imu_link";
inline constexpr const char* kLaserFrame = "laser";
inline constexpr const char* kLidarFrame = "lidar";
inline constexpr const char* kGpsFrame = "gps";

inline constexpr const char* kImuTopic = "/imu/data";
inline constexpr const char* kEncodersTopic = "/wheel/encoders";
inline constexpr const char* kOdomTopic = "/odom";
inline constexpr const char* kTfTopic = "/tf";
inline constexpr const char* kTfStaticTopic = "/tf_static";
inline constexpr const char* kScanTopic = "/scan";
inline constexpr const char* kCloudTopic = "/points";
inline constexpr const char* kGpsTopic = "/gps/fix";
inline constexpr const char* kGroundTruthTopic = "/ground_truth";

inline constexpr const char* kSpeedJoint = "rear_axle_speed";
inline constexpr const char* kSteerJoint = "front_steer";

/// sensor_msgs/PointField datatypes used here.
inline constexpr std::uint8_t kUint16 = 4;
inline constexpr std::uint8_t kFloat32 = 7;

struct CloudField {
  const char* name;
  std::uint32_t offset;
  std::uint8_t datatype;
};
/// x, y, z, intensity (float32), ring (uint16), time (float32), packed.
inline constexpr CloudField kCloudFields[] = {
    {"x", 0, kFloat32},          {"y", 4, kFloat32},    {"z", 8, kFloat32},
    {"intensity", 12, kFloat32}, {"ring", 16, kUint16}, {"time", 18, kFloat32},
};
inline constexpr int kNumCloudFields = 6;
inline constexpr std::uint32_t kPointStep = 22;

}  // namespace strnav::vehicle::bag
