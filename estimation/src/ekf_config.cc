// LoadEkfConfig: robot_localization's parameter names in a YAML file.
#include <cmath>
#include <set>
#include <stdexcept>

#include "strnav/common/params.h"
#include "strnav/estimation/ekf.h"
#include "yaml_file.h"

namespace strnav::estimation {
namespace {

// The largest magnitude of a covariance entry read ((unit of the variable)^2, per second
// for the process noise).
constexpr double kMaxCovariance = 1e6;

struct Reader : ParamReader {
  /// A finite number within [lo, hi] (`unit` for the message), else "KEY: V is not <= hi
  /// unit" (or >= lo).
  double Within(const YAML::Node& n, const std::string& key, double lo, double hi,
                const char* unit) const {
    const double v = Scalar<double>(n, key);
    const std::string why = params::Between(lo, hi).Check(v);
    if (!why.empty()) Fail(key, why + (*unit ? std::string(" ") + unit : ""));
    return v;
  }
  std::vector<double> Numbers(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) Fail(key, "expected a list of numbers");
    std::vector<double> v;
    for (const YAML::Node& e : n) v.push_back(Scalar<double>(e, key));
    return v;
  }
  EkfMatrix Matrix15(const YAML::Node& n, const std::string& key) const {
    const std::vector<double> v = Numbers(n, key);
    EkfMatrix M = EkfMatrix::Zero();
    if (v.size() == 225) {
      for (int k = 0; k < 225; ++k) M(k / 15, k % 15) = v[static_cast<size_t>(k)];
    } else if (v.size() == 15) {
      for (int k = 0; k < 15; ++k) M(k, k) = v[static_cast<size_t>(k)];
    } else {
      Fail(key, "expected 225 numbers (15x15, row-major) or 15 (the diagonal), got " +
                    std::to_string(v.size()));
    }
    for (int i = 0; i < 15; ++i) {
      for (int j = 0; j < 15; ++j) {
        const double x = M(i, j);
        const bool ok = std::isfinite(x) && std::abs(x) <= kMaxCovariance && (i != j || x >= 0.0);
        if (!ok) {
          const double lo = i == j ? 0.0 : -kMaxCovariance;
          Fail(key, "entry (" + std::to_string(i) + ", " + std::to_string(j) +
                        "): " + params::Between(lo, kMaxCovariance).Check(x));
        }
      }
    }
    return M;
  }
};

}  // namespace

EkfConfig LoadEkfConfig(const std::string& path) {
  const YAML::Node root = LoadYamlFile(path);
  if (!root.IsMap()) throw std::runtime_error(path + ": expected a map of parameters");
  const Reader r{{path, root}};
  EkfConfig c;
  static const std::set<std::string> kIgnored = {"map_frame",
                                                 "odom_frame",
                                                 "base_link_frame",
                                                 "world_frame",
                                                 "transform_time_offset",
                                                 "transform_timeout",
                                                 "print_diagnostics",
                                                 "debug",
                                                 "debug_out_file",
                                                 "publish_tf"};
  std::set<std::string> used;
  auto get = [&](const std::string& key) {
    used.insert(key);
    return root[key];
  };
  if (auto n = get("frequency")) c.frequency_hz = r.Scalar<double>(n, "frequency");
  if (!(c.frequency_hz > 0 && c.frequency_hz <= 1000.0))
    r.Fail("frequency", "must be within (0, 1000] Hz");
  if (auto n = get("sensor_timeout"))
    c.sensor_timeout_s = r.Within(n, "sensor_timeout", 1e-3, 3600.0, "s");
  if (auto n = get("two_d_mode")) c.options.two_d_mode = r.Scalar<bool>(n, "two_d_mode");
  if (auto n = get("gravitational_acceleration"))
    c.gravity_mps2 = r.Within(n, "gravitational_acceleration", 0.0, 100.0, "m/s^2");
  if (auto n = get("process_noise_covariance"))
    c.options.process_noise = r.Matrix15(n, "process_noise_covariance");
  if (auto n = get("initial_estimate_covariance"))
    c.options.initial_covariance = r.Matrix15(n, "initial_estimate_covariance");

  for (const auto& [prefix, kind] : {std::pair{"odom", EkfSensorConfig::Kind::kOdometry},
                                     std::pair{"imu", EkfSensorConfig::Kind::kImu}}) {
    for (int k = 0;; ++k) {
      const std::string name = prefix + std::to_string(k);
      const YAML::Node topic = get(name);
      if (!topic) break;
      EkfSensorConfig s;
      s.kind = kind;
      s.name = name;
      s.topic = r.Scalar<std::string>(topic, name);
      const std::string config_key = name + "_config";
      const YAML::Node mask = get(config_key);
      if (!mask) r.Fail(config_key, "missing (15 booleans: the fused variables)");
      if (!mask.IsSequence() || mask.size() != 15) r.Fail(config_key, "expected 15 booleans");
      for (int i = 0; i < 15; ++i) s.mask[i] = r.Scalar<bool>(mask[i], config_key);
      auto flag = [&](const std::string& suffix, bool* out) {
        if (auto n = get(name + suffix)) *out = r.Scalar<bool>(n, name + suffix);
      };
      // A rejection threshold: a Mahalanobis distance (absent: none).
      auto number = [&](const std::string& suffix, double* out) {
        if (auto n = get(name + suffix)) *out = r.Within(n, name + suffix, 1e-6, 1e6, "");
      };
      flag("_differential", &s.differential);
      flag("_relative", &s.relative);
      if (kind == EkfSensorConfig::Kind::kImu) {
        flag("_remove_gravitational_acceleration", &s.remove_gravitational_acceleration);
        number("_linear_acceleration_rejection_threshold",
               &s.linear_acceleration_rejection_threshold);
      }
      number("_pose_rejection_threshold", &s.pose_rejection_threshold);
      number("_twist_rejection_threshold", &s.twist_rejection_threshold);
      get(name + "_queue_size");  // accepted, not needed offline
      if (auto n = get(name + "_mount")) {
        const std::vector<double> v = r.Numbers(n, name + "_mount");
        if (v.size() != 6) r.Fail(name + "_mount", "expected [x, y, z, roll, pitch, yaw]");
        static const char* const kParts[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
        for (size_t i = 0; i < 6; ++i) {
          const double limit = i < 3 ? 100.0 : 2.0 * M_PI;  // m, rad
          if (!(std::isfinite(v[i]) && std::abs(v[i]) <= limit)) {
            r.Fail(name + "_mount", std::string(kParts[i]) + ": " +
                                        params::Between(-limit, limit).Check(v[i]) +
                                        (i < 3 ? " m" : " rad"));
          }
        }
        s.T_base_sensor.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
        s.T_base_sensor.linear() = (Eigen::AngleAxisd(v[5], Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(v[4], Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
      }
      c.sensors.push_back(s);
    }
  }
  r.RejectUnknown(root, [&](const std::string& k) { return used.count(k) || kIgnored.count(k); });
  if (c.sensors.empty()) throw std::runtime_error(path + ": no sensor (odom0, imu0, ...)");
  return c;
}

}  // namespace strnav::estimation
