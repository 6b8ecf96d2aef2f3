#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "data_dir.h"
#include "strnav/planning/demo_map.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/map_io.h"
#include "strnav/planning/queries.h"
#include "strnav/planning/smoothing.h"

namespace strnav::planning {
namespace {

std::string SourceFile(const std::string& relative) {
  return (std::filesystem::path(STRNAV_SOURCE_DIR) / relative).string();
}

TEST(DemoMap, ShippedFileIsWhatTheGeneratorMakes) {
  const std::string yaml = SourceFile("data/maps/demo.yaml");
  if (!std::filesystem::exists(yaml)) GTEST_FAIL() << "missing " << yaml;
  const OccupancyGrid shipped = LoadRosMap(yaml);
  const OccupancyGrid made = MakeDemoMap();
  EXPECT_EQ(shipped.width(), 1200);
  EXPECT_EQ(shipped.height(), 800);
  EXPECT_DOUBLE_EQ(shipped.resolution_m(), 0.05);
  EXPECT_EQ(shipped.cells(), made.cells()) << "regenerate with: strnav map demo";
  // Most of the free space is one connected region after inflation.
  const OccupancyGrid inflated = Inflate(made, 0.45);
  size_t free = 0;
  for (Cell c : inflated.cells()) free += c == Cell::kFree;
  EXPECT_GT(LargestFreeRegion(inflated).size(), 0.95 * free);
  EXPECT_NE(MakeDemoMap({60, 40, 0.05, 8}).cells(), made.cells());  // the seed matters
}

TEST(Resample, EvenSpacingWithEnds) {
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {3, 0}, {3, 4}};
  const auto r = Resample(p, 0.5);
  ASSERT_EQ(r.size(), 15u);  // 7 m in 14 steps of 0.5 m
  EXPECT_EQ(r.front(), p.front());
  EXPECT_EQ(r.back(), p.back());
  for (size_t i = 1; i < r.size(); ++i) EXPECT_LE((r[i] - r[i - 1]).norm(), 0.5 + 1e-12);
  EXPECT_NEAR(r[6].x(), 3.0, 1e-12);
}

// The smoother on every B1 query (20 queries, seed 42, >= 10 m apart) of a map:
// every path is smoothed, collision-free on the inflated grid, keeps its endpoints,
// is not much longer than the A* path, and its discrete curvature (turn angle over
// the mean segment length at every vertex) is at most 1 / R_min = 0.8 1/m. The
// solver aims at 0.99 of the limit (curvature_margin); the check allows no excess
// over the limit itself.
void ExpectEveryB1QuerySmoothedWithinTheLimits(const OccupancyGrid& raw) {
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  GridPlanner planner(inflated);
  const PathSmoother smoother(raw, inflated);
  SmootherOptions so;
  ASSERT_TRUE(so.hard_curvature);
  // The answer is the evaluation budget's, not the wall clock's (a sanitizer build is
  // several times slower): the safety net out of the way.
  so.max_time_s = 60.0;
  PlannerOptions o;
  o.kind = PlannerKind::kImproved;
  int q = 0;
  for (const auto& [s, g] : DrawQueries(inflated, 20, 42, 10.0)) {
    SCOPED_TRACE("query " + std::to_string(q++));
    const PlanResult r = planner.Plan(s, g, o);
    ASSERT_EQ(r.status, PlanStatus::kSolved);
    const SmoothResult sr = smoother.Smooth(r.points_m, so);
    EXPECT_TRUE(sr.smoothed) << sr.message;
    EXPECT_TRUE(sr.collision_free);
    EXPECT_TRUE(smoother.CollisionFree(sr.points_m));
    EXPECT_EQ(sr.points_m.front(), r.points_m.front());
    EXPECT_EQ(sr.points_m.back(), r.points_m.back());
    EXPECT_LE(MaxDiscreteCurvature(sr.points_m), so.max_curvature_inv_m);
    EXPECT_DOUBLE_EQ(sr.max_curvature_inv_m, MaxDiscreteCurvature(sr.points_m));
    EXPECT_LT(ComputePathMetrics(sr.points_m).length_m, 1.05 * r.length_m);
  }
}

TEST(Smoothing, EveryB1QueryOnTheDemoMapMeetsTheCurvatureLimitCollisionFree) {
  ExpectEveryB1QuerySmoothedWithinTheLimits(MakeDemoMap());
}

TEST(Smoothing, EveryB1QueryOnDepotMeetsTheCurvatureLimitCollisionFree) {
  STRNAV_REQUIRE_DATA(yaml, "ros_maps/depot.yaml");
  ExpectEveryB1QuerySmoothedWithinTheLimits(LoadRosMap(yaml));
}

TEST(Smoothing, EveryB1QueryOnWarehouseMeetsTheCurvatureLimitCollisionFree) {
  STRNAV_REQUIRE_DATA(yaml, "ros_maps/warehouse.yaml");
  ExpectEveryB1QuerySmoothedWithinTheLimits(LoadRosMap(yaml));
}

// With the curvature as a penalty only (hard_curvature: false) the paths stay
// collision-free but may exceed the limit: what the constraint is for.
TEST(Smoothing, PenaltyOnlyStaysCollisionFree) {
  const OccupancyGrid raw = MakeDemoMap();
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  GridPlanner planner(inflated);
  const PathSmoother smoother(raw, inflated);
  SmootherOptions so;
  so.hard_curvature = false;
  PlannerOptions o;
  o.kind = PlannerKind::kImproved;
  int smoothed = 0;
  for (const auto& [s, g] : DrawQueries(inflated, 20, 42, 10.0)) {
    const PlanResult r = planner.Plan(s, g, o);
    ASSERT_EQ(r.status, PlanStatus::kSolved);
    const SmoothResult sr = smoother.Smooth(r.points_m, so);
    EXPECT_TRUE(smoother.CollisionFree(sr.points_m));
    smoothed += sr.smoothed;
  }
  EXPECT_GE(smoothed, 18);
}

TEST(DiscreteCurvature, CircleStraightAndGradient) {
  // Three points on a circle of radius R, 0.2 m apart: the turn angle over the
  // chord length is 1/R up to O(h^2 / R^2).
  const double R = 1.25, dphi = 0.2 / R;
  const auto on_circle = [&](double phi) {
    return Eigen::Vector2d(R * std::sin(phi), R - R * std::cos(phi));
  };
  const double chord = 2 * R * std::sin(dphi / 2);
  EXPECT_NEAR(DiscreteCurvature(on_circle(0), on_circle(dphi), on_circle(2 * dphi)), dphi / chord,
              1e-12);
  EXPECT_NEAR(DiscreteCurvature(on_circle(0), on_circle(dphi), on_circle(2 * dphi)), 1 / R, 1e-3);
  EXPECT_LT(DiscreteCurvature(on_circle(2 * dphi), on_circle(dphi), on_circle(0)), 0.0);  // right
  EXPECT_EQ(DiscreteCurvature({0, 0}, {1, 0}, {2, 0}), 0.0);
  EXPECT_EQ(DiscreteCurvature({0, 0}, {0, 0}, {2, 0}), 0.0);  // a zero-length segment
  // Analytic gradient against central differences.
  const Eigen::Vector2d p[3] = {{0.1, -0.2}, {0.9, 0.15}, {1.4, 0.9}};
  Eigen::Vector2d grad[3];
  DiscreteCurvature(p[0], p[1], p[2], grad);
  for (int k = 0; k < 3; ++k) {
    for (int d = 0; d < 2; ++d) {
      Eigen::Vector2d q[3] = {p[0], p[1], p[2]};
      const double eps = 1e-6;
      q[k][d] += eps;
      const double up = DiscreteCurvature(q[0], q[1], q[2]);
      q[k][d] -= 2 * eps;
      const double down = DiscreteCurvature(q[0], q[1], q[2]);
      EXPECT_NEAR(grad[k][d], (up - down) / (2 * eps), 1e-7) << "point " << k << " coord " << d;
    }
  }
  EXPECT_NEAR(MaxDiscreteCurvature({{0, 0}, {1, 0}, {1, 1}}), (M_PI / 2) / 1.0, 1e-12);
}

TEST(Smoothing, RoundsACornerAwayFromObstacles) {
  OccupancyGrid raw(200, 200, 0.05, 0, 0);
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  const PathSmoother smoother(raw, inflated);
  const std::vector<Eigen::Vector2d> corner = {{2, 2}, {8, 2}, {8, 8}};
  const SmoothResult sr = smoother.Smooth(corner);
  ASSERT_TRUE(sr.smoothed) << sr.message;
  EXPECT_LE(sr.max_curvature_inv_m, 0.8);  // the limit; a corner is infinite
  // The rounded corner passes inside the original one.
  double closest = 1e9;
  for (const auto& p : sr.points_m) closest = std::min(closest, (p - Eigen::Vector2d(8, 2)).norm());
  EXPECT_GT(closest, 0.3);
}

// An L of corridors 1.2 m wide: at the 0.45 m inflation 0.3 m of free band is left,
// and no curve of radius 1 / 0.8 m gets round the corner inside it. The smoother says
// so, names where, and keeps the pruned path (collision-free).
OccupancyGrid LCorridors() {
  OccupancyGrid raw(200, 200, 0.05, 0, 0, Cell::kOccupied);
  const auto carve = [&](double x0, double y0, double x1, double y1) {
    for (int r = static_cast<int>(y0 / 0.05); r < static_cast<int>(y1 / 0.05); ++r) {
      for (int c = static_cast<int>(x0 / 0.05); c < static_cast<int>(x1 / 0.05); ++c) {
        raw.set({c, r}, Cell::kFree);
      }
    }
  };
  // 1.1 m wide: inflated by 0.45 m, 0.2 m for the centre, and the widest arc through the
  // corner has a radius of 0.2 / (1 - 1/sqrt(2)) = 0.68 m, under R_min = 1.25 m.
  carve(1.0, 1.0, 8.2, 2.1);  // along x, y in [1, 2.1]
  carve(7.1, 1.0, 8.2, 9.0);  // along y, x in [7.1, 8.2]
  return raw;
}

TEST(Smoothing, SaysWhenACornerIsTooTightForTheLimit) {
  const OccupancyGrid raw = LCorridors();
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  const PathSmoother smoother(raw, inflated);
  const std::vector<Eigen::Vector2d> path = {{2.0, 1.55}, {7.65, 1.55}, {7.65, 8.0}};
  ASSERT_TRUE(smoother.CollisionFree(path));
  SmootherOptions o;
  o.max_time_s = 60.0;  // the budget's answer, not the wall clock's (sanitizer builds)
  const SmoothResult sr = smoother.Smooth(path, o);
  EXPECT_FALSE(sr.smoothed);
  EXPECT_TRUE(sr.collision_free);
  EXPECT_EQ(sr.points_m, path);
  // No curve was found within the rounds, or the budget of constrained evaluations ran
  // out first, or the curves within the limit left the free space: each names the place,
  // the first two the curvature needed.
  const bool tight = sr.message.rfind("corner too tight for the curvature limit: ", 0) == 0;
  const bool spent = sr.message.rfind("constrained evaluations spent", 0) == 0;
  const bool leaves = sr.message.rfind("smoothed path not collision-free: ", 0) == 0;
  EXPECT_TRUE(tight || spent || leaves) << sr.message;
  double x = 0, y = 0;
  if (tight || spent) {
    double kappa = 0;
    const size_t at = sr.message.find(": ", spent ? sr.message.find(')') : 0);
    ASSERT_NE(at, std::string::npos) << sr.message;
    ASSERT_EQ(std::sscanf(sr.message.c_str() + at, ": %lf 1/m", &kappa), 1) << sr.message;
    EXPECT_GT(kappa, 0.8);
  }
  const size_t near = sr.message.find("near (");
  ASSERT_NE(near, std::string::npos) << sr.message;
  ASSERT_EQ(std::sscanf(sr.message.c_str() + near, "near (%lf, %lf)", &x, &y), 2) << sr.message;
  if (tight || spent) {
    EXPECT_LT(std::hypot(x - 7.65, y - 1.55), 1.5) << sr.message;  // at the corner
  } else {
    // A blocked cell of the inflated grid at the place named (to its two decimals).
    const auto cell = inflated.WorldToCell(x, y);
    ASSERT_TRUE(cell.has_value()) << sr.message;
    bool blocked = false;
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc)
        blocked |= inflated.IsBlocked({cell->col + dc, cell->row + dr});
    }
    EXPECT_TRUE(blocked) << sr.message;
  }
  // Deterministic: the same answer again.
  EXPECT_EQ(smoother.Smooth(path, o).message, sr.message);
}

