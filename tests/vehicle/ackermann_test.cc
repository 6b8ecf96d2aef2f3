#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "error_of.h"

#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::vehicle {
namespace {

TEST(Ackermann, RoundTripWithinTheSteeringBounds) {
  const AckermannParams p;
  for (double v : {-1.5, -0.3, 0.2, 1.1, 2.0}) {
    for (double delta : {-0.5, -0.1, 0.0, 0.25, 0.52}) {
      const double omega = YawRateFromSteering(p, v, delta);
      EXPECT_NEAR(SteeringFromYawRate(p, v, omega), delta, 1e-12) << v << " " << delta;
    }
  }
}

TEST(Ackermann, KnownValue) {
  const AckermannParams p;  // L = 0.65
  // A 1.3 m radius at 1 m/s: omega = 1/1.3, delta = atan(0.65 / 1.3) = atan(0.5).
  EXPECT_NEAR(SteeringFromYawRate(p, 1.0, 1.0 / 1.3), std::atan(0.5), 1e-12);
  EXPECT_NEAR(MaxYawRate(p, 1.0), std::tan(0.52) / 0.65, 1e-12);
  // The minimum turning radius L / tan(delta_max) = 1.135 m; reversing turns as tightly.
  EXPECT_NEAR(1.0 / MaxCurvature(p), 0.65 / std::tan(0.52), 1e-12);
  EXPECT_NEAR(MaxYawRate(p, -2.0), 2.0 * MaxCurvature(p), 1e-12);
}

TEST(Ackermann, ClampsToTheSteeringBound) {
  const AckermannParams p;
  EXPECT_DOUBLE_EQ(SteeringFromYawRate(p, 0.5, 10.0), p.max_steer_rad);
  EXPECT_DOUBLE_EQ(SteeringFromYawRate(p, 0.5, -10.0), -p.max_steer_rad);
}

TEST(Ackermann, StandstillHoldsTheLastSteeringAndNeverNaN) {
  const AckermannParams p;
  EXPECT_DOUBLE_EQ(SteeringFromYawRate(p, 0.0, 0.3, 0.2), 0.2);
  EXPECT_DOUBLE_EQ(SteeringFromYawRate(p, 1e-9, 0.3, -0.7), -p.max_steer_rad);
  EXPECT_DOUBLE_EQ(SteeringFromYawRate(p, std::nan(""), 0.3, 0.1), 0.1);
  EXPECT_DOUBLE_EQ(SteeringFromYawRate(p, 1.0, std::nan(""), std::nan("")), 0.0);
}

}  // namespace
}  // namespace strnav::vehicle

namespace strnav::vehicle {
namespace {

std::string ConfigError(const std::string& text) {
  return test::ErrorOf(text, "strnav_vehicle_test.yaml",
                       [](const std::string& f) { LoadVehicleConfig(f); });
}

TEST(VehicleConfig, ShippedDefaultsLoad) {
  const VehicleConfig c =
      LoadVehicleConfig(std::string(STRNAV_SOURCE_DIR) + "/data/configs/vehicle.yaml");
  EXPECT_DOUBLE_EQ(c.ackermann.wheelbase_m, 0.65);
  EXPECT_DOUBLE_EQ(c.ackermann.max_steer_rad, 0.52);
  EXPECT_DOUBLE_EQ(c.ackermann.max_speed_mps, 2.0);
  EXPECT_DOUBLE_EQ(c.half_width_m, 0.45);
  EXPECT_DOUBLE_EQ(c.control_rate_hz, 30.0);
  EXPECT_EQ(c.mpc_horizon, 20);
}

TEST(VehicleConfig, BadFilesNameKeyAndLine) {
  EXPECT_NE(ConfigError("wheelbase_m: 0.65\nwheel_base: 1\n").find(":2: wheel_base: unknown key"),
            std::string::npos);
  EXPECT_NE(ConfigError("max_speed_mps: -1\n").find(":1: max_speed_mps: -1 is not > 0"),
            std::string::npos);
  EXPECT_NE(ConfigError("wheelbase_m: .nan\n").find(":1: wheelbase_m: .nan is not a finite number"),
            std::string::npos);
  EXPECT_NE(ConfigError("half_width_m: wide\n").find("half_width_m: 'wide' is not a number"),
            std::string::npos);
  EXPECT_NE(ConfigError("control_rate_hz: 1e9\n").find("control_rate_hz: 1e+09 is not <= 1000"),
            std::string::npos);
  EXPECT_NE(ConfigError("mpc_horizon: 2.5\n").find("integer"), std::string::npos);
  EXPECT_NE(ConfigError("[1, 2\n").find("strnav_vehicle_test.yaml:"), std::string::npos);
}

}  // namespace
}  // namespace strnav::vehicle
