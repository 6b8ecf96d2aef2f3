#include "strnav/vehicle/command_limits.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "strnav/vehicle/closed_loop.h"

namespace strnav::vehicle {
namespace {

// Along +x at `speed` from the origin, sampled every 0.01 s.
ReferenceTrajectory StraightAt(double speed, double length) {
  std::vector<ReferenceState> s;
  for (int k = 0; k * 0.01 * speed <= length; ++k) {
    ReferenceState r;
    r.t_s = 0.01 * k;
    r.x_m = speed * r.t_s;
    r.v_mps = speed;
    s.push_back(r);
  }
  return ReferenceTrajectory(s, "straight");
}

// Commands a fixed (v, steer) and records what it is told the actuators do.
struct FixedController : TrackingController {
  double v = 1.0, steer = 0.3;
  int told = 0;
  double told_v = 0.0, told_steer = 0.0;
  std::string Name() const override { return "fixed"; }
  void Reset() override {}
  void SetCurrentCommand(double v_mps, double steer_rad) override {
    ++told;
    told_v = v_mps;
    told_steer = steer_rad;
  }
  TrackingCommand Compute(const ReferenceTrajectory&, const TrackingInput&) override {
    TrackingCommand c;
    c.v_mps = v;
    c.steer_rad = steer;
    return c;
  }
};

TEST(CommandLimits, PursuitSteeringKnownAnswers) {
  const AckermannParams car;  // L = 0.65 m, max 0.52 rad
  // Target 2 m ahead, 1 m left: d^2 = 5, kappa = 2 y / d^2 = 0.4 1/m.
  EXPECT_NEAR(PursuitSteering(car, {0, 0, 0}, {2, 1}), std::atan(0.4 * 0.65), 1e-12);
  EXPECT_NEAR(PursuitSteering(car, {0, 0, 0}, {2, -0.2}), -std::atan(2 * 0.2 / 4.04 * 0.65), 1e-12);
  // Rotated frame: heading +y, the target ahead and to its right (-x).
  EXPECT_NEAR(PursuitSteering(car, {1, 1, M_PI / 2}, {1.5, 3}), std::atan(2 * -0.5 / 4.25 * 0.65),
              1e-12);
  EXPECT_EQ(PursuitSteering(car, {0, 0, 0}, {-1, 0.5}), 0.0);               // behind
  EXPECT_EQ(PursuitSteering(car, {0, 0, 0}, {0.05, 0.05}), 0.0);            // within 0.1 m
  EXPECT_EQ(PursuitSteering(car, {0, 0, 0}, {0.2, 2}), car.max_steer_rad);  // clamped
}

TEST(CommandLimits, PointAtArcLengthInterpolatesAndClamps) {
  const ReferenceTrajectory ref = StraightAt(0.5, 4.0);
  EXPECT_NEAR((PointAtArcLength(ref, 1.2345) - Eigen::Vector2d(1.2345, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((PointAtArcLength(ref, -1.0) - Eigen::Vector2d(0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((PointAtArcLength(ref, 9.0) - Eigen::Vector2d(4.0, 0)).norm(), 0.0, 1e-9);
}

TEST(CommandLimits, CatchUpCapAndCrawlSteering) {
  const ReferenceTrajectory ref = StraightAt(0.5, 10.0);
  const Pose2 robot{2.0, 0.1, 0.0};
  FixedController ctrl;
  CommandLimiter limiter(AckermannParams{}, CommandLimitOptions::Missions());
  // Faster than v_ref + 0.15 at the robot: capped, and the controller told.
  TrackingCommand cmd = ctrl.Compute(ref, {});
  EXPECT_TRUE(limiter.Apply(ref, 4.0, robot, ctrl, &cmd));
  EXPECT_DOUBLE_EQ(cmd.v_mps, 0.65);
  EXPECT_DOUBLE_EQ(cmd.steer_rad, 0.3);
  EXPECT_EQ(ctrl.told, 1);
  EXPECT_DOUBLE_EQ(ctrl.told_v, 0.65);
  // Within the cap and above the crawl: untouched, the controller not told.
  cmd.v_mps = 0.6;
  EXPECT_FALSE(limiter.Apply(ref, 4.0, robot, ctrl, &cmd));
  EXPECT_DOUBLE_EQ(cmd.v_mps, 0.6);
  EXPECT_DOUBLE_EQ(cmd.steer_rad, 0.3);
  EXPECT_EQ(ctrl.told, 1);
  // At a crawl: pure pursuit of the path point 1 m past the projection, (3, 0).
  cmd.v_mps = 0.05;
  EXPECT_TRUE(limiter.Apply(ref, 4.0, robot, ctrl, &cmd));
  EXPECT_NEAR(cmd.steer_rad, std::atan(2 * -0.1 / 1.01 * 0.65), 1e-9);
  EXPECT_DOUBLE_EQ(cmd.v_mps, 0.05);
  EXPECT_EQ(ctrl.told, 2);
  EXPECT_DOUBLE_EQ(ctrl.told_steer, cmd.steer_rad);
  // ... or of the target the caller gives (a route beyond a held reference).
  cmd.steer_rad = 0.3;
  EXPECT_TRUE(limiter.Apply(ref, 4.0, robot, ctrl, &cmd, [] { return Eigen::Vector2d(4.0, 1.1); }));
  EXPECT_NEAR(cmd.steer_rad, std::atan(0.4 * 0.65), 1e-9);
  // Off (the default): nothing changes.
  CommandLimiter off(AckermannParams{}, CommandLimitOptions{});
  cmd = ctrl.Compute(ref, {});
  cmd.v_mps = 5.0;
  EXPECT_FALSE(off.Apply(ref, 4.0, robot, ctrl, &cmd));
  EXPECT_DOUBLE_EQ(cmd.v_mps, 5.0);
  cmd.v_mps = 0.0;
  EXPECT_FALSE(off.Apply(ref, 4.0, robot, ctrl, &cmd));
  EXPECT_DOUBLE_EQ(cmd.steer_rad, 0.3);
}

// The lemniscate ends where it starts (and crosses itself there at its middle);
// after its end the reference holds with v = 0. A robot just behind the start lies
// on the last segment: a first projection over the whole path would put it at the
// end, and the local searches after it would keep it there (cap 0 + 0.15). The first
// projection starts from the clock's point instead: the cap is v_ref + 0.15.
TEST(CommandLimits, FirstProjectionFollowsTheClockOnASelfCrossingPath) {
  const ReferenceTrajectory ref = MakeLemniscate(1.1, 0.01);
  const std::vector<ReferenceState>& r = ref.samples();
  const size_t n = r.size();
  const ReferenceState &a = r[n - 2], &b = r[n - 1];
  const Pose2 behind{a.x_m + 0.9 * (b.x_m - a.x_m), a.y_m + 0.9 * (b.y_m - a.y_m), b.yaw_rad};
  ASSERT_EQ(ref.Project(behind.x_m, behind.y_m).segment, static_cast<int>(n - 2));
  const ReferenceState on = ref.At(0.3);  // 0.33 m along the start
  FixedController ctrl;
  ctrl.v = 2.0;
  CommandLimiter limiter(AckermannParams{}, CommandLimitOptions::Missions());
  for (const auto& [t, pose] :
       {std::pair<double, Pose2>{0.0, behind}, {0.3, {on.x_m, on.y_m, on.yaw_rad}}}) {
    TrackingCommand cmd = ctrl.Compute(ref, {});
    limiter.Apply(ref, t, pose, ctrl, &cmd);
    EXPECT_NEAR(cmd.v_mps, 1.25, 1e-9) << "t = " << t;
  }
  // Near the end by its clock, the cap is that of the stopped reference.
  limiter.Reset();
  TrackingCommand cmd = ctrl.Compute(ref, {});
  limiter.Apply(ref, ref.end_time_s() + 1.0, {b.x_m, b.y_m, b.yaw_rad}, ctrl, &cmd);
  EXPECT_NEAR(cmd.v_mps, 0.15, 1e-9);
}

TEST(CommandLimits, BadOptionsAreRefused) {
  CommandLimitOptions o;
  o.catch_up_mps = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ValidateCommandLimits(o), std::invalid_argument);
  o = {};
  o.crawl_lookahead_m = 0.0;
  EXPECT_THROW(CommandLimiter(AckermannParams{}, o), std::invalid_argument);
  EXPECT_NO_THROW(ValidateCommandLimits(CommandLimitOptions::Missions()));
}

// In the closed loop (`strnav track --catch-up`): started 1 m behind a 1 m/s
// reference the A-GMPC drives faster than v_ref + 0.15 to catch up; with the cap no
// command does and the robot still completes the path; without limits (the default,
// B3) the run is the controller's alone.
TEST(CommandLimits, ClosedLoopCapsTheCatchUp) {
  const ReferenceTrajectory ref = StraightAt(1.0, 12.0);
  ControllerConfig c;
  c.controller = ControllerKind::kAgmpc;
  c.wall_clock_budget = false;
  ClosedLoopOptions o;
  o.start_offset.x_m = -1.0;  // 1 m behind its reference point
  auto max_excess = [&](const LoopResult& r) {
    double excess = -1e9;
    for (const LoopSample& s : r.samples) {
      const PathProjection p = ref.Project(s.measured.x_m, s.measured.y_m);
      excess = std::max(excess, s.command.v_mps - ref.At(p.t_s).v_mps);
    }
    return excess;
  };
  auto ctrl = CreateController(c);
  const LoopResult free = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{}, o);
  o.limits.catch_up_mps = 0.15;
  const LoopResult capped = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{}, o);
  EXPECT_GT(max_excess(free), 0.2);
  EXPECT_LE(max_excess(capped), 0.15 + 1e-9);
  EXPECT_TRUE(capped.metrics.completed) << capped.metrics.failure;
  o.limits = {};
  const LoopResult again = RunClosedLoop(ref, *ctrl, IdealProfile(), AckermannParams{}, o);
  ASSERT_EQ(again.samples.size(), free.samples.size());
  EXPECT_EQ(again.metrics.rmse_crosstrack_m, free.metrics.rmse_crosstrack_m);
}

}  // namespace
}  // namespace strnav::vehicle
