// Jump Point Search (PlannerKind::kJps) against the baseline A* and known answers: the
// same optimal lengths, paths that keep GridPlanner's movement rules once the jump
// points are expanded into cells, and the failure statuses.
#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "data_dir.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/map_io.h"

namespace strnav::planning {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

PlannerOptions Jps(Heuristic h = Heuristic::kOctile) {
  PlannerOptions o;
  o.kind = PlannerKind::kJps;
  o.heuristic = h;
  return o;
}

PlannerOptions Baseline(Heuristic h = Heuristic::kOctile) {
  PlannerOptions o;
  o.heuristic = h;
  return o;
}

// Expands the vertices into cells and checks every step: consecutive vertices on one
// of the 8 directions, every cell free, no diagonal step past a blocked side cell.
// Returns the expanded path's length in cells (-1 after a failure).
double ExpandAndCheck(const OccupancyGrid& g, const PlanResult& r, const CellIndex& start,
                      const CellIndex& goal) {
  if (r.cells.empty()) {
    ADD_FAILURE() << "no vertices";
    return -1.0;
  }
  EXPECT_EQ(r.cells.front(), start);
  EXPECT_EQ(r.cells.back(), goal);
  EXPECT_EQ(r.points_m.size(), r.cells.size());
  EXPECT_FALSE(g.IsBlocked(r.cells.front()));
  double length = 0.0;
  for (size_t k = 1; k < r.cells.size(); ++k) {
    const CellIndex a = r.cells[k - 1], b = r.cells[k];
    const int dc = b.col - a.col, dr = b.row - a.row;
    if (dc == 0 && dr == 0) {
      ADD_FAILURE() << "vertex " << k << " repeats the one before";
      return -1.0;
    }
    if (dc != 0 && dr != 0 && std::abs(dc) != std::abs(dr)) {
      ADD_FAILURE() << "vertices " << k - 1 << " and " << k << " are not on one of 8 directions";
      return -1.0;
    }
    const int sc = (dc > 0) - (dc < 0), sr = (dr > 0) - (dr < 0);
    for (CellIndex c = a; !(c == b);) {
      if (sc != 0 && sr != 0 &&
          (g.IsBlocked({c.col + sc, c.row}) || g.IsBlocked({c.col, c.row + sr}))) {
        ADD_FAILURE() << "diagonal step from (" << c.col << ", " << c.row << ") cuts a corner";
        return -1.0;
      }
      c = {c.col + sc, c.row + sr};
      if (g.IsBlocked(c)) {
        ADD_FAILURE() << "cell (" << c.col << ", " << c.row << ") is blocked";
        return -1.0;
      }
      length += (sc != 0 && sr != 0) ? kSqrt2 : 1.0;
    }
  }
  return length;
}

OccupancyGrid RandomGrid(int width, int height, double density, std::mt19937* rng) {
  OccupancyGrid g(width, height, 1.0, 0, 0);
  std::bernoulli_distribution blocked(density);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      if (blocked(*rng)) g.set({c, r}, Cell::kOccupied);
    }
  }
  return g;
}

TEST(JumpPointSearch, KnownLengthsOnAnOpenGrid) {
  OccupancyGrid g(20, 20, 0.5, 0, 0);
  GridPlanner p(g);
  PlanResult r = p.Plan({1, 1}, {11, 1}, Jps());
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  EXPECT_NEAR(r.length_m, 5.0, 1e-12);
  EXPECT_EQ(r.cells.size(), 2u);  // one straight run
  r = p.Plan({1, 1}, {8, 8}, Jps());
  EXPECT_NEAR(r.length_m, 7 * kSqrt2 * 0.5, 1e-12);
  EXPECT_EQ(r.cells.size(), 2u);
  r = p.Plan({1, 1}, {4, 9}, Jps());  // 3 diagonal steps, then 5 straight ones
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_NEAR(r.length_m, (3 * kSqrt2 + 5) * 0.5, 1e-12);
  ASSERT_EQ(r.cells.size(), 3u);
  EXPECT_EQ(r.cells[1], (CellIndex{4, 4}));
  EXPECT_NEAR(ExpandAndCheck(g, r, {1, 1}, {4, 9}) * 0.5, r.length_m, 1e-12);
  for (const Heuristic h : {Heuristic::kOctile, Heuristic::kEuclidean}) {
    r = p.Plan({18, 17}, {0, 2}, Jps(h));  // 15 diagonal + 3 straight, toward -x and -y
    EXPECT_NEAR(r.length_m, (15 * kSqrt2 + 3) * 0.5, 1e-12);
  }
}

