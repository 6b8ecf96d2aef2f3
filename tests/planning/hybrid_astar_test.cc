#include "strnav/planning/hybrid_astar.h"

#include <array>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "box_map.h"
#include "strnav/planning/reeds_shepp.h"

namespace strnav::planning {
namespace {

using testing_maps::BoxMap;
using vehicle::Pose2;

vehicle::AckermannParams Vehicle() {
  vehicle::AckermannParams p;  // wheelbase 0.65 m, max steer 0.52 rad: radius 1.13 m
  return p;
}

double AngleDiff(double a, double b) { return std::remainder(a - b, 2.0 * M_PI); }

// The result is a drivable path: segments alternate gear and join, every pose is free,
// steps are at most check_step_m and move in the segment's gear, the curvature is within
// the vehicle's limit, and the end is within the goal tolerance.
void ExpectFeasible(const HybridAStarResult& r, const Pose2& start, const Pose2& goal,
                    const std::function<bool(const Pose2&)>& hits, const HybridAStarOptions& o) {
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_EQ(r.status, HybridStatus::kFound);
  ASSERT_FALSE(r.segments.empty());
  const double kappa_max = vehicle::MaxCurvature(Vehicle());
  EXPECT_NEAR(r.segments.front().poses.front().x_m, start.x_m, 1e-12);
  EXPECT_NEAR(r.segments.front().poses.front().y_m, start.y_m, 1e-12);
  double length = 0.0;
  for (size_t i = 0; i < r.segments.size(); ++i) {
    const MotionSegment& s = r.segments[i];
    if (i > 0) {
      EXPECT_NE(s.reverse, r.segments[i - 1].reverse);
      EXPECT_NEAR(s.poses.front().x_m, r.segments[i - 1].poses.back().x_m, 1e-12);
      EXPECT_NEAR(s.poses.front().yaw_rad, r.segments[i - 1].poses.back().yaw_rad, 1e-12);
    }
    for (size_t k = 1; k < s.poses.size(); ++k) {
      const Pose2 &a = s.poses[k - 1], &b = s.poses[k];
      EXPECT_FALSE(hits(b)) << b.x_m << ", " << b.y_m << ", " << b.yaw_rad;
      const double dx = b.x_m - a.x_m, dy = b.y_m - a.y_m, chord = std::hypot(dx, dy);
      EXPECT_LE(chord, o.check_step_m + 1e-9);
      EXPECT_EQ(dx * std::cos(a.yaw_rad) + dy * std::sin(a.yaw_rad) < 0.0, s.reverse);
      EXPECT_LE(std::abs(b.yaw_rad - a.yaw_rad), kappa_max * chord * 1.001 + 1e-12);
    }
    length += s.length_m();
  }
  EXPECT_NEAR(length, r.length_m, 1e-9);
  EXPECT_EQ(r.gear_changes, static_cast<int>(r.segments.size()) - 1);
  const Pose2& end = r.segments.back().poses.back();
  const double tol = r.analytic ? 1e-9 : o.goal_position_tol_m;
  EXPECT_LE(std::hypot(end.x_m - goal.x_m, end.y_m - goal.y_m), tol);
  EXPECT_LE(std::abs(AngleDiff(end.yaw_rad, goal.yaw_rad)), r.analytic ? 1e-9 : o.goal_yaw_tol_rad);
  EXPECT_GE(r.length_m, std::hypot(goal.x_m - start.x_m, goal.y_m - start.y_m) - tol - 1e-9);
}

struct World {
  OccupancyGrid raw;
  std::function<bool(const Pose2&)> hits;
  CircleFootprint fp;
  explicit World(OccupancyGrid g) : raw(std::move(g)), fp(CircleFootprint::Disc(Vehicle(), 0.45)) {
    hits = FootprintCollisionTest(raw, fp);
  }
  HybridAStarResult Plan(const Pose2& s, const Pose2& g, const HybridAStarOptions& o,
                         bool grid_heuristic = true) const {
    const ObstacleDistance od(ReferencePointSpace(raw, fp), g.x_m, g.y_m, o.xy_resolution_m);
    return PlanHybridAStar(s, g, Vehicle(), hits, o, grid_heuristic ? &od : nullptr);
  }
};

// A dead-end corridor 1.4 m wide (the body is 0.9 m, the turning circle 2.3 m across)
// off a yard: the car faces the end wall and must back out to turn round.
TEST(HybridAStar, TurnsRoundInADeadEndWithReverse) {
  const World w(testing_maps::DeadEndMap());
  const Pose2 start{13.0, 5.0, 0.0}, goal{3.0, 5.0, M_PI};
  ASSERT_FALSE(w.hits(start));
  const HybridAStarOptions o = HybridAStarOptions::Planner();
  const HybridAStarResult r = w.Plan(start, goal, o);
  ExpectFeasible(r, start, goal, w.hits, o);
  EXPECT_TRUE(r.segments.front().reverse);
  EXPECT_GE(r.gear_changes, 1);
  EXPECT_TRUE(r.analytic);
  EXPECT_GT(r.expansions, 0);
  // The same search without the 2-D heuristic and the shots (the manoeuvre defaults
  // with the Reeds-Shepp heuristic) finds a path too.
  HybridAStarOptions plain;
  plain.heuristic = HybridHeuristic::kReedsShepp;
  ExpectFeasible(w.Plan(start, goal, plain, false), start, goal, w.hits, plain);
}

// The goal as a position (the navigator's legs, B1's queries): in the dead-end
// corridor, 1.4 m wide against a turning circle of 2.3 m, the car cannot turn across
// it, so the goal's heading pi/2 cannot be met; the goal as a position is reached.
TEST(HybridAStar, AnyHeadingPlannerTakesTheGoalAsAPosition) {
  const World w(testing_maps::DeadEndMap());
  const Pose2 start{13.0, 5.0, 0.0}, goal{9.0, 5.0, M_PI / 2};
  HybridAStarOptions o = HybridAStarOptions::AnyHeadingPlanner();
  EXPECT_EQ(o.goal_yaw_tol_rad, M_PI);
  EXPECT_EQ(o.heuristic, HybridHeuristic::kEuclidean);
  EXPECT_EQ(o.steer_levels, HybridAStarOptions::Planner().steer_levels);
  o.max_expansions = 5000;
  const HybridAStarResult r = w.Plan(start, goal, o);
  ExpectFeasible(r, start, goal, w.hits, o);
  HybridAStarOptions heading = HybridAStarOptions::Planner();
  heading.max_expansions = o.max_expansions;
  EXPECT_FALSE(w.Plan(start, goal, heading).found);
}

// A start within the goal's tolerance is found at once: no segments, nothing driven.
TEST(HybridAStar, AStartAtTheGoalIsFoundWithNoSegments) {
  const World w(testing_maps::DeadEndMap());
  const HybridAStarOptions o = HybridAStarOptions::AnyHeadingPlanner();
  const Pose2 start{13.0, 5.0, 0.0}, goal{13.1, 5.05, M_PI / 2};
  const HybridAStarResult r = w.Plan(start, goal, o);
  EXPECT_TRUE(r.found);
  EXPECT_EQ(r.status, HybridStatus::kFound);
  EXPECT_TRUE(r.segments.empty());
  EXPECT_EQ(r.length_m, 0.0);
  EXPECT_EQ(r.gear_changes, 0);
  EXPECT_EQ(r.expansions, 0);
}

// The weighted heuristic (Planner() weighs it 1.5) expands fewer states than the plain
// one on the way out of the dead end, for a path within that factor of the best.
TEST(HybridAStar, AWeightedHeuristicExpandsLessWithinItsFactor) {
  const World w(testing_maps::DeadEndMap());
  const Pose2 start{13.0, 5.0, 0.0}, goal{3.0, 5.0, M_PI};
  HybridAStarOptions weighted = HybridAStarOptions::Planner();
  EXPECT_EQ(weighted.heuristic_weight, 1.5);
  weighted.analytic_every = 0;  // the lattice alone: its costs compare
  HybridAStarOptions plain = weighted;
  plain.heuristic_weight = 1.0;
  const HybridAStarResult a = w.Plan(start, goal, plain), b = w.Plan(start, goal, weighted);
  ExpectFeasible(a, start, goal, w.hits, plain);
  ExpectFeasible(b, start, goal, w.hits, weighted);
  EXPECT_LT(b.expansions, 0.75 * a.expansions);  // 679 against 1401 here
  EXPECT_LE(b.length_m, 1.5 * a.length_m) << a.length_m;
  HybridAStarOptions bad = weighted;
  bad.heuristic_weight = 0.5;
  EXPECT_THROW(w.Plan(start, goal, bad), std::invalid_argument);
}

// A kerbside slot 1.6 m long (the body is 0.9 m) between two parked boxes: the car on
// the street beside the slot gets in with reverse.
TEST(HybridAStar, ParksInASlotBetweenTwoBoxes) {
  const World w(testing_maps::ParkingMap());
  const Pose2 start{6.5, 2.4, 0.0}, goal{5.5, 0.6, 0.0};
  ASSERT_FALSE(w.hits(start));
  ASSERT_FALSE(w.hits(goal));
  HybridAStarOptions o = HybridAStarOptions::Planner();
  o.check_step_m = 0.05;
  const HybridAStarResult r = w.Plan(start, goal, o);
  ExpectFeasible(r, start, goal, w.hits, o);
  bool any_reverse = false;
  for (const MotionSegment& s : r.segments) any_reverse = any_reverse || s.reverse;
  EXPECT_TRUE(any_reverse);
}

// A longer body of three circles (1.3 m x 0.64 m) parallel-parks between two boxes in
// a slot 2.4 m long and 0.9 m deep: in reverse, with the heading along the kerb.
TEST(HybridAStar, ParallelParksABodyOfThreeCircles) {
  World w(BoxMap(16, 6, {{0, 0, 5.0, 0.9}, {7.4, 0, 16, 0.9}}));
  w.fp = CircleFootprint{{-0.1, 0.35, 0.8}, 0.32};
  w.hits = FootprintCollisionTest(w.raw, w.fp);
  const Pose2 start{7.8, 2.0, 0.0}, goal{5.6, 0.5, 0.0};
  ASSERT_FALSE(w.hits(start));
  ASSERT_FALSE(w.hits(goal));
  HybridAStarOptions o = HybridAStarOptions::Planner();
  o.check_step_m = 0.05;
  o.goal_position_tol_m = 0.15;
  o.goal_yaw_tol_rad = 0.1;
  const HybridAStarResult r = w.Plan(start, goal, o);
  ExpectFeasible(r, start, goal, w.hits, o);
  EXPECT_TRUE(r.segments.back().reverse);  // backs into the slot
}

TEST(HybridAStar, UnreachableGoalFailsWithAMessageWithinItsBounds) {
  // The goal sits in a walled-off room.
  const World w(BoxMap(12, 8, {{7, 2, 7.3, 8}, {7, 2, 12, 2.3}}));
  const Pose2 start{2.0, 4.0, 0.0}, goal{9.5, 5.0, 0.0};
  HybridAStarOptions o = HybridAStarOptions::Planner();
  o.max_expansions = 3000;
  const HybridAStarResult with_grid = w.Plan(start, goal, o);
  EXPECT_FALSE(with_grid.found);
  EXPECT_EQ(with_grid.status, HybridStatus::kNoPath);
  EXPECT_NE(with_grid.message.find("2-D"), std::string::npos) << with_grid.message;
  EXPECT_EQ(with_grid.expansions, 0);
  const HybridAStarResult blind = w.Plan(start, goal, o, false);
  EXPECT_FALSE(blind.found);
  EXPECT_FALSE(blind.message.empty());
  EXPECT_LE(blind.expansions, o.max_expansions + 1);
  EXPECT_TRUE(blind.status == HybridStatus::kExpansionLimit ||
              blind.status == HybridStatus::kNoPath)
      << ToString(blind.status);
  o.time_limit_s = 1e-9;  // spent before the first expansion ends
  const HybridAStarResult late = w.Plan(start, {3.0, 6.0, 0.0}, o, false);
  EXPECT_EQ(late.status, HybridStatus::kTimeLimit);
  EXPECT_NE(late.message.find("time limit"), std::string::npos);
  const HybridAStarResult nan = w.Plan({NAN, 0, 0}, goal, o, false);
  EXPECT_EQ(nan.status, HybridStatus::kInvalidInput);
}

// In the open the first expansion's Reeds-Shepp shot is the path: the optimum's length
// (the poses' chords are within 1e-3 of the arcs), exactly at the goal.
TEST(HybridAStar, InTheOpenThePathIsTheReedsSheppOptimum) {
  const World w(BoxMap(30, 30, {}));
  const HybridAStarOptions o = HybridAStarOptions::Planner();
  const double radius = 1.0 / vehicle::MaxCurvature(Vehicle());
  for (const Pose2& g : {Pose2{20, 15, 0}, Pose2{12, 17, M_PI}, Pose2{15, 12, -M_PI / 2}}) {
    const Pose2 s{15, 15, 0};
    const HybridAStarResult r = w.Plan(s, g, o);
    ExpectFeasible(r, s, g, w.hits, o);
    EXPECT_TRUE(r.analytic);
    EXPECT_EQ(r.expansions, 1);
    const CurvePath rs = ShortestReedsShepp(s, g, radius);
    EXPECT_NEAR(r.length_m, rs.length_m(), 1e-3 * rs.length_m());
    EXPECT_EQ(r.gear_changes, rs.gear_changes());
  }
}

TEST(HybridAStar, InvalidOptionsNameTheKey) {
  auto message = [](HybridAStarOptions o) {
    try {
      HybridAStarOptionsSchema().Validate(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  HybridAStarOptions o = HybridAStarOptions::Planner();
  EXPECT_EQ(message(o), "");
  o.analytic_every = -1;
  EXPECT_NE(message(o).find("analytic_every"), std::string::npos);
  o = {};
  o.steer_cost_m = INFINITY;
  EXPECT_NE(message(o).find("steer_cost_m"), std::string::npos);
  o = {};
  o.time_limit_s = NAN;
  EXPECT_NE(message(o).find("time_limit_s"), std::string::npos);
  EXPECT_THROW(FootprintCollisionTest(BoxMap(4, 4, {}), CircleFootprint{{}, 0.4}),
               std::invalid_argument);
}

// The 2-D distance: 0 at the goal, about the Euclidean distance in the open (within the
// 8 % of 8-connected moves and one cell), around a wall the way round, infinite where
// walled off.
TEST(HybridAStar, ObstacleDistanceGoesRoundWalls) {
  const OccupancyGrid g = BoxMap(10, 10, {{5, 0, 5.2, 8}});
  const ObstacleDistance od(g, 2.0, 2.0);
  EXPECT_NEAR(od.At(2.0, 2.0), 0.0, 1e-9);
  EXPECT_GE(od.At(2.0, 6.0), 4.0 - 0.1);
  EXPECT_LE(od.At(2.0, 6.0), 4.0 * 1.09);
  EXPECT_GT(od.At(8.0, 2.0), 2.0 * std::hypot(3.1, 6.0) - 0.5);  // over the wall's end at y = 8
  EXPECT_TRUE(std::isinf(od.At(5.1, 4.0)));
  EXPECT_TRUE(std::isinf(od.At(-1.0, 4.0)));
  // On 0.2 m cells: a lower bound of the fine distance, within two coarse cells of it.
  const ObstacleDistance coarse(g, 2.0, 2.0, 0.2);
  for (const auto& [x, y] : {std::pair{2.0, 6.0}, {8.0, 2.0}, {9.0, 9.0}, {4.0, 1.0}}) {
    EXPECT_LE(coarse.At(x, y), od.At(x, y) + 1e-6) << x << ", " << y;
    EXPECT_GE(coarse.At(x, y), od.At(x, y) - 0.45) << x << ", " << y;
  }
  EXPECT_THROW(ObstacleDistance(g, 2.0, 2.0, -1.0), std::invalid_argument);
}

// The footprint test is conservative: a circle clear by more than a cell's diagonal is
// free, one that overlaps an obstacle is not, and leaving the map is a collision.
TEST(HybridAStar, FootprintTestIsConservative) {
  const World w(BoxMap(10, 10, {{5, 0, 6, 10}}));
  const double ahead = 0.5 * Vehicle().wheelbase_m;
  EXPECT_FALSE(w.hits({5.0 - ahead - 0.45 - 0.1 - 0.1, 5.0, 0.0}));
  EXPECT_TRUE(w.hits({5.0 - ahead - 0.3, 5.0, 0.0}));
  EXPECT_TRUE(w.hits({-2.0, 5.0, 0.0}));
}

// Random boxes on seeded maps: every path found is feasible.
TEST(HybridAStar, RandomMapsGiveFeasiblePaths) {
  int found = 0, queries = 0;
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> x(1.0, 19.0), y(1.0, 14.0), size(0.5, 2.5),
        yaw(-M_PI, M_PI);
    std::vector<testing_maps::Box> boxes;
    for (int b = 0; b < 12; ++b) {
      const double cx = x(rng), cy = y(rng), sx = size(rng), sy = size(rng);
      boxes.push_back({cx - sx / 2, cy - sy / 2, cx + sx / 2, cy + sy / 2});
    }
    const World w(BoxMap(20, 15, boxes));
    for (int q = 0; q < 3; ++q) {
      Pose2 s, g;
      do s = {x(rng), y(rng), yaw(rng)};
      while (w.hits(s));
      do g = {x(rng), y(rng), yaw(rng)};
      while (w.hits(g) || std::hypot(g.x_m - s.x_m, g.y_m - s.y_m) < 5.0);
      HybridAStarOptions o = HybridAStarOptions::Planner();
      o.max_expansions = 20000;
      const HybridAStarResult r = w.Plan(s, g, o);
      ++queries;
      if (!r.found) {
        EXPECT_FALSE(r.message.empty());
        EXPECT_LE(r.expansions, o.max_expansions + 1);
        continue;
      }
      ++found;
      SCOPED_TRACE(testing::Message() << "seed " << seed << " query " << q);
      ExpectFeasible(r, s, g, w.hits, o);
    }
  }
  RecordProperty("found", found);
  RecordProperty("queries", queries);
  EXPECT_GE(found, queries * 2 / 3);  // most random pairs are connected
}

}  // namespace
}  // namespace strnav::planning
