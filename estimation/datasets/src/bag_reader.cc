// The only file of strnav::datasets that includes ROS headers: the bag reader and the
// ROS messages into strnav's (ros_messages.h).
#include "strnav/estimation/bag_reader.h"

#include <cstdint>
#include <cstring>
#include <functional>
#include <stdexcept>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointField.h>
#include <tf2_msgs/TFMessage.h>

#include "strnav/estimation/ros_messages.h"

#include "bag_structure.h"
#include "message_wire.h"

namespace strnav::estimation {
namespace ros_in {
namespace {

template <int N>
Eigen::Matrix<double, N, N> Covariance(const boost::array<double, N * N>& a) {
  return Eigen::Map<const Eigen::Matrix<double, N, N, Eigen::RowMajor>>(a.data());
}

Eigen::Quaterniond Quaternion(const geometry_msgs::Quaternion& q) {
  return Eigen::Quaterniond(q.w, q.x, q.y, q.z);
}

template <typename P>
Eigen::Isometry3d PoseOf(const P& translation, const geometry_msgs::Quaternion& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond e = Quaternion(q);
  if (e.norm() > 1e-9) T.linear() = e.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(translation.x, translation.y, translation.z);
  return T;
}

Eigen::Vector3d Vector(const geometry_msgs::Vector3& v) { return {v.x, v.y, v.z}; }

}  // namespace

msg::Header Header(const std_msgs::Header& h) { return {h.stamp.toSec(), h.frame_id}; }

Eigen::Isometry3d Pose(const geometry_msgs::Point& p, const geometry_msgs::Quaternion& q) {
  return PoseOf(p, q);
}
Eigen::Isometry3d Pose(const geometry_msgs::Vector3& p, const geometry_msgs::Quaternion& q) {
  return PoseOf(p, q);
}

msg::Imu Imu(const sensor_msgs::Imu& m) {
  msg::Imu o;
  o.header = Header(m.header);
  o.has_orientation = m.orientation_covariance[0] != -1.0;
  o.orientation = Quaternion(m.orientation);
  if (o.has_orientation && o.orientation.norm() > 1e-9) o.orientation.normalize();
  o.orientation_covariance = Covariance<3>(m.orientation_covariance);
  o.angular_velocity_radps = Vector(m.angular_velocity);
  o.angular_velocity_covariance = Covariance<3>(m.angular_velocity_covariance);
  o.linear_acceleration_mps2 = Vector(m.linear_acceleration);
  o.linear_acceleration_covariance = Covariance<3>(m.linear_acceleration_covariance);
  return o;
}

msg::Odometry Odometry(const nav_msgs::Odometry& m) {
  msg::Odometry o;
  o.header = Header(m.header);
  o.child_frame_id = m.child_frame_id;
  o.T_frame_child = Pose(m.pose.pose.position, m.pose.pose.orientation);
  o.pose_covariance = Covariance<6>(m.pose.covariance);
  o.linear_velocity_mps = Vector(m.twist.twist.linear);
  o.angular_velocity_radps = Vector(m.twist.twist.angular);
  o.twist_covariance = Covariance<6>(m.twist.covariance);
  return o;
}

msg::GpsFix Gps(const sensor_msgs::NavSatFix& m) {
  msg::GpsFix o;
  o.header = Header(m.header);
  o.status = m.status.status;
  o.service = m.status.service;
  o.latitude_deg = m.latitude;
  o.longitude_deg = m.longitude;
  o.altitude_m = m.altitude;
  o.position_covariance_m2 = Covariance<3>(m.position_covariance);
  o.position_covariance_type = m.position_covariance_type;
  return o;
}

msg::LaserScan Scan(const sensor_msgs::LaserScan& m) {
  msg::LaserScan o;
  o.header = Header(m.header);
  o.angle_min_rad = m.angle_min;
  o.angle_max_rad = m.angle_max;
  o.angle_increment_rad = m.angle_increment;
  o.time_increment_s = m.time_increment;
  o.scan_time_s = m.scan_time;
  o.range_min_m = m.range_min;
  o.range_max_m = m.range_max;
  o.ranges_m = m.ranges;
  o.intensities = m.intensities;
  return o;
}

msg::PointCloud Cloud(const sensor_msgs::PointCloud2& m) {
  using sensor_msgs::PointField;
  if (m.is_bigendian) throw std::runtime_error("big-endian data are not supported");
  const size_t points = static_cast<size_t>(m.height) * m.width;
  if (m.row_step < static_cast<size_t>(m.width) * m.point_step ||
      m.data.size() < static_cast<size_t>(m.height) * m.row_step) {
    throw std::runtime_error("data of " + std::to_string(m.data.size()) + " bytes for " +
                             std::to_string(m.height) + " rows of " + std::to_string(m.row_step) +
                             " bytes (" + std::to_string(m.width) + " points of " +
                             std::to_string(m.point_step) + ")");
  }
  // Offsets of the fields read, -1 when absent; checked types and bounds.
  auto field = [&](const char* name, std::initializer_list<std::uint8_t> types, bool required,
                   std::uint8_t* type) -> long {
    for (const PointField& f : m.fields) {
      if (f.name != name) continue;
      bool ok = false;
      for (std::uint8_t ty : types) ok = ok || f.datatype == ty;
      if (!ok) {
        throw std::runtime_error("field '" + f.name + "' has datatype " +
                                 std::to_string(f.datatype) + " (not supported)");
      }
      const unsigned size = f.datatype == PointField::FLOAT64  ? 8
                            : f.datatype == PointField::UINT16 ? 2
                                                               : 4;
      if (f.offset + size > m.point_step)
        throw std::runtime_error("field '" + f.name + "' lies outside point_step");
      *type = f.datatype;
      return static_cast<long>(f.offset);
    }
    if (required) throw std::runtime_error(std::string("no field '") + name + "'");
    return -1;
  };
  std::uint8_t tx = 0, ty = 0, tz = 0, ti = 0, tr = 0, tt = 0;
  const long ox = field("x", {PointField::FLOAT32}, true, &tx);
  const long oy = field("y", {PointField::FLOAT32}, true, &ty);
  const long oz = field("z", {PointField::FLOAT32}, true, &tz);
  const long oi = field("intensity", {PointField::FLOAT32}, false, &ti);
  const long orr = field("ring", {PointField::UINT16}, false, &tr);
  const long ot = field("time", {PointField::FLOAT32, PointField::FLOAT64}, false, &tt);
  msg::PointCloud o;
  o.header = Header(m.header);
  o.has_intensity = oi >= 0;
  o.has_ring = orr >= 0;
  o.has_time = ot >= 0;
  o.points.resize(points);
  for (size_t k = 0; k < points; ++k) {
    const std::uint8_t* p =
        m.data.data() + (k / m.width) * m.row_step + (k % m.width) * m.point_step;
    msg::CloudPoint& c = o.points[k];
    std::memcpy(&c.x_m, p + ox, 4);
    std::memcpy(&c.y_m, p + oy, 4);
    std::memcpy(&c.z_m, p + oz, 4);
    if (oi >= 0) std::memcpy(&c.intensity, p + oi, 4);
    if (orr >= 0) std::memcpy(&c.ring, p + orr, 2);
    if (ot >= 0 && tt == PointField::FLOAT32) std::memcpy(&c.time_s, p + ot, 4);
    if (ot >= 0 && tt == PointField::FLOAT64) {
      double d;
      std::memcpy(&d, p + ot, 8);
      c.time_s = static_cast<float>(d);
    }
  }
  return o;
}

msg::Transform Transform(const geometry_msgs::TransformStamped& m) {
  msg::Transform o;
  o.header = Header(m.header);
  o.child_frame_id = m.child_frame_id;
  o.T_parent_child = Pose(m.transform.translation, m.transform.rotation);
  return o;
}

msg::Pose Pose(const geometry_msgs::PoseStamped& m) {
  msg::Pose o;
  o.header = Header(m.header);
  o.T_frame_body = Pose(m.pose.position, m.pose.orientation);
  return o;
}

msg::Pose Pose(const geometry_msgs::PoseWithCovarianceStamped& m) {
  msg::Pose o;
  o.header = Header(m.header);
  o.T_frame_body = Pose(m.pose.pose.position, m.pose.pose.orientation);
  o.covariance = Covariance<6>(m.pose.covariance);
  return o;
}

}  // namespace ros_in

namespace {
void Record(const ros::Time& t, std::vector<double>* record_s) {
  if (record_s) record_s->push_back(t.toSec());
}

// The wire layout of each message type read (message_wire.h), by overload on a null pointer.
const wire::Layout& LayoutOf(const sensor_msgs::Imu*) { return wire::kImu; }
const wire::Layout& LayoutOf(const nav_msgs::Odometry*) { return wire::kOdometry; }
const wire::Layout& LayoutOf(const sensor_msgs::NavSatFix*) { return wire::kNavSatFix; }
const wire::Layout& LayoutOf(const sensor_msgs::LaserScan*) { return wire::kLaserScan; }
const wire::Layout& LayoutOf(const sensor_msgs::PointCloud2*) { return wire::kPointCloud2; }
const wire::Layout& LayoutOf(const tf2_msgs::TFMessage*) { return wire::kTfMessage; }
const wire::Layout& LayoutOf(const geometry_msgs::PoseStamped*) { return wire::kPoseStamped; }
const wire::Layout& LayoutOf(const geometry_msgs::PoseWithCovarianceStamped*) {
  return wire::kPoseWithCovarianceStamped;
}

// The stream rosbag::MessageInstance::write copies a message's serialized bytes into: the
// first `size` bytes of `buffer`, which grows to the largest message (a record lies within
// its chunk, at most 1 GiB) and is reused.
struct CopyStream {
  std::vector<std::uint8_t>* buffer;
  std::uint32_t size = 0;
  std::uint8_t* advance(std::uint32_t bytes) {
    if (bytes > (1u << 30)) {
      throw std::runtime_error("a message of " + std::to_string(bytes) + " bytes (at most 1 GiB)");
    }
    if (bytes > buffer->size()) buffer->resize(bytes);
    size = bytes;
    return buffer->data();
  }
};
}  // namespace

struct BagReader::Impl {
  rosbag::Bag bag;

