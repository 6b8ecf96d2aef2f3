#include "strnav/planning/map_generator.h"

#include <cmath>

#include <gtest/gtest.h>

#include "strnav/planning/inflation.h"
#include "strnav/planning/map_io.h"
#include "strnav/planning/queries.h"

namespace strnav::planning {
namespace {

size_t FreeCells(const OccupancyGrid& g) {
  size_t n = 0;
  for (Cell c : g.cells()) n += c == Cell::kFree;
  return n;
}

GeneratedMapOptions Kind(MapKind k, unsigned seed) {
  GeneratedMapOptions o;
  o.kind = k;
  o.seed = seed;
  return o;
}

TEST(MapGenerator, NamesRoundTrip) {
  for (MapKind k : AllMapKinds()) EXPECT_EQ(ParseMapKind(ToString(k)), k);
  EXPECT_FALSE(ParseMapKind("forest").has_value());
  EXPECT_EQ(AllMapKinds().size(), 4u);
}

// Every kind and seed: deterministic, the default size, a closed boundary, and free
// space a 0.45 m inflation leaves connected enough for B1's 20 queries (at least a
// third of the map's diagonal apart, as the suite draws them).
TEST(MapGenerator, EveryKindIsDeterministicClosedAndPlannable) {
  for (MapKind k : AllMapKinds()) {
    for (unsigned seed : {1u, 2u, 3u, 17u}) {
      SCOPED_TRACE(ToString(k) + " seed " + std::to_string(seed));
      const OccupancyGrid g = GenerateMap(Kind(k, seed));
      EXPECT_EQ(g.cells(), GenerateMap(Kind(k, seed)).cells());
      EXPECT_NE(g.cells(), GenerateMap(Kind(k, seed + 1)).cells());
      const bool maze = k == MapKind::kMaze, open = k == MapKind::kOpen;
      EXPECT_EQ(g.width(), maze ? 300 : 800);
      EXPECT_EQ(g.height(), maze ? 300 : open ? 800 : 600);
      for (int c = 0; c < g.width(); ++c) {
        ASSERT_TRUE(g.IsBlocked({c, 0}) && g.IsBlocked({c, g.height() - 1}));
      }
      for (int r = 0; r < g.height(); ++r) {
        ASSERT_TRUE(g.IsBlocked({0, r}) && g.IsBlocked({g.width() - 1, r}));
      }
      const size_t free = FreeCells(g);
      EXPECT_GT(free, g.cells().size() / 3);         // mostly space to drive in ...
      EXPECT_LT(free, g.cells().size() * 99 / 100);  // ... and things in the way
      const OccupancyGrid inflated = Inflate(g, 0.45);
      const double diagonal_m = std::hypot(g.width(), g.height()) * g.resolution_m();
      EXPECT_NO_THROW(DrawQueries(inflated, 20, 42, std::min(10.0, diagonal_m / 3)));
    }
  }
}

// A maze is perfect plus loops: every passage is reachable from every other.
TEST(MapGenerator, MazePassagesAreAllConnected) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const OccupancyGrid g = GenerateMap(Kind(MapKind::kMaze, seed));
    EXPECT_EQ(LargestFreeRegion(g).size(), FreeCells(g)) << "seed " << seed;
  }
}

// An office has its spine: a row free over at least 90 % of the map's width.
TEST(MapGenerator, OfficeHasACorridorAcrossTheMap) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const OccupancyGrid g = GenerateMap(Kind(MapKind::kOffice, seed));
    int best = 0;
    for (int r = 0; r < g.height(); ++r) {
      int run = 0;
      for (int c = 0; c < g.width(); ++c) {
        run = g.IsBlocked({c, r}) ? 0 : run + 1;
        best = std::max(best, run);
      }
    }
    EXPECT_GE(best, g.width() * 9 / 10) << "seed " << seed;
  }
}

TEST(MapGenerator, SizeAndResolutionOptions) {
  GeneratedMapOptions o = Kind(MapKind::kOpen, 4);
  o.resolution_m = 0.1;
  o.width_m = 25.0;
  o.height_m = 12.0;
  const OccupancyGrid g = GenerateMap(o);
  EXPECT_EQ(g.width(), 250);
  EXPECT_EQ(g.height(), 120);
  EXPECT_DOUBLE_EQ(g.resolution_m(), 0.1);
  const auto throws_naming = [](GeneratedMapOptions bad, const std::string& key) {
    try {
      GenerateMap(bad);
      ADD_FAILURE() << "no error for " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  GeneratedMapOptions bad = o;
  bad.resolution_m = 0.001;
  throws_naming(bad, "resolution_m");
  bad = o;
  bad.resolution_m = std::nan("");
  throws_naming(bad, "resolution_m");
  bad = o;
  bad.width_m = 5.0;
  throws_naming(bad, "width_m");
  bad = o;
  bad.height_m = 1e300;
  throws_naming(bad, "height_m");
  bad = o;
  bad.resolution_m = 0.01;
  bad.width_m = bad.height_m = 500.0;  // 2.5e9 cells
  throws_naming(bad, "cells");
}

TEST(MapGenerator, WrittenAndReadBackUnchanged) {
  const OccupancyGrid g = GenerateMap(Kind(MapKind::kParking, 5));
  const std::string yaml = testing::TempDir() + "/strnav_generated_parking.yaml";
  SaveRosMap(yaml, g, "pgm");
  const OccupancyGrid back = LoadRosMap(yaml);
  EXPECT_EQ(back.cells(), g.cells());
  EXPECT_DOUBLE_EQ(back.resolution_m(), g.resolution_m());
}

// Each source cell becomes a block of cell_size / resolution cells; the crop keeps
// the origin corner.
TEST(ResampleMap, BlocksOfCellsAndCrop) {
  OccupancyGrid src(2, 2, 1.0, 0, 0);
  src.set({1, 0}, Cell::kOccupied);
  src.set({0, 1}, Cell::kUnknown);
  const OccupancyGrid g = ResampleMap(src, 1.0, 0.25, 100, 100);
  ASSERT_EQ(g.width(), 8);
  ASSERT_EQ(g.height(), 8);
  EXPECT_DOUBLE_EQ(g.resolution_m(), 0.25);
  for (int r = 0; r < 8; ++r) {
    for (int c = 0; c < 8; ++c) {
      const Cell want = (c >= 4 && r < 4)   ? Cell::kOccupied
                        : (c < 4 && r >= 4) ? Cell::kUnknown
                                            : Cell::kFree;
      ASSERT_EQ(g.at({c, r}), want) << c << "," << r;
    }
  }
  const OccupancyGrid cropped = ResampleMap(src, 1.0, 0.25, 5, 3);
  EXPECT_EQ(cropped.width(), 5);
  EXPECT_EQ(cropped.height(), 3);
  EXPECT_EQ(cropped.at({4, 0}), Cell::kOccupied);
  EXPECT_EQ(cropped.at({3, 2}), Cell::kFree);
  EXPECT_THROW(ResampleMap(src, 0.0, 0.25, 5, 5), std::invalid_argument);
}

}  // namespace
}  // namespace strnav::planning
