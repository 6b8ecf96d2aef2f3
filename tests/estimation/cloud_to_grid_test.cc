// 3D cloud -> 2D occupancy (Eq. 21) on a constructed scene with known footprints.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "strnav/estimation/cloud_to_grid.h"
#include "strnav/planning/map_io.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using planning::Cell;
using strnav::testing::ErrorOf;

struct Box {
  double x0, y0, x1, y1, height;
};

// Ground (z = 0, filtered out), two boxes whose tops and sides are sampled, a canopy at
// z = 3 m (above z_max, passable) over free ground, and sparse sensor noise.
std::vector<Eigen::Vector3d> Scene(const std::vector<Box>& boxes, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 40000; ++i) p.emplace_back(20 * u(rng), 20 * u(rng), 0.02 * u(rng));
  for (int i = 0; i < 8000; ++i) p.emplace_back(14 + 4 * u(rng), 2 + 4 * u(rng), 3.0);
  for (const Box& b : boxes) {
    const double area = (b.x1 - b.x0) * (b.y1 - b.y0);
    for (int i = 0; i < static_cast<int>(600 * area); ++i)
      p.emplace_back(b.x0 + (b.x1 - b.x0) * u(rng), b.y0 + (b.y1 - b.y0) * u(rng), b.height);
    for (int i = 0; i < 2000; ++i) {
      const double t = u(rng), z = b.height * u(rng);
      p.emplace_back(b.x0 + (b.x1 - b.x0) * t, b.y0, z);
      p.emplace_back(b.x0 + (b.x1 - b.x0) * t, b.y1, z);
      p.emplace_back(b.x0, b.y0 + (b.y1 - b.y0) * t, z);
      p.emplace_back(b.x1, b.y0 + (b.y1 - b.y0) * t, z);
    }
  }
  return p;
}

TEST(CloudToGrid, FootprintsOfAConstructedScene) {
  const std::vector<Box> boxes = {{3.0, 4.0, 6.0, 8.0, 1.2}, {10.0, 12.0, 11.0, 17.0, 1.0}};
  CloudToGridOptions o;
  o.z_min_m = 0.2;
  o.z_max_m = 1.5;
  o.resolution_m = 0.1;
  o.min_points = 2;
  const planning::OccupancyGrid g = CloudToOccupancyGrid(Scene(boxes, 3), o);
  int inter = 0, uni = 0;
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      double x, y;
      g.CellToWorld({c, r}, &x, &y);
      bool truth = false;
      for (const Box& b : boxes) truth |= x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1;
      const bool occ = g.at({c, r}) == Cell::kOccupied;
      inter += truth && occ;
      uni += truth || occ;
    }
  }
  const double iou = static_cast<double>(inter) / uni;
  std::printf("footprint IoU %.3f (%d / %d cells)\n", iou, inter, uni);
  EXPECT_GE(iou, 0.9);
  // The canopy (z = 3 m) and the ground leave their cells free.
  const auto canopy = g.WorldToCell(16.0, 4.0);
  ASSERT_TRUE(canopy.has_value());
  EXPECT_EQ(g.at(*canopy), Cell::kFree);
  // The grid round-trips through map_server YAML + PGM.
  const std::string yaml = strnav::testing::ScratchPath("cloud_map.yaml");
  planning::SaveRosMap(yaml, g);
  const planning::OccupancyGrid back = planning::LoadRosMap(yaml);
  EXPECT_EQ(back.width(), g.width());
  EXPECT_EQ(back.cells(), g.cells());
}

TEST(CloudToGrid, BadOptionsNameTheField) {
  const std::vector<Eigen::Vector3d> p = {{0, 0, 0.5}};
  CloudToGridOptions o;
  o.z_min_m = 2.0;
  o.z_max_m = 1.0;
  EXPECT_NE(ErrorOf([&] { CloudToOccupancyGrid(p, o); }).find("z_min_m"), std::string::npos);
  o = {};
  o.resolution_m = 0.0;
  EXPECT_NE(ErrorOf([&] { CloudToOccupancyGrid(p, o); }).find("resolution_m"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { CloudToOccupancyGrid({}, {}); }).find("empty"), std::string::npos);
  o = {};
  o.resolution_m = 1e-6;
  const std::vector<Eigen::Vector3d> wide = {{0, 0, 0}, {1000, 1000, 0}};
  EXPECT_NE(ErrorOf([&] { CloudToOccupancyGrid(wide, o); }).find("1e8"), std::string::npos);
}

}  // namespace
}  // namespace strnav::estimation