  // Calls `f` for each message of `topic` (of one of `types`) in time order, with the
  // deserialized message and its record time. Each message's serialized bytes are checked
  // against the wire layout of M (wire::CheckMessage) before they are deserialized, so a
  // corrupt length prefix is an error, not an allocation of what it says. Errors name the
  // bag, topic and index.
  template <typename M>
  void ForEach(const BagReader& r, const std::string& topic,
               std::initializer_list<const char*> types,
               const std::function<void(const M&, const ros::Time&, long)>& f) const {
    const auto it = r.topics_.find(topic);
    if (it == r.topics_.end()) {
      std::string have;
      for (const auto& [name, info] : r.topics_)
        have += (have.empty() ? "" : ", ") + name + " (" + info.type + ")";
      throw std::runtime_error(r.path_ + ": topic '" + topic +
                               "' is not in the bag (topics: " + have + ")");
    }
    bool type_ok = false;
    std::string expected;
    for (const char* t : types) {
      type_ok = type_ok || it->second.type == t;
      expected += (expected.empty() ? "" : " or ") + std::string(t);
    }
    if (!type_ok) {
      throw std::runtime_error(r.path_ + ": topic '" + topic + "' has type " + it->second.type +
                               ", expected " + expected);
    }
    long index = 0;
    std::vector<std::uint8_t> bytes;  // one message's serialized bytes, reused
    try {
      rosbag::View view(bag, rosbag::TopicQuery(topic));
      for (const rosbag::MessageInstance& m : view) {
        if (!m.isType<M>()) throw std::runtime_error("cannot be read as " + expected);
        CopyStream copy{&bytes};
        m.write(copy);
        try {
          wire::CheckMessage(LayoutOf(static_cast<const M*>(nullptr)), bytes.data(), copy.size);
        } catch (const std::exception& e) {
          throw std::runtime_error("recorded at " + std::to_string(m.getTime().toSec()) +
                                   " s: " + e.what());
        }
        M msg;
        ros::serialization::IStream in(bytes.data(), copy.size);
        ros::serialization::deserialize(in, msg);
        f(msg, m.getTime(), index);
        ++index;
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(r.path_ + ": topic '" + topic + "', message " +
                               std::to_string(index) + ": " + e.what());
    }
    if (index != it->second.messages) {
      throw std::runtime_error(r.path_ + ": topic '" + topic + "': read " + std::to_string(index) +
                               " of " + std::to_string(it->second.messages) + " messages");
    }
  }

  // Every message of `topic` converted by `convert`, its record time into `record_s`.
  template <typename M, typename Convert>
  auto ReadAll(const BagReader& r, const std::string& topic,
               std::initializer_list<const char*> types, std::vector<double>* record_s,
               Convert convert) const {
    std::vector<decltype(convert(std::declval<const M&>()))> out;
    if (record_s) record_s->clear();
    ForEach<M>(r, topic, types, [&](const M& m, const ros::Time& t, long) {
      out.push_back(convert(m));
      Record(t, record_s);
    });
    return out;
  }
};

BagReader::BagReader(const std::string& path) : impl_(std::make_unique<Impl>()), path_(path) {
  CheckBagStructure(path);  // before librosbag allocates what the lengths say
  try {
    impl_->bag.open(path, rosbag::bagmode::Read);
    rosbag::View view(impl_->bag);
    for (const rosbag::ConnectionInfo* c : view.getConnections())
      topics_[c->topic].type = c->datatype;
    for (auto& [topic, info] : topics_) {
      info.messages = static_cast<long>(rosbag::View(impl_->bag, rosbag::TopicQuery(topic)).size());
    }
    if (view.size() > 0) {
      begin_s_ = view.getBeginTime().toSec();
      end_s_ = view.getEndTime().toSec();
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read the bag (" + e.what() + ")");
  }
}

BagReader::~BagReader() = default;

std::optional<Eigen::Isometry3d> BagReader::Mount(const std::string& child_frame) const {
  for (const char* topic : {"/tf_static", "/tf"}) {
    if (!HasTopic(topic)) continue;
    for (const msg::Transform& t : ReadTransforms(topic)) {
      if (t.child_frame_id == child_frame) return t.T_parent_child;
    }
  }
  return std::nullopt;
}

std::vector<msg::Imu> BagReader::ReadImu(const std::string& topic,
                                         std::vector<double>* record_s) const {
  return impl_->ReadAll<sensor_msgs::Imu>(*this, topic, {"sensor_msgs/Imu"}, record_s,
                                          [](const sensor_msgs::Imu& m) { return ros_in::Imu(m); });
}

std::vector<msg::Odometry> BagReader::ReadOdometry(const std::string& topic,
                                                   std::vector<double>* record_s) const {
  return impl_->ReadAll<nav_msgs::Odometry>(
      *this, topic, {"nav_msgs/Odometry"}, record_s,
      [](const nav_msgs::Odometry& m) { return ros_in::Odometry(m); });
}

std::vector<msg::GpsFix> BagReader::ReadNavSatFix(const std::string& topic,
                                                  std::vector<double>* record_s) const {
  return impl_->ReadAll<sensor_msgs::NavSatFix>(
      *this, topic, {"sensor_msgs/NavSatFix"}, record_s,
      [](const sensor_msgs::NavSatFix& m) { return ros_in::Gps(m); });
}

std::vector<msg::LaserScan> BagReader::ReadLaserScans(const std::string& topic,
                                                      std::vector<double>* record_s) const {
  return impl_->ReadAll<sensor_msgs::LaserScan>(
      *this, topic, {"sensor_msgs/LaserScan"}, record_s,
      [](const sensor_msgs::LaserScan& m) { return ros_in::Scan(m); });
}

std::vector<msg::PointCloud> BagReader::ReadPointClouds(const std::string& topic,
                                                        std::vector<double>* record_s) const {
  return impl_->ReadAll<sensor_msgs::PointCloud2>(
      *this, topic, {"sensor_msgs/PointCloud2"}, record_s,
      [](const sensor_msgs::PointCloud2& m) { return ros_in::Cloud(m); });
}

std::vector<msg::Transform> BagReader::ReadTransforms(const std::string& topic,
                                                      std::vector<double>* record_s) const {
  std::vector<msg::Transform> out;
  if (record_s) record_s->clear();
  // tf/tfMessage has the same definition and md5sum as tf2_msgs/TFMessage.
  impl_->ForEach<tf2_msgs::TFMessage>(
      *this, topic, {"tf2_msgs/TFMessage", "tf/tfMessage"},
      [&](const tf2_msgs::TFMessage& m, const ros::Time& t, long) {
        for (const geometry_msgs::TransformStamped& ts : m.transforms) {
          out.push_back(ros_in::Transform(ts));
          Record(t, record_s);
        }
      });
  return out;
}

std::vector<msg::Pose> BagReader::ReadPoses(const std::string& topic,
                                            std::vector<double>* record_s) const {
  const auto it = topics_.find(topic);
  const std::string type = it == topics_.end() ? "" : it->second.type;
  if (type == "nav_msgs/Odometry") {
    return impl_->ReadAll<nav_msgs::Odometry>(
        *this, topic, {"nav_msgs/Odometry"}, record_s, [](const nav_msgs::Odometry& m) {
          msg::Pose p;
          p.header = ros_in::Header(m.header);
          p.T_frame_body = ros_in::Pose(m.pose.pose.position, m.pose.pose.orientation);
          return p;
        });
  }
  if (type == "geometry_msgs/PoseWithCovarianceStamped") {
    return impl_->ReadAll<geometry_msgs::PoseWithCovarianceStamped>(
        *this, topic, {"geometry_msgs/PoseWithCovarianceStamped"}, record_s,
        [](const geometry_msgs::PoseWithCovarianceStamped& m) { return ros_in::Pose(m); });
  }
  return impl_->ReadAll<geometry_msgs::PoseStamped>(
      *this, topic,
      {"geometry_msgs/PoseStamped", "geometry_msgs/PoseWithCovarianceStamped", "nav_msgs/Odometry"},
      record_s, [](const geometry_msgs::PoseStamped& m) { return ros_in::Pose(m); });
}

}  // namespace strnav::estimation
