#include <cmath>

#include <gtest/gtest.h>

#include "strnav/vehicle/ackermann.h"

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
