#include <cmath>

#include <gtest/gtest.h>

#include "strnav/planning/avoidance.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/smoothing.h"

namespace strnav::planning {
namespace {

std::vector<Eigen::Vector2d> Straight(double length) {
  std::vector<Eigen::Vector2d> p;
  for (double x = 0.0; x <= length + 1e-9; x += 0.1) p.emplace_back(x, 5.0);
  return p;
}

// Discrete curvature at sample i (heading change / step).
double Curvature(const std::vector<Eigen::Vector2d>& p, size_t i) {
  const Eigen::Vector2d a = p[i] - p[i - 1], b = p[i + 1] - p[i];
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)) / (0.5 * (a.norm() + b.norm()));
}

TEST(Avoidance, ClearPathIsKept) {
  const auto path = Straight(20);
  const AvoidanceResult r = AvoidMovingObstacles(path, 0.0, {{{10, 8}, {0, 0}, 0.3}}, nullptr);
  EXPECT_FALSE(r.blocked);
  EXPECT_FALSE(r.replaced);
  EXPECT_EQ(r.path_m, path);
  EXPECT_NEAR(r.min_clearance_m, 3.0 - 0.3 - 0.45, 0.06);
}

TEST(Avoidance, StaticObstacleOnThePathIsPassedWithTheMargin) {
  const auto path = Straight(20);
  MovingObstacle obstacle{{8.0, 5.1}, {0, 0}, 0.3};  // slightly left of the path
  AvoidanceOptions o;
  const AvoidanceResult r = AvoidMovingObstacles(path, 0.0, {obstacle}, nullptr, o);
  ASSERT_TRUE(r.blocked);
  ASSERT_TRUE(r.replaced) << r.message;
  // The first conflict: where the path comes within 0.3 + 0.45 + 0.3 m of (8, 5.1).
  EXPECT_NEAR(r.conflict_s_m, 8.0 - std::sqrt(1.05 * 1.05 - 0.01), 0.1 + 1e-9);
  EXPECT_LT(r.offset_m, 0.0);  // away from the obstacle: to the right
  EXPECT_GE(r.min_clearance_m, o.margin_m - 1e-9);
  // Every sample of the new path keeps the margin from the (static) obstacle.
  for (const auto& p : r.path_m) {
    EXPECT_GE((p - obstacle.position_m).norm() - 0.3 - 0.45, o.margin_m - 1e-6);
  }
  // It rejoins: same start and end, on the line before and after the detour.
  EXPECT_EQ(r.path_m.front(), path.front());
  EXPECT_EQ(r.path_m.back(), path.back());
  for (const auto& p : r.path_m) {
    if (p.x() < r.detour_start_s_m - 1e-6 || p.x() > r.detour_end_s_m + 1e-6) {
      EXPECT_NEAR(p.y(), 5.0, 1e-9);
    }
  }
  // C2 re-entry: heading and curvature are continuous at the joins (zero curvature,
  // like the straight path), and the curvature changes gradually along the detour.
  // (A kink would show as a curvature of angle / 0.1 m, a curvature jump as a jump of
  // the detour's peak curvature, about 1 / m here.)
  double max_jump = 0.0;
  for (size_t i = 2; i + 2 < r.path_m.size(); ++i) {
    max_jump = std::max(max_jump, std::abs(Curvature(r.path_m, i) - Curvature(r.path_m, i - 1)));
    const double x = r.path_m[i].x();
    if (std::abs(x - r.detour_start_s_m) < 0.06 || std::abs(x - r.detour_end_s_m) < 0.06) {
      EXPECT_LT(std::abs(Curvature(r.path_m, i)), 0.05) << "at x = " << x;
    }
  }
  EXPECT_LT(max_jump, 0.2);
}

TEST(Avoidance, CrossingObstacleIsPredicted) {
  // The obstacle is 3 m off the path now but walks across it: it reaches the path at
  // x = 6 when the robot (1 m/s from x = 0) does.
  const auto path = Straight(20);
  const MovingObstacle walker{{6.0, 8.0}, {0.0, -0.5}, 0.3};
  const AvoidanceResult r = AvoidMovingObstacles(path, 0.0, {walker}, nullptr);
  EXPECT_TRUE(r.blocked);
  ASSERT_TRUE(r.replaced) << r.message;
  // A static obstacle where the walker is now would not block.
  EXPECT_FALSE(AvoidMovingObstacles(path, 0.0, {{{6.0, 8.0}, {0, 0}, 0.3}}, nullptr).blocked);
}