// The constrained phase has a budget of evaluations; with none left the corner is
// reported with that reason, and a path that needs no constrained solve is unaffected.
TEST(Smoothing, ConstrainedEvaluationBudget) {
  OccupancyGrid raw(200, 200, 0.05, 0, 0);
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  const PathSmoother smoother(raw, inflated);
  SmootherOptions o;
  o.max_constrained_evaluations = 0;
  o.curvature_stages = 0;  // no penalty: the corner stays a corner for the constraints
  const SmoothResult sr = smoother.Smooth({{2, 2}, {8, 2}, {8, 8}}, o);
  EXPECT_FALSE(sr.smoothed);
  EXPECT_EQ(sr.message.rfind("constrained evaluations spent (max_constrained_evaluations 0)", 0),
            0u)
      << sr.message;
  const SmoothResult straight = smoother.Smooth({{2, 2}, {8, 2}}, o);
  EXPECT_TRUE(straight.smoothed) << straight.message;
  o.max_constrained_evaluations = -1;
  EXPECT_THROW(smoother.Smooth({{2, 2}, {8, 2}}, o), std::invalid_argument);
}

// A smoother built on another's distance field (the missions' tight-grid smoother)
// measures the same clearance as one that computes it, and checks on its own
// inflated grid: a lane 0.85 m wide (between cell centres) is blocked at the 0.45 m
// inflation, free at 0.2 m.
TEST(Smoothing, SharedDistanceFieldWithAnotherInflatedGrid) {
  OccupancyGrid raw(120, 80, 0.05, 0, 0);
  for (int c = 0; c < raw.width(); ++c) {
    for (int r : {30, 47}) raw.set({c, r}, Cell::kOccupied);  // walls at y = 1.525, 2.375 m
  }
  const OccupancyGrid wide = Inflate(raw, 0.45), tight = Inflate(raw, 0.2);
  const PathSmoother base(raw, wide);
  const PathSmoother shared(base, tight);
  const PathSmoother fresh(raw, tight);
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(3.3, 1.7), Eigen::Vector2d(3.0, 1.95),
        Eigen::Vector2d(5.0, 0.5), Eigen::Vector2d(2.2, 3.6)}) {
    Eigen::Vector2d g_shared, g_fresh;
    EXPECT_EQ(shared.Clearance(p, &g_shared), fresh.Clearance(p, &g_fresh));
    EXPECT_EQ(g_shared, g_fresh);
    EXPECT_EQ(shared.Clearance(p), base.Clearance(p));
  }
  EXPECT_NEAR(shared.Clearance({3.0, 1.95}), 0.425, 0.03);  // mid-lane
  const std::vector<Eigen::Vector2d> lane = {{0.5, 1.95}, {5.5, 1.95}};
  EXPECT_FALSE(base.CollisionFree(lane));
  EXPECT_TRUE(shared.CollisionFree(lane));
  EXPECT_THROW(PathSmoother(base, OccupancyGrid(100, 80, 0.05, 0, 0)), std::invalid_argument);
  EXPECT_THROW(PathSmoother(base, OccupancyGrid(120, 80, 0.05, 0.1, 0)), std::invalid_argument);
}

