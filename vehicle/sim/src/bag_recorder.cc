// The only file of strnav::sim that includes ROS headers: the ROS messages of the
// simulator (sim_ros_messages.h) and the bag recorder.
#include "strnav/vehicle/bag_recorder.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <boost/make_shared.hpp>

#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointField.h>

#include "strnav/common/atomic_file.h"
#include "strnav/vehicle/sim_ros_messages.h"

namespace strnav::vehicle {
namespace ros_out {
namespace {

static_assert(bag::kFloat32 == sensor_msgs::PointField::FLOAT32);
static_assert(bag::kUint16 == sensor_msgs::PointField::UINT16);
static_assert(sizeof(float) == 4 && sizeof(std::uint16_t) == 2);

std_msgs::Header Header(double t_s, const std::string& frame) {
  std_msgs::Header h;
  h.stamp = Stamp(t_s);
  h.frame_id = frame;
  return h;
}

geometry_msgs::Quaternion YawQuaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

nav_msgs::Odometry Planar(double t_s, const std::string& frame, const Pose2& pose, double v,
                          double vy, double yaw_rate) {
  nav_msgs::Odometry o;
  o.header = Header(t_s, frame);
  o.child_frame_id = bag::kBaseFrame;
  o.pose.pose.position.x = pose.x_m;
  o.pose.pose.position.y = pose.y_m;
  o.pose.pose.orientation = YawQuaternion(pose.yaw_rad);
  o.twist.twist.linear.x = v;
  o.twist.twist.linear.y = vy;
  o.twist.twist.angular.z = yaw_rate;
  return o;
}

// A covariance matrix into a ROS message's row-major array.
template <int N, typename Array>
void Copy(const Eigen::Matrix<double, N, N>& m, Array* out) {
  static_assert(sizeof(Array) / sizeof(double) == N * N);
  for (int r = 0; r < N; ++r)
    for (int c = 0; c < N; ++c) (*out)[static_cast<size_t>(r * N + c)] = m(r, c);
}

geometry_msgs::TransformStamped MountTransform(const Mount& m, const char* child) {
  geometry_msgs::TransformStamped t;
  t.header = Header(0.0, bag::kBaseFrame);
  t.child_frame_id = child;
  const Eigen::Isometry3d T = m.T_base_sensor();
  const Eigen::Quaterniond q(T.linear());
  t.transform.translation.x = T.translation().x();
  t.transform.translation.y = T.translation().y();
  t.transform.translation.z = T.translation().z();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

}  // namespace

ros::Time Stamp(double t_s) {
  // The epoch plus t in integer nanoseconds: 1e9 + t as a double would keep t to 1e-7 s.
  return ros::Time(static_cast<std::uint32_t>(bag::kEpochS), 0) + ros::Duration(t_s);
}

tf2_msgs::TFMessage Mounts(const SensorSuite& sensors) {
  tf2_msgs::TFMessage tf;
  if (sensors.imu.enabled)
    tf.transforms.push_back(MountTransform(sensors.imu.mount, bag::kImuFrame));
  if (sensors.lidar_2d.enabled) {
    tf.transforms.push_back(MountTransform(sensors.lidar_2d.mount, bag::kLaserFrame));
  }
  if (sensors.lidar_3d.enabled) {
    tf.transforms.push_back(MountTransform(sensors.lidar_3d.mount, bag::kLidarFrame));
  }
  if (sensors.gps.enabled)
    tf.transforms.push_back(MountTransform(sensors.gps.mount, bag::kGpsFrame));
  return tf;
}

nav_msgs::Odometry GroundTruth(const GroundTruthMsg& m) {
  const PlantState& s = m.state;
  return Planar(m.t_s, bag::kWorldFrame, s.pose, s.v_mps, s.lateral_velocity_mps, s.yaw_rate_radps);
}

sensor_msgs::JointState Encoders(const EncoderMsg& m) {
  sensor_msgs::JointState j;
  j.header = Header(m.t_s, bag::kBaseFrame);
  j.name = {bag::kSpeedJoint, bag::kSteerJoint};
  j.position = {0.0, m.steer_rad};
  j.velocity = {m.speed_mps, 0.0};
  return j;
}

nav_msgs::Odometry Odometry(const msg::Odometry& odom) {
  const Eigen::Vector3d& p = odom.T_frame_child.translation();
  nav_msgs::Odometry o = Planar(odom.header.stamp_s, odom.header.frame_id,
                                {p.x(), p.y(), msg::Yaw(odom.T_frame_child)},
                                odom.linear_velocity_mps.x(), 0.0, odom.angular_velocity_radps.z());
  o.child_frame_id = odom.child_frame_id;
  return o;
}

tf2_msgs::TFMessage OdometryTf(const nav_msgs::Odometry& o) {
  tf2_msgs::TFMessage tf;
  geometry_msgs::TransformStamped tr;
  tr.header = o.header;
  tr.child_frame_id = o.child_frame_id;
  tr.transform.translation.x = o.pose.pose.position.x;
  tr.transform.translation.y = o.pose.pose.position.y;
  tr.transform.rotation = o.pose.pose.orientation;
  tf.transforms.push_back(tr);
  return tf;
}

sensor_msgs::Imu Imu(const msg::Imu& m) {
  sensor_msgs::Imu i;
  i.header = Header(m.header.stamp_s, m.header.frame_id);
  if (m.has_orientation) {
    i.orientation.x = m.orientation.x();
    i.orientation.y = m.orientation.y();
    i.orientation.z = m.orientation.z();
    i.orientation.w = m.orientation.w();
    Copy(m.orientation_covariance, &i.orientation_covariance);
  } else {
    i.orientation_covariance[0] = -1.0;  // no orientation (REP 145)
  }
  i.angular_velocity.x = m.angular_velocity_radps.x();
  i.angular_velocity.y = m.angular_velocity_radps.y();
  i.angular_velocity.z = m.angular_velocity_radps.z();
  Copy(m.angular_velocity_covariance, &i.angular_velocity_covariance);
  i.linear_acceleration.x = m.linear_acceleration_mps2.x();
  i.linear_acceleration.y = m.linear_acceleration_mps2.y();
  i.linear_acceleration.z = m.linear_acceleration_mps2.z();
  Copy(m.linear_acceleration_covariance, &i.linear_acceleration_covariance);
  return i;
}

sensor_msgs::NavSatFix Gps(const msg::GpsFix& m) {
  sensor_msgs::NavSatFix f;
  f.header = Header(m.header.stamp_s, m.header.frame_id);
  f.status.status = static_cast<std::int8_t>(m.status);
  f.status.service = static_cast<std::uint16_t>(m.service);
  f.latitude = m.latitude_deg;
  f.longitude = m.longitude_deg;
  f.altitude = m.altitude_m;
  Copy(m.position_covariance_m2, &f.position_covariance);
  f.position_covariance_type = static_cast<std::uint8_t>(m.position_covariance_type);
  return f;
}

sensor_msgs::LaserScan Scan(const msg::LaserScan& m) {
  sensor_msgs::LaserScan s;
  s.header = Header(m.header.stamp_s, m.header.frame_id);
  s.angle_min = static_cast<float>(m.angle_min_rad);
  s.angle_increment = static_cast<float>(m.angle_increment_rad);
  s.angle_max = static_cast<float>(m.angle_max_rad);
  s.time_increment = static_cast<float>(m.time_increment_s);
  s.scan_time = static_cast<float>(m.scan_time_s);
  s.range_min = static_cast<float>(m.range_min_m);
  s.range_max = static_cast<float>(m.range_max_m);
  s.ranges = m.ranges_m;
  s.intensities = m.intensities;
  return s;
}

void Cloud(const msg::PointCloud& m, sensor_msgs::PointCloud2* out) {
  sensor_msgs::PointCloud2& c = *out;
  if (c.fields.empty()) {
    c.height = 1;
    c.is_bigendian = false;
    c.is_dense = true;
    c.point_step = bag::kPointStep;
    for (const bag::CloudField& f : bag::kCloudFields) {
      sensor_msgs::PointField pf;
      pf.name = f.name;
      pf.offset = f.offset;
      pf.datatype = f.datatype;
      pf.count = 1;
      c.fields.push_back(pf);
    }
  }
  c.header = Header(m.header.stamp_s, m.header.frame_id);
  c.width = static_cast<std::uint32_t>(m.points.size());
  c.row_step = c.width * bag::kPointStep;
  c.data.resize(c.row_step);
  std::uint8_t* p = c.data.data();
  for (const msg::CloudPoint& q : m.points) {
    std::memcpy(p + 0, &q.x_m, 4);
    std::memcpy(p + 4, &q.y_m, 4);
    std::memcpy(p + 8, &q.z_m, 4);
    std::memcpy(p + 12, &q.intensity, 4);
    std::memcpy(p + 16, &q.ring, 2);
    std::memcpy(p + 18, &q.time_s, 4);
    p += bag::kPointStep;
  }
}

}  // namespace ros_out

namespace {
// Writes each message to the bag at its due time and counts it per topic.
struct BagSink {
  rosbag::Bag* bag;
  std::map<std::string, long>* counts;
  template <typename M>
  void operator()(const char* topic, double t_s, const M& message) {
    bag->write(topic, ros_out::Stamp(t_s), message);
    ++(*counts)[topic];
  }
};
}  // namespace

struct BagRecorder::Impl {
  rosbag::Bag bag;
  std::unique_ptr<TempFile> tmp;  // removed unless committed
  bool closed = false;
  std::unique_ptr<ros_out::RosListener<BagSink>> out;
};

BagRecorder::BagRecorder(const std::string& path, const SensorSuite& sensors)
    : impl_(std::make_unique<Impl>()), path_(path) {
  impl_->tmp = std::make_unique<TempFile>(path);
  try {
    impl_->bag.open(impl_->tmp->Path(), rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot write the bag (" + e.what() + ")");
  }
  impl_->out = std::make_unique<ros_out::RosListener<BagSink>>(BagSink{&impl_->bag, &counts_});
  // Latched, as tf2's static broadcaster publishes it (rosbag play then latches it too).
  auto header = boost::make_shared<ros::M_string>();
  (*header)["type"] = ros::message_traits::datatype<tf2_msgs::TFMessage>();
  (*header)["md5sum"] = ros::message_traits::md5sum<tf2_msgs::TFMessage>();
  (*header)["message_definition"] = ros::message_traits::definition<tf2_msgs::TFMessage>();
  (*header)["callerid"] = "/strnav_sim";
  (*header)["latching"] = "1";
  impl_->bag.write(bag::kTfStaticTopic, ros_out::Stamp(0.0), ros_out::Mounts(sensors), header);
  ++counts_[bag::kTfStaticTopic];
}

BagRecorder::~BagRecorder() {
  if (impl_->closed) return;
  try {
    impl_->bag.close();
  } catch (...) {
  }
}

void BagRecorder::Close() {
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    throw std::runtime_error(path_ + ": cannot write the bag (" + e.what() + ")");
  }
  impl_->closed = true;
  impl_->tmp->Commit();
}

void BagRecorder::OnGroundTruth(const GroundTruthMsg& m) { impl_->out->OnGroundTruth(m); }
void BagRecorder::OnEncoders(const EncoderMsg& m, const msg::Odometry& odom) {
  impl_->out->OnEncoders(m, odom);
}
void BagRecorder::OnImu(const msg::Imu& m) { impl_->out->OnImu(m); }
void BagRecorder::OnGps(const msg::GpsFix& m) { impl_->out->OnGps(m); }
void BagRecorder::OnScan(const msg::LaserScan& m) { impl_->out->OnScan(m); }
void BagRecorder::OnCloud(const msg::PointCloud& m, double complete_s) {
  impl_->out->OnCloud(m, complete_s);
}

double RecordScenarioBag(const Scenario& sc, const std::string& path) {
  Simulator sim(sc.sim, sc.scene, sc.seed);
  BagRecorder bag(path, sc.sim.sensors);
  sim.set_listener(&bag);
  sim.Reset(sc.start);
  const long steps = std::lround(sc.duration_s * sc.sim.rate_hz);
  double distance_m = 0.0;
  for (long n = 0; n < steps; ++n) {
    const DriveSegment cmd = sc.CommandAt(sim.time_s());
    const Pose2 before = sim.state().pose;
    sim.Step(cmd.v_mps, cmd.steer_rad);
    distance_m += std::hypot(sim.state().pose.x_m - before.x_m, sim.state().pose.y_m - before.y_m);
  }
  bag.Close();
  return distance_m;
}

}  // namespace strnav::vehicle
