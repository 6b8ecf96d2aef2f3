// The simulator's messages as ROS 1 messages, with the layout of bag_layout.h (topics,
// frames, stamps at bag::kEpochS + simulation time). One conversion for the two places
// that emit them: the bag recorder (bag_recorder.h) and the simulator's ROS node
// (apps/ros). This header includes ROS message headers: it is not installed, and only
// those two include it.
#pragma once

#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>

#include <nav_msgs/Odometry.h>
#include <tf2_msgs/TFMessage.h>

#include "strnav/vehicle/bag_layout.h"
#include "strnav/vehicle/simulator.h"

namespace strnav::vehicle::ros_out {

/// Simulation time t (s) as a ROS time: bag::kEpochS + t, exact to the nanosecond.
ros::Time Stamp(double t_s);
/// The static transforms base_link -> each enabled sensor's frame (for /tf_static).
tf2_msgs::TFMessage Mounts(const SensorSuite& sensors);
/// /ground_truth: the true pose in the map frame and the body-frame twist.
nav_msgs::Odometry GroundTruth(const GroundTruthMsg& m);
/// /wheel/encoders: speed and steering as a JointState (bag_layout.h).
sensor_msgs::JointState Encoders(const EncoderMsg& m);
/// /odom (planar: x, y, yaw; twist v, omega) and the matching odom -> base_link /tf.
nav_msgs::Odometry Odometry(const msg::Odometry& odom);
tf2_msgs::TFMessage OdometryTf(const nav_msgs::Odometry& odom);
sensor_msgs::Imu Imu(const msg::Imu& m);
sensor_msgs::NavSatFix Gps(const msg::GpsFix& m);
sensor_msgs::LaserScan Scan(const msg::LaserScan& m);
/// Fills `out` (its fields and buffer reused between calls) with the sweep `m`.
void Cloud(const msg::PointCloud& m, sensor_msgs::PointCloud2* out);

/// A simulator listener that turns every message into its ROS message and hands it to
/// `Sink`: an object with `template <class M> void operator()(const char* topic, double
/// t_s, const M& message)`, called with the simulation time the message is due (for
/// /points the sweep's last column, as a driver publishes it).
template <typename Sink>
class RosListener : public SimulatorListener {
 public:
  explicit RosListener(Sink sink) : sink_(std::move(sink)) {}
  Sink& sink() { return sink_; }

  void OnGroundTruth(const GroundTruthMsg& m) override {
    sink_(bag::kGroundTruthTopic, m.t_s, GroundTruth(m));
  }
  void OnEncoders(const EncoderMsg& m, const msg::Odometry& odom) override {
    sink_(bag::kEncodersTopic, m.t_s, Encoders(m));
    const nav_msgs::Odometry o = Odometry(odom);
    sink_(bag::kOdomTopic, odom.header.stamp_s, o);
    sink_(bag::kTfTopic, odom.header.stamp_s, OdometryTf(o));
  }
  void OnImu(const msg::Imu& m) override { sink_(bag::kImuTopic, m.header.stamp_s, Imu(m)); }
  void OnGps(const msg::GpsFix& m) override { sink_(bag::kGpsTopic, m.header.stamp_s, Gps(m)); }
  void OnScan(const msg::LaserScan& m) override {
    sink_(bag::kScanTopic, m.header.stamp_s, Scan(m));
  }
  void OnCloud(const msg::PointCloud& m, double complete_s) override {
    Cloud(m, &cloud_);
    sink_(bag::kCloudTopic, complete_s, cloud_);
  }

 private:
  Sink sink_;
  sensor_msgs::PointCloud2 cloud_;  // reused: its data buffer keeps its capacity
};

}  // namespace strnav::vehicle::ros_out
