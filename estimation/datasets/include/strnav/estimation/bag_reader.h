// Reading ROS1 bags (through librosbag) into plain strnav structs: no ROS type
// appears here; the ROS headers stay in bag_reader.cc. The layout of the bags
// `strnav sim --record` writes is in strnav/vehicle/bag_layout.h (topics, frames,
// the PointCloud2 fields with the per-point `time`); any other bag is read by topic
// name in the same way.
//
// Messages read: sensor_msgs/Imu, nav_msgs/Odometry, sensor_msgs/NavSatFix,
// sensor_msgs/LaserScan, sensor_msgs/PointCloud2, tf2_msgs/TFMessage (and the older
// tf/tfMessage: /tf, /tf_static), geometry_msgs/PoseStamped. Covariances are the
// messages' row-major arrays as Eigen matrices, in the messages' units.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace strnav::estimation {

/// std_msgs/Header plus the time the bag recorded the message.
struct MessageHeader {
  double stamp_s = 0.0;   ///< header.stamp (s)
  double record_s = 0.0;  ///< the bag's record time (s)
  std::string frame_id;
};

struct ImuMessage {
  MessageHeader header;
  /// orientation_covariance[0] == -1 means "no orientation" (REP 145).
  bool has_orientation = true;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< q_world_imu
  Eigen::Matrix3d orientation_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d angular_velocity_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d linear_acceleration_mps2 = Eigen::Vector3d::Zero();  ///< specific force
  Eigen::Matrix3d linear_acceleration_covariance = Eigen::Matrix3d::Zero();
};

struct OdometryMessage {
  MessageHeader header;        ///< frame_id: the frame of the pose (e.g. odom)
  std::string child_frame_id;  ///< the frame of the twist (e.g. base_link)
  Eigen::Isometry3d T_frame_child = Eigen::Isometry3d::Identity();
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d linear_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

struct NavSatFixMessage {
  MessageHeader header;
  int status = 0;  ///< sensor_msgs/NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS
  int service = 0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  Eigen::Matrix3d position_covariance_m2 = Eigen::Matrix3d::Zero();  ///< ENU
  int position_covariance_type = 0;  ///< 0 unknown, 1 approximated, 2 diagonal, 3 known
};

struct LaserScanMessage {
  MessageHeader header;
  double angle_min_rad = 0.0;
  double angle_max_rad = 0.0;
  double angle_increment_rad = 0.0;
  double time_increment_s = 0.0;  ///< beam k measured at stamp + k time_increment
  double scan_time_s = 0.0;
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges_m;
  std::vector<float> intensities;
};

/// One point of a PointCloud2. Absent fields read as 0 (see the has_* flags).
struct CloudPoint {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float intensity = 0.0f;
  std::uint16_t ring = 0;
  float time_s = 0.0f;  ///< offset from header.stamp (bag_layout.h's `time` field)
};

struct PointCloudMessage {
  MessageHeader header;
  bool has_intensity = false;
  bool has_ring = false;
  bool has_time = false;
  std::vector<CloudPoint> points;  ///< all height * width points, row by row
};

/// One transform of a TFMessage (a message holding several gives several).
struct TransformMessage {
  MessageHeader header;  ///< frame_id: the parent frame
  std::string child_frame_id;
  Eigen::Isometry3d T_parent_child = Eigen::Isometry3d::Identity();
};

struct PoseStampedMessage {
  MessageHeader header;
  Eigen::Isometry3d T_frame_body = Eigen::Isometry3d::Identity();
};

/// An open bag. Every reader takes a topic name and returns its messages in the
/// bag's time order. Errors are std::runtime_error naming the bag and the topic: a
/// missing topic (the message lists the topics present), a topic of another type, a
/// message that does not deserialize (with its index), a malformed PointCloud2
/// (missing x/y/z, wrong field types, big-endian data, data shorter than
/// height * row_step). The readers are const and may be called in any order.
class BagReader {
 public:
  struct TopicInfo {
    std::string type;  ///< e.g. "sensor_msgs/Imu"
    long messages = 0;
  };

  /// Opens the bag. Throws std::runtime_error naming the path when it is missing, not
  /// a bag, or truncated/unindexed (librosbag's message is included).
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::string& path() const { return path_; }
  const std::map<std::string, TopicInfo>& topics() const { return topics_; }
  bool HasTopic(const std::string& topic) const { return topics_.count(topic) > 0; }
  /// First and last record times of the bag (s).
  double begin_s() const { return begin_s_; }
  double end_s() const { return end_s_; }

  std::vector<ImuMessage> ReadImu(const std::string& topic) const;
  std::vector<OdometryMessage> ReadOdometry(const std::string& topic) const;
  std::vector<NavSatFixMessage> ReadNavSatFix(const std::string& topic) const;
  std::vector<LaserScanMessage> ReadLaserScans(const std::string& topic) const;
  std::vector<PointCloudMessage> ReadPointClouds(const std::string& topic) const;
  /// tf2_msgs/TFMessage or tf/tfMessage; each transform of each message.
  std::vector<TransformMessage> ReadTransforms(const std::string& topic) const;
  std::vector<PoseStampedMessage> ReadPoses(const std::string& topic) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::map<std::string, TopicInfo> topics_;
  double begin_s_ = 0.0;
  double end_s_ = 0.0;
};

}  // namespace strnav::estimation
