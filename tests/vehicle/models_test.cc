#include <cmath>

#include <gtest/gtest.h>

#include "strnav/vehicle/models.h"

namespace strnav::vehicle {
namespace {

TEST(KinematicBicycle, ConstantInputsDriveTheClosedFormCircle) {
  const AckermannParams p;  // L = 0.65
  const double delta = 0.3, v = 1.0, R = p.wheelbase_m / std::tan(delta);
  const double quarter = 0.5 * M_PI * R / v;
  // One step and 1000 steps give the same exact arc: centre (0, R), quarter turn.
  for (int n : {1, 1000}) {
    Pose2 q;
    for (int k = 0; k < n; ++k) q = KinematicStep(p, q, v, delta, quarter / n);
    EXPECT_NEAR(q.x_m, R, 1e-9) << n;
    EXPECT_NEAR(q.y_m, R, 1e-9) << n;
    EXPECT_NEAR(q.yaw_rad, 0.5 * M_PI, 1e-12) << n;
  }
  // Straight, and reversing on the same arc back to the start.
  Pose2 s = KinematicStep(p, {1, 2, 0.5}, 2.0, 0.0, 1.5);
  EXPECT_NEAR(s.x_m, 1 + 3 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(s.y_m, 2 + 3 * std::sin(0.5), 1e-12);
  const Pose2 there = KinematicStep(p, {}, 1.0, 0.2, 2.0);
  const Pose2 back = KinematicStep(p, there, -1.0, 0.2, 2.0);
  EXPECT_NEAR(back.x_m, 0.0, 1e-12);
  EXPECT_NEAR(back.y_m, 0.0, 1e-12);
  EXPECT_NEAR(back.yaw_rad, 0.0, 1e-12);
  // The steering bound applies.
  const Pose2 clamped = KinematicStep(p, {}, 1.0, 2.0, 0.1);
  EXPECT_NEAR(clamped.yaw_rad, 0.1 * std::tan(p.max_steer_rad) / p.wheelbase_m, 1e-12);
}

TEST(Actuators, SteeringLagReachesSixtyThreePercentAtTau) {
  ActuatorParams a;
  a.steer_tau_s = 0.15;
  Actuators act(a);
  const double dt = 0.001;
  for (int k = 0; k < 150; ++k) act.Step(0.0, 0.3, dt);
  EXPECT_NEAR(act.steer_rad(), 0.3 * (1 - std::exp(-1.0)), 1e-9);
}

TEST(Actuators, SteeringRateLimitGivesARamp) {
  ActuatorParams a;
  a.steer_rate_limit_radps = 1.0;
  Actuators act(a);
  for (int k = 0; k < 100; ++k) act.Step(0.0, 0.5, 0.001);
  EXPECT_NEAR(act.steer_rad(), 0.1, 1e-9);  // 1 rad/s for 0.1 s
  for (int k = 0; k < 1000; ++k) act.Step(0.0, 0.5, 0.001);
  EXPECT_NEAR(act.steer_rad(), 0.5, 1e-9);
}

TEST(Actuators, CommandDelayInSteps) {
  ActuatorParams a;
  a.delay_steps = 3;
  Actuators act(a);
  for (int k = 0; k < 3; ++k) {
    act.Step(1.0, 0.2, 1.0 / 30);
    EXPECT_EQ(act.speed_mps(), 0.0) << k;
    EXPECT_EQ(act.steer_rad(), 0.0) << k;
  }
  act.Step(1.0, 0.2, 1.0 / 30);
  EXPECT_EQ(act.speed_mps(), 1.0);
  EXPECT_EQ(act.steer_rad(), 0.2);
}

TEST(Actuators, SpeedLagAccelerationLimitOffsetAndBadCommands) {
  ActuatorParams a;
  a.max_accel_mps2 = 1.5;
  a.steer_offset_rad = 0.01;
  Actuators act(a);
  for (int k = 0; k < 30; ++k) act.Step(2.0, 0.0, 1.0 / 30);
  EXPECT_NEAR(act.speed_mps(), 1.5, 1e-9);  // 1 s at 1.5 m/s^2
  EXPECT_NEAR(act.steer_rad(), 0.01, 1e-12);
  act.Step(std::nan(""), std::nan(""), 1.0 / 30);
  EXPECT_NEAR(act.speed_mps(), 1.5 - 1.5 / 30, 1e-9);  // decelerating towards 0
  EXPECT_TRUE(std::isfinite(act.steer_rad()));
  a = {};
  a.speed_tau_s = 0.4;
  Actuators lag(a);
  for (int k = 0; k < 400; ++k) lag.Step(1.0, 0.0, 0.001);
  EXPECT_NEAR(lag.speed_mps(), 1 - std::exp(-1.0), 1e-9);
}

TEST(Actuators, GainsScaleTheCommands) {
  ActuatorParams a;
  a.steer_gain = 0.9;
  a.speed_gain = 1.1;
  Actuators act(a);
  act.Step(1.0, 0.2, 0.01);
  EXPECT_NEAR(act.speed_mps(), 1.1, 1e-12);
  EXPECT_NEAR(act.steer_rad(), 0.18, 1e-12);
  act.Step(1.0, 0.5, 0.01);  // the gain applies before the bound
  EXPECT_NEAR(act.steer_rad(), 0.45, 1e-12);
}

TEST(DynamicBicycle, FollowsTheKinematicModelAtLowSpeed) {
  DynamicBicycle d({});
  const AckermannParams p;
  Pose2 k;
  for (int step = 0; step < 300; ++step) {  // 10 s at 0.2 m/s
    d.Step(0.2, 0.3, 1.0 / 30);
    k = KinematicStep(p, k, 0.2, 0.3, 1.0 / 30);
  }
  EXPECT_NEAR(d.pose().x_m, k.x_m, 1e-3);
  EXPECT_NEAR(d.pose().y_m, k.y_m, 1e-3);
  EXPECT_NEAR(d.pose().yaw_rad, k.yaw_rad, 1e-3);
}

TEST(DynamicBicycle, SlipGrowsWithSpeedAndSteering) {
  auto steady_slip = [](double v, double delta) {
    DynamicBicycle d({});
    for (int step = 0; step < 150; ++step) d.Step(v, delta, 1.0 / 30);  // 5 s
    return std::make_pair(std::abs(d.side_slip_rad()), d.yaw_rate_radps());
  };
  const auto slow = steady_slip(0.8, 0.2), fast = steady_slip(1.5, 0.2),
             sharp = steady_slip(1.5, 0.4);
  // Kinematically the side slip at the mass centre is atan(l_r tan(delta) / L) at any
  // speed; the tyres add a speed-dependent part, against it for this layout.
  const double kin = std::atan(0.325 * std::tan(0.2) / 0.65);
  EXPECT_GT(std::abs(slow.first - kin), 1e-3);
  EXPECT_GT(std::abs(fast.first - kin), std::abs(slow.first - kin));
  EXPECT_GT(std::abs(sharp.first - std::atan(0.325 * std::tan(0.4) / 0.65)),
            std::abs(fast.first - kin));
  // Equal axle stiffness with the mass midway is neutral steer: the yaw rate stays near
  // the kinematic v tan(delta) / L.
  EXPECT_NEAR(fast.second, 1.5 * std::tan(0.2) / 0.65, 0.05 * 1.5 * std::tan(0.2) / 0.65);
}

// In reverse the tyres must still resist sliding: the steady turn is the kinematic one
// (yaw rate v tan(delta) / L with v < 0), not a spin. (A sign error in the reverse slip
// angles once made the equilibrium unstable: the truck spun on the spot backing up.)
TEST(DynamicBicycle, ReversesStablyIntoTheKinematicTurn) {
  for (double delta : {0.2, -0.4}) {
    DynamicBicycle d({});
    for (int step = 0; step < 300; ++step) d.Step(-1.0, delta, 1.0 / 30);  // 10 s
    const double kinematic = -1.0 * std::tan(delta) / 0.65;
    EXPECT_NEAR(d.yaw_rate_radps(), kinematic, 0.05 * std::abs(kinematic)) << delta;
    EXPECT_LT(std::abs(d.side_slip_rad()), 0.3) << delta;
  }
}

}  // namespace
}  // namespace strnav::vehicle