TEST(JumpPointSearch, AroundAWallWithoutCuttingCorners) {
  // The baseline's wall test (grid_planner_test.cc): a wall at col 5, rows 0..8; the
  // path climbs to row 9 without cutting the wall's end.
  OccupancyGrid g(10, 10, 1.0, 0, 0);
  for (int r = 0; r <= 8; ++r) g.set({5, r}, Cell::kOccupied);
  GridPlanner p(g);
  const PlanResult r = p.Plan({2, 2}, {8, 2}, Jps());
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  EXPECT_NEAR(r.length_m, 2 * (2 * kSqrt2 + 5) + 2, 1e-9);
  EXPECT_NEAR(ExpandAndCheck(g, r, {2, 2}, {8, 2}), r.length_m, 1e-9);
  // (2, 2) -> (4, 4) diagonally, up to (4, 9), across to (6, 9), diagonally to (8, 7)
  // (diagonal steps first on each edge), down to (8, 2).
  const std::vector<CellIndex> want = {{2, 2}, {4, 4}, {4, 9}, {6, 9}, {8, 7}, {8, 2}};
  EXPECT_EQ(r.cells, want);
}

TEST(JumpPointSearch, ASerpentineCorridor) {
  // Walls at cols 2, 5, 8, 11 with a gap of one cell alternately at the top and the
  // bottom: the only path runs up and down the two-wide lanes.
  OccupancyGrid g(14, 9, 1.0, 0, 0);
  for (int w = 0; w < 4; ++w) {
    const int col = 2 + 3 * w, gap = w % 2 == 0 ? 8 : 0;
    for (int r = 0; r < 9; ++r) {
      if (r != gap) g.set({col, r}, Cell::kOccupied);
    }
  }
  GridPlanner p(g);
  const PlanResult jps = p.Plan({0, 0}, {13, 0}, Jps());
  const PlanResult astar = p.Plan({0, 0}, {13, 0}, Baseline());
  ASSERT_EQ(jps.status, PlanStatus::kSolved) << jps.message;
  ASSERT_EQ(astar.status, PlanStatus::kSolved);
  EXPECT_NEAR(jps.length_m, astar.length_m, 1e-9);
  EXPECT_NEAR(ExpandAndCheck(g, jps, {0, 0}, {13, 0}), jps.length_m, 1e-9);
  // Each gap is entered and left straight (a diagonal step into it would cut the
  // wall): up or down each lane from a gap's far side to the cell before the next gap,
  // 7 + sqrt(2) four times, the gaps' crossings 2 each, and the last step.
  EXPECT_NEAR(jps.length_m, 37 + 4 * kSqrt2, 1e-9);
  EXPECT_LT(jps.summary.expansions, astar.summary.expansions);
}

TEST(JumpPointSearch, StartEqualsGoalAndFailures) {
  OccupancyGrid g(10, 10, 1.0, 0, 0);
  for (int r = 0; r < 10; ++r) g.set({5, r}, Cell::kOccupied);
  g.set({1, 1}, Cell::kOccupied);
  GridPlanner p(g);
  PlanResult r = p.Plan({3, 3}, {3, 3}, Jps());
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_EQ(r.length_m, 0.0);
  EXPECT_EQ(r.cells, (std::vector<CellIndex>{{3, 3}}));
  r = p.Plan({2, 2}, {8, 2}, Jps());
  EXPECT_EQ(r.status, PlanStatus::kNoPath);
  EXPECT_TRUE(r.cells.empty());
  EXPECT_NE(r.message.find("(8, 2)"), std::string::npos) << r.message;
  EXPECT_EQ(p.Plan({1, 1}, {3, 3}, Jps()).status, PlanStatus::kStartInCollision);
  EXPECT_EQ(p.Plan({3, 3}, {5, 5}, Jps()).status, PlanStatus::kGoalInCollision);
  EXPECT_EQ(p.Plan({-1, 3}, {3, 3}, Jps()).status, PlanStatus::kStartOutsideMap);
  EXPECT_EQ(p.Plan({3, 3}, {3, 10}, Jps()).status, PlanStatus::kGoalOutsideMap);
  // A goal walled in on its own: every side blocked, so no jump ever reaches it.
  OccupancyGrid boxed(12, 12, 1.0, 0, 0);
  for (int dc = -1; dc <= 1; ++dc) {
    for (int dr = -1; dr <= 1; ++dr) {
      if (dc != 0 || dr != 0) boxed.set({6 + dc, 6 + dr}, Cell::kOccupied);
    }
  }
  GridPlanner pb(boxed);
  EXPECT_EQ(pb.Plan({0, 0}, {6, 6}, Jps()).status, PlanStatus::kNoPath);
  EXPECT_EQ(pb.Plan({6, 6}, {0, 11}, Jps()).status, PlanStatus::kNoPath);
  // Limits end the search as for A*.
  PlannerOptions limited = Jps();
  limited.max_expansions = 1;
  EXPECT_EQ(p.Plan({0, 0}, {4, 9}, limited).status, PlanStatus::kLimit);
  // The jump rules assume no corner cutting.
  PlannerOptions cut = Jps();
  cut.allow_corner_cutting = true;
  EXPECT_THROW(p.Plan({0, 0}, {4, 9}, cut), std::invalid_argument);
}