TEST(Reference, StraightLineSpeedProfile) {
  ReferenceOptions o;
  o.max_speed_mps = 1.0;
  o.max_accel_mps2 = 0.5;
  o.dt_s = 0.05;
  const auto ref = MakeReference({{0, 0}, {10, 0}}, o).samples();
  ASSERT_GT(ref.size(), 10u);
  EXPECT_DOUBLE_EQ(ref.front().v_mps, 0.0);
  EXPECT_NEAR(ref.back().v_mps, 0.0, 1e-9);
  EXPECT_NEAR(ref.back().x_m, 10.0, 1e-6);
  double vmax = 0.0;
  for (size_t k = 1; k < ref.size(); ++k) {
    const double dt = ref[k].t_s - ref[k - 1].t_s;
    EXPECT_GT(dt, 0.0);
    EXPECT_LE(dt, o.dt_s + 1e-9);
    EXPECT_LE(std::abs(ref[k].v_mps - ref[k - 1].v_mps), o.max_accel_mps2 * dt + 1e-6);
    EXPECT_NEAR(ref[k].omega_radps, 0.0, 1e-9);
    EXPECT_NEAR(ref[k].yaw_rad, 0.0, 1e-12);
    vmax = std::max(vmax, ref[k].v_mps);
  }
  EXPECT_NEAR(vmax, 1.0, 1e-9);
  // 10 m at 1 m/s with 2 s ramps: 2 s + 8 s + 2 s... the ramps cover 1 m each: 12 s.
  EXPECT_NEAR(ref.back().t_s, 12.0, 0.05);
}

