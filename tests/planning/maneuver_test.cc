#include "strnav/planning/maneuver.h"

#include <cmath>

#include <gtest/gtest.h>

#include "strnav/vehicle/path_follower.h"

namespace strnav::planning {
namespace {

using vehicle::Pose2;

// A dead-end corridor (x in [-10, 10], |y| <= 1.2) opening at x = 0 into a plaza
// (x in [-10, 0], |y| <= 6). The body is a disc of radius 0.55 around the point L/2
// ahead of the rear axle.
constexpr double kBody = 0.55, kL = 0.65;
bool DeadEnd(const Pose2& q) {
  const double cx = q.x_m + 0.5 * kL * std::cos(q.yaw_rad);
  const double cy = q.y_m + 0.5 * kL * std::sin(q.yaw_rad);
  const bool corridor = cx >= -10 + kBody && cx <= 10 - kBody && std::abs(cy) <= 1.2 - kBody;
  const bool plaza = cx >= -10 + kBody && cx <= -kBody && std::abs(cy) <= 6 - kBody;
  return !(corridor || plaza);
}

vehicle::AckermannParams Vehicle() {
  vehicle::AckermannParams p;
  p.wheelbase_m = kL;
  p.max_steer_rad = 0.52 * 0.85;
  return p;
}

TEST(Maneuver, BacksOutOfADeadEndAndTurnsRound) {
  const Pose2 start{8.0, 0.0, 0.0}, goal{-4.0, 0.0, M_PI};  // facing the end wall
  const ManeuverResult r = PlanManeuver(start, goal, Vehicle(), DeadEnd);
  ASSERT_TRUE(r.found) << r.message;
  ASSERT_FALSE(r.segments.empty());
  EXPECT_TRUE(r.segments.front().reverse);  // the only way out of a 1.3 m wide dead end
  EXPECT_GE(r.gear_changes, 1);
  double length = 0.0;
  for (size_t i = 0; i < r.segments.size(); ++i) {
    const ManeuverSegment& s = r.segments[i];
    if (i > 0) {
      EXPECT_NE(s.reverse, r.segments[i - 1].reverse);  // gears alternate
      EXPECT_NEAR(s.poses.front().x_m, r.segments[i - 1].poses.back().x_m, 1e-9);
    }
    for (const Pose2& q : s.poses) EXPECT_FALSE(DeadEnd(q)) << q.x_m << ", " << q.y_m;
    for (size_t k = 1; k < s.poses.size(); ++k) {  // steps of ~check_step_m, heading-consistent
      const double dx = s.poses[k].x_m - s.poses[k - 1].x_m,
                   dy = s.poses[k].y_m - s.poses[k - 1].y_m;
      EXPECT_LE(std::hypot(dx, dy), 0.1 + 1e-9);
      const double along =
          dx * std::cos(s.poses[k - 1].yaw_rad) + dy * std::sin(s.poses[k - 1].yaw_rad);
      EXPECT_EQ(along < 0.0, s.reverse);
    }
    length += s.length_m();
  }
  EXPECT_NEAR(length, r.length_m, 1e-9);
  EXPECT_GT(r.length_m, 12.0);  // at least the straight-line distance
  const Pose2& end = r.segments.back().poses.back();
  EXPECT_LE(std::hypot(end.x_m - goal.x_m, end.y_m - goal.y_m), 0.3);
  EXPECT_LE(std::abs(std::remainder(end.yaw_rad - goal.yaw_rad, 2 * M_PI)), 0.2);
}

TEST(Maneuver, AtTheGoalAlreadyIsAnEmptyManoeuvre) {
  const ManeuverResult r = PlanManeuver({-4, 0, M_PI}, {-4.1, 0, M_PI + 0.05}, Vehicle(), DeadEnd);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(r.segments.empty());
  EXPECT_EQ(r.length_m, 0.0);
}

TEST(Maneuver, UnreachableGoalIsReportedNotSearchedForever) {
  ManeuverOptions o;
  o.max_expansions = 5000;
  const ManeuverResult r = PlanManeuver({8, 0, 0}, {0, 20, 0}, Vehicle(), DeadEnd, o);  // in a wall
  EXPECT_FALSE(r.found);
  EXPECT_FALSE(r.message.empty());
  EXPECT_LE(r.expansions, o.max_expansions + 1);
  const ManeuverResult nan = PlanManeuver({NAN, 0, 0}, {0, 0, 0}, Vehicle(), DeadEnd);
  EXPECT_FALSE(nan.found);
  EXPECT_NE(nan.message.find("finite"), std::string::npos);
}

TEST(Maneuver, InvalidOptionsNameTheField) {
  auto message = [](ManeuverOptions o) {
    try {
      ValidateManeuverOptions(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ManeuverOptions o;
  EXPECT_EQ(message(o), "");
  o.steer_levels = 4;
  EXPECT_NE(message(o).find("steer_levels"), std::string::npos);
  o = {};
  o.primitive_m = NAN;
  EXPECT_NE(message(o).find("primitive_m"), std::string::npos);
  o = {};
  o.reverse_weight = 0.5;
  EXPECT_NE(message(o).find("reverse_weight"), std::string::npos);
}

// The follower drives the planned stretches on the kinematic bicycle with a lagged,
// rate-limited steering and ends each within its tolerance of the stretch's end.
TEST(Maneuver, PathFollowerDrivesTheManoeuvreInBothGears) {
  const Pose2 goal{-4.0, 0.0, M_PI};
  const ManeuverResult r = PlanManeuver({8.0, 0.0, 0.0}, goal, Vehicle(), DeadEnd);
  ASSERT_TRUE(r.found) << r.message;
  vehicle::AckermannParams plant;  // full lock available to the plant
  plant.wheelbase_m = kL;
  vehicle::ActuatorParams ap;
  ap.steer_tau_s = 0.15;
  ap.steer_rate_limit_radps = 1.0;
  ap.speed_tau_s = 0.4;
  vehicle::Actuators act(ap);
  Pose2 q{8.0, 0.0, 0.0};
  const double dt = 1.0 / 300;
  for (const ManeuverSegment& s : r.segments) {
    vehicle::PathFollower f(plant, s.poses, s.reverse);
    bool done = false;
    double worst = 0.0;
    for (int tick = 0; tick < 30 * 120 && !(done && std::abs(act.speed_mps()) < 0.02); ++tick) {
      const auto c = f.Compute(q, act.steer_rad());
      done = c.done;
      worst = std::max(worst, f.CrossTrack(q));
      for (int i = 0; i < 10; ++i) {
        act.Step(c.v_mps, c.steer_rad, dt);
        q = vehicle::KinematicStep(plant, q, act.speed_mps(), act.steer_rad(), dt);
      }
    }
    EXPECT_TRUE(done) << (s.reverse ? "reverse" : "forward") << " stretch not finished";
    EXPECT_LT(worst, 0.15);
    const Pose2& end = s.poses.back();
    EXPECT_LT(std::hypot(q.x_m - end.x_m, q.y_m - end.y_m), 0.15);
  }
  EXPECT_LT(std::hypot(q.x_m - goal.x_m, q.y_m - goal.y_m), 0.5);
  EXPECT_LT(std::abs(std::remainder(q.yaw_rad - goal.yaw_rad, 2 * M_PI)), 0.3);
}

}  // namespace
}  // namespace strnav::planning
