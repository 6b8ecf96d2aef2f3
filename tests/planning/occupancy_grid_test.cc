#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {
namespace {

TEST(OccupancyGrid, WorldCellRoundTrip) {
  OccupancyGrid g(40, 20, 0.05, -1.0, 2.0);
  const auto c = g.WorldToCell(-1.0 + 0.05 * 7.5, 2.0 + 0.05 * 3.2);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->col, 7);
  EXPECT_EQ(c->row, 3);
  double x, y;
  g.CellToWorld(*c, &x, &y);
  EXPECT_NEAR(x, -1.0 + 0.05 * 7.5, 1e-12);
  EXPECT_NEAR(y, 2.0 + 0.05 * 3.5, 1e-12);
  EXPECT_FALSE(g.WorldToCell(-1.01, 2.1).has_value());
  EXPECT_FALSE(g.WorldToCell(-1.0 + 0.05 * 40, 2.1).has_value());  // right edge is outside
  EXPECT_FALSE(g.WorldToCell(std::nan(""), 2.1).has_value());
}

TEST(OccupancyGrid, BlockedCells) {
  OccupancyGrid g(4, 3, 1.0, 0.0, 0.0);
  EXPECT_FALSE(g.IsBlocked({1, 1}));
  g.set({1, 1}, Cell::kOccupied);
  g.set({2, 1}, Cell::kUnknown);
  EXPECT_TRUE(g.IsBlocked({1, 1}));
  EXPECT_TRUE(g.IsBlocked({2, 1}));
  EXPECT_TRUE(g.IsBlocked({4, 0}));  // outside
  EXPECT_TRUE(g.IsBlocked({0, -1}));
}

TEST(OccupancyGrid, InvalidConstructionNamesTheValue) {
  EXPECT_THROW(OccupancyGrid(0, 3, 1.0, 0, 0), std::invalid_argument);
  try {
    OccupancyGrid(3, 3, -0.5, 0, 0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace strnav::planning
