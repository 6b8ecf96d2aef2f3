// The vehicle configuration file (data/configs/vehicle.yaml): geometry, bounds and
// the control loop. Every key is optional (defaults below = the shipped file); an
// unknown key, a bad value or a value out of range is an error naming the key, the
// file and the line.
#pragma once

#include <string>

#include "strnav/common/params.h"
#include "strnav/vehicle/ackermann.h"

namespace strnav::vehicle {

struct VehicleConfig {
  AckermannParams ackermann;   ///< wheelbase_m, max_steer_rad, max_speed_mps
  double half_width_m = 0.45;  ///< D_s of Eq. (1): centre to body boundary
  double control_rate_hz = 30.0;
  int mpc_horizon = 20;
};

/// The keys of a vehicle YAML (`strnav config describe vehicle`).
const params::Schema<VehicleConfig>& VehicleConfigSchema();
/// Throws std::runtime_error("file:line: key: what") on any problem.
VehicleConfig LoadVehicleConfig(const std::string& path);

}  // namespace strnav::vehicle
