#include "strnav/vehicle/vehicle_config.h"

#include <cmath>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace strnav::vehicle {
namespace {

[[noreturn]] void Fail(const std::string& file, const YAML::Mark& mark, const std::string& what) {
  throw std::runtime_error(file + ":" + std::to_string(mark.line + 1) + ": " + what);
}

double Positive(const std::string& file, const YAML::Node& key, const YAML::Node& value,
                double max = INFINITY) {
  double v = 0.0;
  try {
    v = value.as<double>();
  } catch (const YAML::Exception&) {
    Fail(file, value.Mark(), "key '" + key.as<std::string>() + "' needs a number");
  }
  if (!(v > 0.0 && v <= max) || !std::isfinite(v)) {
    Fail(file, value.Mark(),
         "key '" + key.as<std::string>() + "' = " + std::to_string(v) + " must be in (0, " +
             std::to_string(max) + "]");
  }
  return v;
}

}  // namespace

VehicleConfig LoadVehicleConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open");
  } catch (const YAML::Exception& e) {
    Fail(path, e.mark, e.msg);
  }
  VehicleConfig c;
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw std::runtime_error(path + ": expected a mapping of vehicle keys");
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "wheelbase_m") {
      c.ackermann.wheelbase_m = Positive(path, kv.first, kv.second);
    } else if (key == "max_steer_rad") {
      c.ackermann.max_steer_rad = Positive(path, kv.first, kv.second, 1.5);
    } else if (key == "max_speed_mps") {
      c.ackermann.max_speed_mps = Positive(path, kv.first, kv.second);
    } else if (key == "half_width_m") {
      c.half_width_m = Positive(path, kv.first, kv.second);
    } else if (key == "control_rate_hz") {
      c.control_rate_hz = Positive(path, kv.first, kv.second);
    } else if (key == "mpc_horizon") {
      const double h = Positive(path, kv.first, kv.second, 1000);
      if (h != std::floor(h)) Fail(path, kv.second.Mark(), "key 'mpc_horizon' must be an integer");
      c.mpc_horizon = static_cast<int>(h);
    } else {
      Fail(path, kv.first.Mark(), "unknown key '" + key + "'");
    }
  }
  return c;
}

}  // namespace strnav::vehicle