TEST(JumpPointSearch, AlongTheMapBorders) {
  // Widths around the 64-bit words of the bit rows (63, 64, 65, 129) and a one-cell
  // corridor: corner to corner and along the border rows and columns.
  for (const int width : {1, 2, 63, 64, 65, 129}) {
    for (const int height : {1, 3, 64, 70}) {
      OccupancyGrid g(width, height, 1.0, 0, 0);
      GridPlanner p(g);
      const int w = width - 1, h = height - 1;
      const std::vector<std::pair<CellIndex, CellIndex>> queries = {
          {{0, 0}, {w, h}}, {{w, h}, {0, 0}}, {{0, h}, {w, 0}}, {{w, 0}, {0, h}},
          {{0, 0}, {w, 0}}, {{w, h}, {0, h}}, {{0, 0}, {0, h}}, {{w, h}, {w, 0}}};
      for (const auto& [s, t] : queries) {
        const PlanResult r = p.Plan(s, t, Jps());
        ASSERT_EQ(r.status, PlanStatus::kSolved) << width << " x " << height;
        const int dx = std::abs(t.col - s.col), dy = std::abs(t.row - s.row);
        EXPECT_NEAR(r.length_m, std::max(dx, dy) + (kSqrt2 - 1) * std::min(dx, dy), 1e-9)
            << width << " x " << height;
        EXPECT_NEAR(ExpandAndCheck(g, r, s, t), r.length_m, 1e-9);
      }
    }
  }
}

TEST(JumpPointSearch, StraightRunsAcrossManyWords) {
  // Straight jumps scan 64 cells a word. A 40000 x 3 corridor (626 words a row) with a
  // notch far along: the forced neighbour there, the goal on and past it; then the
  // same corridor standing up (3 x 40000), which the jumps scan by columns.
  for (const bool upright : {false, true}) {
    const auto at = [upright](int along, int across) {
      return upright ? CellIndex{across, along} : CellIndex{along, across};
    };
    OccupancyGrid g(upright ? 3 : 40000, upright ? 40000 : 3, 1.0, 0, 0);
    g.set(at(35000, 2), Cell::kOccupied);
    GridPlanner p(g);
    for (const auto& [s, t] :
         std::vector<std::pair<CellIndex, CellIndex>>{{at(0, 1), at(39999, 1)},
                                                      {at(0, 1), at(35001, 2)},
                                                      {at(39999, 2), at(0, 0)},
                                                      {at(0, 0), at(33000, 0)},
                                                      {at(2, 2), at(32770, 2)}}) {
      const PlanResult r = p.Plan(s, t, Jps());
      const PlanResult ref = p.Plan(s, t, Baseline());
      ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
      EXPECT_NEAR(r.length_m, ref.length_m, 1e-9) << upright << " " << t.col << " " << t.row;
      EXPECT_NEAR(ExpandAndCheck(g, r, s, t), r.length_m, 1e-9);
    }
    // Along row 2 the notch blocks the way: the path steps down and back up around it.
    const PlanResult r = p.Plan(at(34000, 2), at(36000, 2), Jps());
    EXPECT_NEAR(r.length_m, 1998 + 2 * kSqrt2, 1e-9) << upright;
  }
}

