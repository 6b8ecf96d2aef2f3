#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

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
  if (!std::filesystem::exists(yaml)) GTEST_SKIP() << "missing " << yaml;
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

// The smoother on every B1 query of the demo map: collision-free on the inflated
// grid, endpoints kept, smoother than the A* path, curvature near the limit.
TEST(Smoothing, EveryB1QueryOnTheDemoMapStaysCollisionFree) {
  const OccupancyGrid raw = MakeDemoMap();
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  GridPlanner planner(inflated);
  const PathSmoother smoother(raw, inflated);
  PlannerOptions o;
  o.kind = PlannerKind::kImproved;
  int smoothed = 0;
  for (const auto& [s, g] : DrawQueries(inflated, 20, 42, 10.0)) {
    const PlanResult r = planner.Plan(s, g, o);
    ASSERT_EQ(r.status, PlanStatus::kSolved);
    const SmoothResult sr = smoother.Smooth(r.points_m);
    EXPECT_TRUE(sr.collision_free);
    EXPECT_TRUE(smoother.CollisionFree(sr.points_m));
    EXPECT_EQ(sr.points_m.front(), r.points_m.front());
    EXPECT_EQ(sr.points_m.back(), r.points_m.back());
    if (!sr.smoothed) continue;
    ++smoothed;
    EXPECT_LT(sr.max_curvature_inv_m, 1.5);  // the vertices of the A* path are corners
    const double length = ComputePathMetrics(sr.points_m).length_m;
    EXPECT_LT(length, 1.05 * r.length_m);
  }
  EXPECT_GE(smoothed, 18);
}

TEST(Smoothing, RoundsACornerAwayFromObstacles) {
  OccupancyGrid raw(200, 200, 0.05, 0, 0);
  const OccupancyGrid inflated = Inflate(raw, 0.45);
  const PathSmoother smoother(raw, inflated);
  const std::vector<Eigen::Vector2d> corner = {{2, 2}, {8, 2}, {8, 8}};
  const SmoothResult sr = smoother.Smooth(corner);
  ASSERT_TRUE(sr.smoothed) << sr.message;
  EXPECT_LT(sr.max_curvature_inv_m, 1.0);  // the limit is 0.8; a corner is infinite
  // The rounded corner passes inside the original one.
  double closest = 1e9;
  for (const auto& p : sr.points_m) closest = std::min(closest, (p - Eigen::Vector2d(8, 2)).norm());
  EXPECT_GT(closest, 0.3);
}

TEST(Reference, StraightLineSpeedProfile) {
  ReferenceOptions o;
  o.max_speed_mps = 1.0;
  o.max_accel_mps2 = 0.5;
  o.dt_s = 0.05;
  const auto ref = MakeReference({{0, 0}, {10, 0}}, o);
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
  const auto ref = MakeReference(circle, o);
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
    const auto ref = MakeReference({{3.0, 4.0}, {3.001, 4.0}}, o);
    ASSERT_GE(ref.size(), 2u) << v0;
    EXPECT_LT(ref.size(), 100u) << v0;
    EXPECT_LE(ref.back().t_s, 2.0 * std::sqrt(0.05 / o.max_accel_mps2) + 1e-9) << v0;
    EXPECT_NEAR(ref.back().x_m, 3.001, 1e-9) << v0;
  }
}

TEST(Reference, CsvHasTheTrackingHeader) {
  const auto ref = MakeReference({{0, 0}, {2, 0}});
  const auto path = std::filesystem::temp_directory_path() / "strnav_ref.csv";
  WriteReferenceCsv(path.string(), ref);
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
