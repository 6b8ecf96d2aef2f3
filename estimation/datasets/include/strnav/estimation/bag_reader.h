// Reading ROS1 bags (through librosbag) into the common messages
// (strnav/common/messages.h): no ROS type appears here; the ROS headers stay in
// bag_reader.cc. The layout of the bags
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
#include <optional>
#include <string>
#include <vector>

#include "strnav/common/messages.h"

namespace strnav::estimation {

/// An open bag. Every reader takes a topic name and returns its messages in the
/// bag's time order; `record_s`, when given, is filled with the time the bag recorded each
/// (one per message returned; the header stamps are the messages' own). Errors are
/// std::runtime_error naming the bag and the topic: a missing topic (the message lists the topics
/// present), a topic of another type, a message that does not deserialize (with its index), a
/// message whose string or array lengths do not fit its bytes (each message is checked against
/// its type's wire layout before librosbag deserializes it, so no length prefix is allocated
/// unchecked; the error names the field and the record time), a malformed PointCloud2 (missing
/// x/y/z, wrong field types, big-endian data, data shorter than height * row_step). The readers
/// are const and may be called in any order.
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

  std::vector<msg::Imu> ReadImu(const std::string& topic,
                                std::vector<double>* record_s = nullptr) const;
  std::vector<msg::Odometry> ReadOdometry(const std::string& topic,
                                          std::vector<double>* record_s = nullptr) const;
  std::vector<msg::GpsFix> ReadNavSatFix(const std::string& topic,
                                         std::vector<double>* record_s = nullptr) const;
  std::vector<msg::LaserScan> ReadLaserScans(const std::string& topic,
                                             std::vector<double>* record_s = nullptr) const;
  std::vector<msg::PointCloud> ReadPointClouds(const std::string& topic,
                                               std::vector<double>* record_s = nullptr) const;
  /// tf2_msgs/TFMessage or tf/tfMessage; each transform of each message.
  std::vector<msg::Transform> ReadTransforms(const std::string& topic,
                                             std::vector<double>* record_s = nullptr) const;
  /// geometry_msgs/PoseStamped, geometry_msgs/PoseWithCovarianceStamped, or the pose of a
  /// nav_msgs/Odometry (child_frame_id in header.frame_id).
  std::vector<msg::Pose> ReadPoses(const std::string& topic,
                                   std::vector<double>* record_s = nullptr) const;
  /// The mount of a sensor frame: the first transform to `child_frame` in /tf_static,
  /// else in /tf (its parent is taken as the robot's base); none when neither has one.
  std::optional<Eigen::Isometry3d> Mount(const std::string& child_frame) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::map<std::string, TopicInfo> topics_;
  double begin_s_ = 0.0;
  double end_s_ = 0.0;
};

}  // namespace strnav::estimation
