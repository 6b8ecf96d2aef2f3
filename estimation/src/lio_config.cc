// LoadLioOptions (YAML): see lio.h.
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "strnav/estimation/lio.h"
#include "yaml_file.h"

namespace strnav::estimation {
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

}  // namespace strnav::estimation
