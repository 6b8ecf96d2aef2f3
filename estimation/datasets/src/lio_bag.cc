// ReadLioBag: the LIO's inputs from a ROS1 bag, through bag_reader.h (see lio_bag.h).
#include "strnav/estimation/lio_bag.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "bag_screen.h"
#include "strnav/estimation/bag_reader.h"

namespace strnav::estimation {
namespace {

opt::SE3 ToSE3(const Eigen::Isometry3d& T) {
  return opt::SE3(Eigen::Quaterniond(T.linear()), T.translation());
}

}  // namespace

LioSequence ReadLioBag(const std::string& path, bool require_imu, const std::string& imu_topic,
                       const std::string& cloud_topic) {
  const BagReader bag(path);
  LioSequence seq;
  const bool has_imu = bag.HasTopic(imu_topic);
  if (require_imu && !has_imu) {
    // The reader's message names the topics present.
    (void)bag.ReadImu(imu_topic);
  }
  // A message the LIO cannot use is an error naming it: its stamp far from its record
  // time or behind the previous one, a value out of its physical range.
  auto check = [&](const std::string& topic, size_t i, double stamp, double record, double previous,
                   const std::string& value_problem) {
    std::string why = screen::Stamp(stamp, record);
    if (why.empty() && i > 0 && stamp < previous)
      why = "time goes backwards (" + std::to_string(stamp) + " s after " +
            std::to_string(previous) + " s)";
    if (why.empty()) why = value_problem;
    if (!why.empty()) {
      throw std::runtime_error(path + ": " + topic + ": message " + std::to_string(i) + " at " +
                               std::to_string(stamp) + " s: " + why);
    }
  };
  std::string imu_frame;
  std::vector<double> record;
  if (has_imu) {
    const std::vector<msg::Imu> imu = bag.ReadImu(imu_topic, &record);
    for (size_t i = 0; i < imu.size(); ++i) {
      const msg::Imu& m = imu[i];
      std::string why = screen::Within("angular rate", m.angular_velocity_radps.stableNorm(),
                                       screen::kMaxRate_radps, "rad/s");
      if (why.empty())
        why = screen::Within("specific force", m.linear_acceleration_mps2.stableNorm(),
                             screen::kMaxSpecificForce_mps2, "m/s^2");
      check(imu_topic, i, m.header.stamp_s, record[i], i > 0 ? imu[i - 1].header.stamp_s : 0.0,
            why);
      seq.imu.push_back(m);
      imu_frame = m.header.frame_id;
    }
  }
  std::string lidar_frame;
  const std::vector<msg::PointCloud> clouds = bag.ReadPointClouds(cloud_topic, &record);
  for (size_t i = 0; i < clouds.size(); ++i) {
    const msg::PointCloud& m = clouds[i];
    if (!m.has_time) {
      throw std::runtime_error(path + ": " + cloud_topic +
                               ": the clouds have no per-point 'time' field (needed to deskew)");
    }
    // A point's time: seconds from the cloud's stamp (NaN: no return, as a NaN point).
    std::string why;
    for (const msg::CloudPoint& p : m.points) {
      if (std::isnan(p.time_s)) continue;
      why = screen::Within("a point's time offset", p.time_s, screen::kMaxPointTime_s, "s");
      if (!why.empty()) break;
    }
    check(cloud_topic, i, m.header.stamp_s, record[i], i > 0 ? clouds[i - 1].header.stamp_s : 0.0,
          why);
    lidar_frame = m.header.frame_id;
    seq.scans.push_back(m);
  }
  if (seq.scans.empty()) throw std::runtime_error(path + ": " + cloud_topic + ": no cloud");
  // Mounts: base -> sensor frames from /tf_static (and /tf, when static has none).
  const auto mount_of = [&](const std::string& frame) {
    if (const auto T = bag.Mount(frame)) return ToSE3(*T);
    throw std::runtime_error(path + ": no transform to the sensor frame '" + frame +
                             "' in /tf_static or /tf");
  };
  const opt::SE3 T_base_lidar = mount_of(lidar_frame);
  if (has_imu) {
    seq.T_base_imu = mount_of(imu_frame);
    seq.T_imu_lidar = seq.T_base_imu.Inverse() * T_base_lidar;
  } else {
    seq.T_base_imu = T_base_lidar;  // the body is the LiDAR
  }
  if (bag.HasTopic("/ground_truth")) {
    const std::vector<msg::Odometry> truth = bag.ReadOdometry("/ground_truth", &record);
    for (size_t i = 0; i < truth.size(); ++i) {
      const msg::Odometry& m = truth[i];
      check("/ground_truth", i, m.header.stamp_s, record[i],
            i > 0 ? truth[i - 1].header.stamp_s : 0.0,
            screen::Within("a coordinate", screen::Largest(m.T_frame_child.translation()),
                           screen::kMaxPosition_m, "m"));
      StampedPose p;
      p.t_s = m.header.stamp_s;
      p.position = m.T_frame_child.translation();
      p.orientation = Eigen::Quaterniond(m.T_frame_child.linear()).normalized();
      seq.ground_truth.push_back(p);
    }
  }
  if (bag.HasTopic("/odom")) {
    const std::vector<msg::Odometry> wheel = bag.ReadOdometry("/odom", &record);
    for (size_t i = 0; i < wheel.size(); ++i) {
      const msg::Odometry& m = wheel[i];
      check("/odom", i, m.header.stamp_s, record[i], i > 0 ? wheel[i - 1].header.stamp_s : 0.0,
            screen::Within("speed", m.linear_velocity_mps.x(), screen::kMaxSpeed_mps, "m/s"));
      seq.wheel.push_back(m);
    }
  }
  return seq;
}

}  // namespace strnav::estimation