TEST(JumpPointSearch, MatchesTheBaselineOnRandomGrids) {
  // Several densities, many seeds, sizes across word boundaries; both heuristics. The
  // baseline itself is checked against a plain Dijkstra (grid_planner_test.cc).
  int solved = 0, unreachable = 0;
  long jps_expansions = 0, astar_expansions = 0;
  for (const double density : {0.0, 0.05, 0.15, 0.25, 0.35, 0.45}) {
    for (unsigned seed = 1; seed <= 12; ++seed) {
      std::mt19937 rng(seed * 1000 + static_cast<unsigned>(density * 100));
      std::uniform_int_distribution<int> size(5, 140);
      const OccupancyGrid g = RandomGrid(size(rng), size(rng), density, &rng);
      GridPlanner p(g);
      std::uniform_int_distribution<int> uc(0, g.width() - 1), ur(0, g.height() - 1);
      for (int q = 0; q < 40; ++q) {
        const CellIndex s{uc(rng), ur(rng)}, t{uc(rng), ur(rng)};
        if (g.IsBlocked(s) || g.IsBlocked(t)) continue;
        const Heuristic h = q % 2 == 0 ? Heuristic::kOctile : Heuristic::kEuclidean;
        const PlanResult ref = p.Plan(s, t, Baseline(h));
        const PlanResult r = p.Plan(s, t, Jps(h));
        if (ref.status == PlanStatus::kNoPath) {
          EXPECT_EQ(r.status, PlanStatus::kNoPath) << "density " << density << " seed " << seed;
          ++unreachable;
          continue;
        }
        ASSERT_EQ(ref.status, PlanStatus::kSolved);
        ASSERT_EQ(r.status, PlanStatus::kSolved)
            << "density " << density << " seed " << seed << " query " << q << ": " << r.message;
        EXPECT_NEAR(r.length_m, ref.length_m, 1e-9)
            << "density " << density << " seed " << seed << " query " << q;
        EXPECT_NEAR(ExpandAndCheck(g, r, s, t), r.length_m, 1e-9);
        jps_expansions += r.summary.expansions;
        astar_expansions += ref.summary.expansions;
        ++solved;
      }
    }
  }
  EXPECT_GT(solved, 1500);
  EXPECT_GT(unreachable, 20);  // the dense grids cut cells off
  EXPECT_LT(jps_expansions, astar_expansions / 2);
}

TEST(JumpPointSearch, WorldCoordinatesAndResolution) {
  // A grid of 0.1 m cells whose origin is off zero: the length scales with the
  // resolution, the points are the cells' centres.
  OccupancyGrid g(50, 30, 0.1, -2.0, 1.0);
  for (int r = 0; r < 25; ++r) g.set({20, r}, Cell::kOccupied);
  GridPlanner p(g);
  const PlanResult r = p.PlanWorld({-1.95, 1.05}, {0.45, 1.05}, Jps());  // (0, 0) -> (24, 0)
  const PlanResult ref = p.PlanWorld({-1.95, 1.05}, {0.45, 1.05}, Baseline());
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  EXPECT_NEAR(r.length_m, ref.length_m, 1e-9);
  EXPECT_NEAR(ExpandAndCheck(g, r, {0, 0}, {24, 0}) * 0.1, r.length_m, 1e-9);
  EXPECT_NEAR(r.points_m.front().x(), -1.95, 1e-12);
  EXPECT_NEAR(r.points_m.back().x(), 0.45, 1e-12);
  EXPECT_NEAR(r.points_m.back().y(), 1.05, 1e-12);
}

// The paths on the shipped MovingAI maps (every 10th scenario) keep the movement rules
// once expanded; grid_planner_test.cc checks every scenario's length.
TEST(JumpPointSearch, ValidPathsOnTheMovingAiMaps) {
  int checked = 0;
  for (const char* name :
       {"arena", "den312d", "8room_000", "Berlin_0_256", "Berlin_0_512", "random512-10-0"}) {
    STRNAV_REQUIRE_DATA(map, std::string("movingai/") + name + ".map");
    STRNAV_REQUIRE_DATA(scen, std::string("movingai/") + name + ".map.scen");
    const OccupancyGrid g = LoadMovingAiMap(map);
    GridPlanner p(g);
    const auto scenarios = LoadMovingAiScenarios(scen);
    for (size_t k = 0; k < scenarios.size(); k += 10) {
      const auto& s = scenarios[k];
      const CellIndex start{s.start_x, s.start_y}, goal{s.goal_x, s.goal_y};
      const PlanResult r = p.Plan(start, goal, Jps());
      ASSERT_EQ(r.status, PlanStatus::kSolved) << name << " scenario " << k << ": " << r.message;
      EXPECT_NEAR(ExpandAndCheck(g, r, start, goal), r.length_m, 1e-9) << name << " " << k;
      EXPECT_NEAR(r.length_m, s.optimal_length, 1e-4) << name << " " << k;
      ++checked;
    }
  }
  EXPECT_GT(checked, 700);
}

}  // namespace
}  // namespace strnav::planning

