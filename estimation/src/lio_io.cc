// LoadLioOptions (YAML) and ReadLioBag (ROS1 bags through bag_reader.h): see lio.h.
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "strnav/estimation/bag_reader.h"
#include "strnav/estimation/lio.h"
#include "yaml_file.h"

namespace strnav::estimation {
namespace {

opt::SE3 ToSE3(const Eigen::Isometry3d& T) {
  return opt::SE3(Eigen::Quaterniond(T.linear()), T.translation());
}

}  // namespace

LioOptions LoadLioOptions(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  LioOptions o;
  if (root.IsNull()) return o;
  if (!root.IsMap()) throw std::runtime_error(path + ": expected a map of LIO options");
  std::map<std::string, double*> numbers = {
      {"min_range_m", &o.min_range_m},
      {"max_range_m", &o.max_range_m},
      {"scan_voxel_m", &o.scan_voxel_m},
      {"map_voxel_m", &o.map_voxel_m},
      {"map_radius_m", &o.map_radius_m},
      {"max_plane_distance_m", &o.max_plane_distance_m},
      {"max_plane_thickness_m", &o.max_plane_thickness_m},
      {"min_plane_width_m", &o.min_plane_width_m},
      {"loss_scale_m", &o.loss_scale_m},
      {"point_sigma_m", &o.point_sigma_m},
      {"point_angular_sigma_rad", &o.point_angular_sigma_rad},
      {"convergence_m", &o.convergence_m},
      {"convergence_rad", &o.convergence_rad},
      {"degeneracy_threshold", &o.degeneracy_threshold},
      {"gravity_mps2", &o.gravity_mps2},
      {"init_static_s", &o.init_static_s},
      {"prior_velocity_sigma_mps", &o.prior_velocity_sigma_mps},
      {"map_drift_rotation_sigma", &o.map_drift_rotation_sigma},
      {"prior_rotation_sigma_rad", &o.prior_rotation_sigma_rad},
      {"prior_gyro_bias_sigma", &o.prior_gyro_bias_sigma},
      {"prior_accel_bias_sigma", &o.prior_accel_bias_sigma},
      {"cv_prior_translation_sigma_m", &o.cv_prior_translation_sigma_m},
      {"cv_prior_rotation_sigma_rad", &o.cv_prior_rotation_sigma_rad},
      {"wheel_speed_sigma_mps", &o.wheel_speed_sigma_mps},
      {"wheel_lateral_sigma_mps", &o.wheel_lateral_sigma_mps},
      {"wheel_prior_velocity_sigma_mps", &o.wheel_prior_velocity_sigma_mps},
      {"nhc_vertical_sigma_mps", &o.nhc_vertical_sigma_mps}};
  std::map<std::string, int*> integers = {
      {"map_update_every", &o.map_update_every},       {"plane_neighbors", &o.plane_neighbors},
      {"max_iterations", &o.max_iterations},           {"ceres_iterations", &o.ceres_iterations},
      {"min_correspondences", &o.min_correspondences}, {"num_threads", &o.num_threads}};
  std::map<std::string, double*> noise = {{"gyro_noise_density", &o.imu_noise.gyro_noise_density},
                                          {"accel_noise_density", &o.imu_noise.accel_noise_density},
                                          {"gyro_random_walk", &o.imu_noise.gyro_random_walk},
                                          {"accel_random_walk", &o.imu_noise.accel_random_walk}};
  std::map<std::string, bool*> booleans = {{"lidar_only", &o.lidar_only},
                                           {"marginal_prior", &o.marginal_prior},
                                           {"imu_tilt", &o.imu_tilt}};
  const ParamReader r{path};
  r.RejectUnknown(root, [&](const std::string& k) {
    return numbers.count(k) || integers.count(k) || booleans.count(k) || k == "loss" ||
           k == "imu_noise";
  });
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (numbers.count(key)) {
      *numbers[key] = r.Scalar<double>(v, key);
      if (!std::isfinite(*numbers[key])) r.Fail(key, "must be finite");
    } else if (integers.count(key)) {
      *integers[key] = r.Scalar<int>(v, key);
    } else if (booleans.count(key)) {
      *booleans[key] = r.Scalar<bool>(v, key);
    } else if (key == "loss") {
      const std::string s = r.Scalar<std::string>(v, key);
      if (s == "cauchy") {
        o.loss = RobustLoss::kCauchy;
      } else if (s == "huber") {
        o.loss = RobustLoss::kHuber;
      } else if (s == "none") {
        o.loss = RobustLoss::kNone;
      } else {
        r.Fail(key, "'" + s + "' is not one of cauchy, huber, none");
      }
    } else {  // imu_noise
      if (!v.IsMap()) r.Fail(key, "expected a map");
      r.RejectUnknown(
          v, [&](const std::string& k) { return noise.count(k) > 0; }, key + ".");
      for (const auto& nv : v) {
        const std::string k = nv.first.as<std::string>();
        *noise[k] = r.Scalar<double>(nv.second, key + "." + k);
      }
    }
  }
  try {
    ValidateLioOptions(o);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  return o;
}

LioSequence ReadLioBag(const std::string& path, bool require_imu, const std::string& imu_topic,
                       const std::string& cloud_topic) {
  const BagReader bag(path);
  LioSequence seq;
  const bool has_imu = bag.HasTopic(imu_topic);
  if (require_imu && !has_imu) {
    // The reader's message names the topics present.
    (void)bag.ReadImu(imu_topic);
  }
  std::string imu_frame;
  if (has_imu) {
    for (const ImuMessage& m : bag.ReadImu(imu_topic)) {
      if (!m.angular_velocity_radps.allFinite() || !m.linear_acceleration_mps2.allFinite()) {
        throw std::runtime_error(path + ": " + imu_topic + ": a non-finite sample at " +
                                 std::to_string(m.header.stamp_s) + " s");
      }
      if (!seq.imu.empty() && m.header.stamp_s < seq.imu.back().t_s) {
        throw std::runtime_error(path + ": " + imu_topic + ": time goes backwards at " +
                                 std::to_string(m.header.stamp_s) + " s");
      }
      seq.imu.push_back({m.header.stamp_s, m.angular_velocity_radps, m.linear_acceleration_mps2});
      imu_frame = m.header.frame_id;
    }
  }
  std::string lidar_frame;
  for (const PointCloudMessage& m : bag.ReadPointClouds(cloud_topic)) {
    if (!m.has_time) {
      throw std::runtime_error(path + ": " + cloud_topic +
                               ": the clouds have no per-point 'time' field (needed to deskew)");
    }
    LioScan s;
    s.t_s = m.header.stamp_s;
    s.points.reserve(m.points.size());
    s.time_s.reserve(m.points.size());
    for (const CloudPoint& p : m.points) {
      const Eigen::Vector3f v(p.x_m, p.y_m, p.z_m);
      if (!v.allFinite() || !std::isfinite(p.time_s)) continue;  // no return
      s.points.push_back(v);
      s.time_s.push_back(p.time_s);
    }
    lidar_frame = m.header.frame_id;
    seq.scans.push_back(std::move(s));
  }
  if (seq.scans.empty()) throw std::runtime_error(path + ": " + cloud_topic + ": no cloud");

  // Mounts: base -> sensor frames from /tf_static (and /tf, when static has none).
  std::map<std::string, Eigen::Isometry3d> mount;
  for (const char* topic : {"/tf_static", "/tf"}) {
    if (!bag.HasTopic(topic)) continue;
    for (const TransformMessage& t : bag.ReadTransforms(topic)) {
      if (t.child_frame_id == lidar_frame || t.child_frame_id == imu_frame) {
        if (!mount.count(t.child_frame_id)) mount[t.child_frame_id] = t.T_parent_child;
      }
    }
  }
  const auto mount_of = [&](const std::string& frame) {
    if (mount.count(frame)) return ToSE3(mount[frame]);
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
    for (const OdometryMessage& m : bag.ReadOdometry("/ground_truth")) {
      StampedPose p;
      p.t_s = m.header.stamp_s;
      p.position = m.T_frame_child.translation();
      p.orientation = Eigen::Quaterniond(m.T_frame_child.linear()).normalized();
      seq.ground_truth.push_back(p);
    }
  }
  if (bag.HasTopic("/odom")) {
    for (const OdometryMessage& m : bag.ReadOdometry("/odom")) {
      if (!std::isfinite(m.linear_velocity_mps.x())) {
        throw std::runtime_error(path + ": /odom: a non-finite speed at " +
                                 std::to_string(m.header.stamp_s) + " s");
      }
      if (!seq.wheel.empty() && m.header.stamp_s < seq.wheel.back().t_s) {
        throw std::runtime_error(path + ": /odom: time goes backwards at " +
                                 std::to_string(m.header.stamp_s) + " s");
      }
      seq.wheel.push_back({m.header.stamp_s, m.linear_velocity_mps.x()});
    }
  }
  return seq;
}

}  // namespace strnav::estimation