TEST(Avoidance, DetourStaysFreeOnTheMapOrReportsFailure) {
  // A corridor 2.4 m wide: walls at y = 3.8 and y = 6.2; inflated by 0.45 only a
  // narrow lane remains, so a person in the middle cannot be passed.
  OccupancyGrid g(400, 200, 0.05, 0.0, 0.0);
  for (int c = 0; c < 400; ++c) {
    for (int r = 0; r < 200; ++r) {
      const double y = (r + 0.5) * 0.05;
      if (y < 3.8 || y > 6.2) g.set({c, r}, Cell::kOccupied);
    }
  }
  const OccupancyGrid inflated = Inflate(g, 0.45);
  const AvoidanceResult r =
      AvoidMovingObstacles(Straight(19), 0.0, {{{8.0, 5.0}, {0, 0}, 0.3}}, &inflated);
  EXPECT_TRUE(r.blocked);
  EXPECT_FALSE(r.replaced);
  EXPECT_FALSE(r.message.empty());
  EXPECT_EQ(r.path_m, Straight(19));  // the global path is kept
}

// Along x to (10, 5), a left quarter turn of radius 1.5 m, then up along x = 11.5.
std::vector<Eigen::Vector2d> Corner() {
  std::vector<Eigen::Vector2d> p;
  for (double x = 0.0; x < 10.0; x += 0.1) p.emplace_back(x, 5.0);
  for (double a = 0.0; a < M_PI / 2; a += 0.05) {
    p.emplace_back(10.0 + 1.5 * std::sin(a), 6.5 - 1.5 * std::cos(a));
  }
  for (double y = 6.5; y <= 15.0 + 1e-9; y += 0.1) p.emplace_back(11.5, y);
  return p;
}

// The largest |curvature| over chords of +-0.4 m (the path resampled at 0.1 m).
double MaxChordCurvature(const std::vector<Eigen::Vector2d>& path) {
  const auto p = Resample(path, 0.1);
  double worst = 0.0;
  for (size_t i = 4; i + 4 < p.size(); ++i) {
    worst = std::max(worst, std::abs(DiscreteCurvature(p[i - 4], p[i], p[i + 4])));
  }
  return worst;
}

TEST(Avoidance, DetourNextToACornerKeepsTheCurvatureLimit) {
  // An obstacle on the path just before the bend: the detour spans the corner, and
  // on its inside the offset control points bunch up into a turn tighter than the
  // corner's own 1 / 1.5 m.
  const auto path = Corner();
  const MovingObstacle obstacle{{9.0, 5.0}, {0, 0}, 0.3};
  const double corner = MaxChordCurvature(path);
  EXPECT_NEAR(corner, 1.0 / 1.5, 0.05);
  AvoidanceOptions o;
  const AvoidanceResult free = AvoidMovingObstacles(path, 0.0, {obstacle}, nullptr, o);
  ASSERT_TRUE(free.replaced) << free.message;
  EXPECT_GT(MaxChordCurvature(free.path_m), 1.3 * corner);  // what the limit is for

  o.max_curvature_inv_m = 0.75;
  const AvoidanceResult limited = AvoidMovingObstacles(path, 0.0, {obstacle}, nullptr, o);
  EXPECT_TRUE(limited.blocked);
  ASSERT_TRUE(limited.replaced) << limited.message;  // the outside of the bend is wide enough
  EXPECT_LE(MaxChordCurvature(limited.path_m), o.max_curvature_inv_m + 0.02);
  EXPECT_GE(limited.min_clearance_m, o.margin_m - 1e-9);
  EXPECT_NE(limited.offset_m, free.offset_m);

  // Where the stretch cannot grow (the robot close behind, the path's end close
  // ahead), the swerve of a 1.2 m offset stays tighter than 0.5 / m: reported, and
  // the path kept, where without the limit the detour is taken.
  const auto line = Straight(13);
  AvoidanceOptions tight;
  const AvoidanceResult swerve = AvoidMovingObstacles(line, 4.0, {obstacle}, nullptr, tight);
  ASSERT_TRUE(swerve.replaced) << swerve.message;
  EXPECT_GT(MaxChordCurvature(swerve.path_m), 0.5);
  tight.max_curvature_inv_m = 0.5;
  const AvoidanceResult none = AvoidMovingObstacles(line, 4.0, {obstacle}, nullptr, tight);
  EXPECT_TRUE(none.blocked);
  EXPECT_FALSE(none.replaced);
  EXPECT_NE(none.message.find("tighter"), std::string::npos) << none.message;
  EXPECT_EQ(none.path_m, line);
}

}  // namespace
}  // namespace strnav::planning