namespace strnav::planning {
namespace {

// Every leg of an any-angle path is clear (LineOfSight), and the path joins the ends.
void ExpectClearLegs(const GridPlanner& p, const PlanResult& r, const CellIndex& s,
                     const CellIndex& t) {
  ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
  ASSERT_GE(r.cells.size(), 1u);
  EXPECT_EQ(r.cells.front(), s);
  EXPECT_EQ(r.cells.back(), t);
  EXPECT_EQ(r.points_m.size(), r.cells.size());
  double length = 0.0;
  for (size_t k = 1; k < r.cells.size(); ++k) {
    EXPECT_TRUE(p.LineOfSight(r.cells[k - 1], r.cells[k])) << "leg " << k;
    length += std::hypot(r.cells[k].col - r.cells[k - 1].col, r.cells[k].row - r.cells[k - 1].row);
  }
  EXPECT_NEAR(r.length_m, length * p.grid().resolution_m(), 1e-9);
}

TEST(AnyAnglePath, StraightInTheOpenAndTautAroundAWall) {
  OccupancyGrid g(30, 20, 0.1, 0, 0);
  GridPlanner p(g);
  // In the open: one straight leg, no turning.
  PlanResult r = AnyAnglePath(p, {1, 2}, {25, 13});
  ExpectClearLegs(p, r, {1, 2}, {25, 13});
  EXPECT_EQ(r.cells.size(), 2u);
  EXPECT_NEAR(r.length_m, 0.1 * std::hypot(24, 11), 1e-9);
  EXPECT_NEAR(ComputePathMetrics(r.points_m).turning_angle_deg, 0.0, 1e-9);
  // A wall at column 15 up to row 14: the path bends at the cells just past the wall's
  // end, and is shorter than the 8-connected optimum.
  for (int row = 0; row <= 14; ++row) g.set({15, row}, Cell::kOccupied);
  GridPlanner q(g);
  r = AnyAnglePath(q, {5, 2}, {25, 2});
  ExpectClearLegs(q, r, {5, 2}, {25, 2});
  ASSERT_GE(r.cells.size(), 3u);
  ASSERT_LE(r.cells.size(), 4u);
  for (size_t k = 1; k + 1 < r.cells.size(); ++k) {
    EXPECT_EQ(r.cells[k].row, 15);
    EXPECT_LE(std::abs(r.cells[k].col - 15), 1);
  }
  const PlanResult astar = q.Plan({5, 2}, {25, 2}, Baseline());
  EXPECT_LT(r.length_m, astar.length_m);
  // The taut string over the wall's top corners (14.5, 14.5) and (15.5, 14.5).
  EXPECT_GE(r.length_m, 0.1 * (2 * std::hypot(9.5, 12.5) + 1) - 1e-9);
  // Unreachable and blocked ends.
  for (int row = 15; row < 20; ++row) g.set({15, row}, Cell::kOccupied);
  GridPlanner walled(g);
  EXPECT_EQ(AnyAnglePath(walled, {5, 2}, {25, 2}).status, PlanStatus::kNoPath);
  EXPECT_EQ(AnyAnglePath(walled, {15, 2}, {25, 2}).status, PlanStatus::kStartInCollision);
  EXPECT_EQ(AnyAnglePath(walled, {5, 2}, {15, 3}).status, PlanStatus::kGoalInCollision);
  EXPECT_EQ(AnyAnglePath(walled, {5, 2}, {30, 3}).status, PlanStatus::kGoalOutsideMap);
}

TEST(AnyAnglePath, ClearAndNoLongerThanTheGridPathOnRandomGrids) {
  int solved = 0;
  for (const double density : {0.05, 0.2, 0.35}) {
    for (unsigned seed = 1; seed <= 6; ++seed) {
      std::mt19937 rng(seed * 77 + static_cast<unsigned>(density * 100));
      const OccupancyGrid g = RandomGrid(60, 45, density, &rng);
      GridPlanner p(g);
      std::uniform_int_distribution<int> uc(0, g.width() - 1), ur(0, g.height() - 1);
      for (int q = 0; q < 15; ++q) {
        const CellIndex s{uc(rng), ur(rng)}, t{uc(rng), ur(rng)};
        if (g.IsBlocked(s) || g.IsBlocked(t)) continue;
        const PlanResult ref = p.Plan(s, t, Baseline());
        const PlanResult r = AnyAnglePath(p, s, t);
        if (ref.status == PlanStatus::kNoPath) {
          EXPECT_EQ(r.status, PlanStatus::kNoPath);
          continue;
        }
        ExpectClearLegs(p, r, s, t);
        EXPECT_LE(r.length_m, ref.length_m + 1e-9) << "density " << density << " seed " << seed;
        EXPECT_GE(r.length_m, std::hypot(s.col - t.col, s.row - t.row) - 1e-9);
        ++solved;
      }
    }
  }
  EXPECT_GT(solved, 150);
}

}  // namespace
}  // namespace strnav::planning