TEST(Reference, CircleHasOmegaEqualVKappaAndBoundedLateralAcceleration) {
  std::vector<Eigen::Vector2d> circle;
  const double R = 2.0;
  for (int k = 0; k <= 400; ++k) {
    const double a = M_PI * k / 400.0;  // a half circle
    circle.emplace_back(R * std::sin(a), R - R * std::cos(a));
  }
  ReferenceOptions o;
  o.max_speed_mps = 2.0;
  o.max_lateral_accel_mps2 = 0.5;  // v <= sqrt(0.5 * 2) = 1
  o.start_speed_mps = 1.0;
  o.end_speed_mps = 1.0;
  const auto ref = MakeReference(circle, o).samples();
  for (size_t k = 2; k + 2 < ref.size(); ++k) {
    EXPECT_NEAR(ref[k].curvature_inv_m, 1.0 / R, 0.02);
    EXPECT_NEAR(ref[k].omega_radps, ref[k].v_mps * ref[k].curvature_inv_m, 1e-9);
    EXPECT_LE(ref[k].v_mps * ref[k].v_mps / R, o.max_lateral_accel_mps2 * 1.03);
  }
  // Unwrapped; the end headings are those of the end segments (half a 5 cm step off).
  EXPECT_NEAR(ref.back().yaw_rad - ref.front().yaw_rad, M_PI, 0.03);
}

