#include "strnav/vehicle/vehicle_config.h"

#include "strnav/common/yaml_reader.h"

namespace strnav::vehicle {

VehicleConfig LoadVehicleConfig(const std::string& path) {
  yaml::MapReader r(path, yaml::LoadFile(path));
  VehicleConfig c;
  c.ackermann.wheelbase_m = r.Positive("wheelbase_m", c.ackermann.wheelbase_m);
  c.ackermann.max_steer_rad = r.Positive("max_steer_rad", c.ackermann.max_steer_rad, 1.5);
  c.ackermann.max_speed_mps = r.Positive("max_speed_mps", c.ackermann.max_speed_mps);
  c.half_width_m = r.Positive("half_width_m", c.half_width_m);
  c.control_rate_hz = r.Positive("control_rate_hz", c.control_rate_hz);
  c.mpc_horizon = r.Integer("mpc_horizon", c.mpc_horizon, 1, 1000);
  r.Finish();
  return c;
}

}  // namespace strnav::vehicle
