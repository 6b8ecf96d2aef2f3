#include "strnav/vehicle/vehicle_config.h"

namespace strnav::vehicle {

const params::Schema<VehicleConfig>& VehicleConfigSchema() {
  using V = VehicleConfig;
  using params::AboveUpTo;
  static const params::Schema<V> s =
      params::Schema<V>("vehicle", "The vehicle (`--vehicle`, data/configs/vehicle.yaml).")
          .NumberAt(
              "wheelbase_m", [](V& v) -> double& { return v.ackermann.wheelbase_m; }, "m",
              AboveUpTo(0.0, 20.0), "L, rear to front axle")
          .NumberAt(
              "max_steer_rad", [](V& v) -> double& { return v.ackermann.max_steer_rad; }, "rad",
              AboveUpTo(0.0, 1.5), "|delta| bound")
          .NumberAt(
              "max_speed_mps", [](V& v) -> double& { return v.ackermann.max_speed_mps; }, "m/s",
              AboveUpTo(0.0, 100.0), "|v| bound")
          .Number("half_width_m", &V::half_width_m, "m", AboveUpTo(0.0, 10.0),
                  "D_s of Eq. (1): the body lies within this of its centre")
          .Number("control_rate_hz", &V::control_rate_hz, "Hz", AboveUpTo(0.0, 1000.0),
                  "the control loop's rate")
          .Integer("mpc_horizon", &V::mpc_horizon, 1, 500,
                   "the MPCs' prediction steps (the controller config's horizon)");
  return s;
}

VehicleConfig LoadVehicleConfig(const std::string& path) {
  return VehicleConfigSchema().Load(path);
}

}  // namespace strnav::vehicle