TEST(Reference, BadInputIsRefused) {
  EXPECT_THROW(MakeReference({{1, 1}}), std::invalid_argument);
  EXPECT_THROW(MakeReference({{1, 1}, {1, 1}}), std::invalid_argument);
  ReferenceOptions o;
  o.dt_s = 0.0;
  EXPECT_THROW(MakeReference({{0, 0}, {1, 0}}, o), std::invalid_argument);
}

// A path shorter than one sample, from (almost) a standstill to a stop: a short,
// finite reference, not ~1e8 samples of a near-zero speed (a mission once hung there).
TEST(Reference, TinyPathFromRestIsShortAndFinite) {
  ReferenceOptions o;
  o.dt_s = 0.01;
  for (double v0 : {0.0, 1e-9, 1e-7}) {
    o.start_speed_mps = v0;
    const auto ref = MakeReference({{3.0, 4.0}, {3.001, 4.0}}, o).samples();
    ASSERT_GE(ref.size(), 2u) << v0;
    EXPECT_LT(ref.size(), 100u) << v0;
    EXPECT_LE(ref.back().t_s, 2.0 * std::sqrt(0.05 / o.max_accel_mps2) + 1e-9) << v0;
    EXPECT_NEAR(ref.back().x_m, 3.001, 1e-9) << v0;
  }
}

TEST(Reference, CsvHasTheTrackingHeader) {
  const auto ref = MakeReference({{0, 0}, {2, 0}}).samples();
  const auto path = std::filesystem::temp_directory_path() / "strnav_ref.csv";
  vehicle::WriteReferenceCsv(path.string(), MakeReference({{0, 0}, {2, 0}}));
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,yaw,v,omega");
  size_t lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  EXPECT_EQ(lines, ref.size());
}

}  // namespace
}  // namespace strnav::planning
