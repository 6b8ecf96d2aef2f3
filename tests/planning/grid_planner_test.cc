#include <cmath>
#include <queue>
#include <random>

#include <gtest/gtest.h>

#include "data_dir.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/map_io.h"

namespace strnav::planning {
namespace {

constexpr double kSqrt2 = 1.4142135623730951;

PlannerOptions Baseline() { return {}; }
PlannerOptions Improved() {
  PlannerOptions o;
  o.kind = PlannerKind::kImproved;
  return o;
}

// Every consecutive pair of vertices must see each other on the grid.
void ExpectCollisionFree(const GridPlanner& p, const PlanResult& r) {
  for (size_t k = 1; k < r.cells.size(); ++k) {
    EXPECT_TRUE(p.LineOfSight(r.cells[k - 1], r.cells[k])) << "segment " << k;
  }
}

TEST(GridPlanner, StraightAndDiagonalLengths) {
  OccupancyGrid g(20, 20, 0.5, 0, 0);
  GridPlanner p(g);
  PlanResult r = p.Plan({1, 1}, {11, 1}, Baseline());
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_NEAR(r.length_m, 5.0, 1e-12);
  EXPECT_EQ(r.cells.size(), 11u);
  r = p.Plan({1, 1}, {8, 8}, Baseline());
  EXPECT_NEAR(r.length_m, 7 * kSqrt2 * 0.5, 1e-12);
  r = p.Plan({1, 1}, {4, 9}, Baseline());  // octile: 3 diagonal + 5 straight
  EXPECT_NEAR(r.length_m, (3 * kSqrt2 + 5) * 0.5, 1e-12);
  r = p.Plan({3, 3}, {3, 3}, Baseline());
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_EQ(r.length_m, 0.0);
}

TEST(GridPlanner, AroundAWallWithoutCuttingCorners) {
  // A vertical wall at col 5, rows 0..8, on a 10 x 10 grid: from (2, 2) to (8, 2)
  // the path goes over the top at row 9. Without corner cutting the diagonal steps
  // next to the wall's end are forbidden.
  OccupancyGrid g(10, 10, 1.0, 0, 0);
  for (int r = 0; r <= 8; ++r) g.set({5, r}, Cell::kOccupied);
  GridPlanner p(g);
  const PlanResult r = p.Plan({2, 2}, {8, 2}, Baseline());
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  // The diagonal (4, 8) -> (5, 9) would cut the wall's corner, so the path climbs to
  // (4, 9): 2 diagonals + 5 straight, then (4, 9) -> (6, 9), then the mirror image.
  EXPECT_NEAR(r.length_m, 2 * (2 * kSqrt2 + 5) + 2, 1e-9);
  for (const CellIndex& c : r.cells) EXPECT_FALSE(g.IsBlocked(c));
  PlannerOptions cut = Baseline();
  cut.allow_corner_cutting = true;
  const PlanResult rc = p.Plan({2, 2}, {8, 2}, cut);
  // With corner cutting: (2,2) -> (4,8) -> (5,9) -> (6,8) -> (8,2).
  EXPECT_NEAR(rc.length_m, 2 * (2 * kSqrt2 + 4) + 2 * kSqrt2, 1e-9);
}

TEST(GridPlanner, FailuresAreReported) {
  OccupancyGrid g(10, 10, 1.0, 0, 0);
  for (int r = 0; r < 10; ++r) g.set({5, r}, Cell::kOccupied);
  g.set({1, 1}, Cell::kOccupied);
  GridPlanner p(g);
  EXPECT_EQ(p.Plan({2, 2}, {8, 2}, Baseline()).status, PlanStatus::kNoPath);
  EXPECT_EQ(p.Plan({1, 1}, {3, 3}, Baseline()).status, PlanStatus::kStartInCollision);
  EXPECT_EQ(p.Plan({3, 3}, {5, 5}, Baseline()).status, PlanStatus::kGoalInCollision);
  EXPECT_EQ(p.Plan({-1, 3}, {3, 3}, Baseline()).status, PlanStatus::kStartOutsideMap);
  EXPECT_EQ(p.Plan({3, 3}, {3, 10}, Baseline()).status, PlanStatus::kGoalOutsideMap);
  EXPECT_EQ(p.PlanWorld({-0.5, 3}, {3, 3}, Baseline()).status, PlanStatus::kStartOutsideMap);
  const PlanResult r = p.Plan({1, 1}, {3, 3}, Baseline());
  EXPECT_NE(r.message.find("(1, 1)"), std::string::npos) << r.message;
  PlannerOptions limited = Baseline();
  limited.max_expansions = 3;
  EXPECT_EQ(p.Plan({2, 2}, {2, 9}, limited).status, PlanStatus::kLimit);
}

// A plain Dijkstra (std::priority_queue, no heuristic) as the reference for the
// planner's search core: on seeded random grids (25 % blocked), the baseline with
// either heuristic and either corner convention finds the optimal length, also when
// one planner answers many queries in a row (its buffers are reused).
double ReferenceLength(const OccupancyGrid& g, CellIndex s, CellIndex t, bool cut) {
  const int w = g.width(), h = g.height();
  std::vector<double> dist(static_cast<size_t>(w) * h, 1e18);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  dist[s.row * w + s.col] = 0.0;
  open.push({0.0, s.row * w + s.col});
  while (!open.empty()) {
    const auto [d, k] = open.top();
    open.pop();
    if (d > dist[k]) continue;
    const int c = k % w, r = k / w;
    if (c == t.col && r == t.row) return d;
    for (int dc = -1; dc <= 1; ++dc) {
      for (int dr = -1; dr <= 1; ++dr) {
        if ((dc == 0 && dr == 0) || g.IsBlocked({c + dc, r + dr})) continue;
        if (dc != 0 && dr != 0 && !cut && (g.IsBlocked({c + dc, r}) || g.IsBlocked({c, r + dr}))) {
          continue;
        }
        const double nd = d + ((dc != 0 && dr != 0) ? kSqrt2 : 1.0);
        const int nk = (r + dr) * w + c + dc;
        if (nd < dist[nk]) {
          dist[nk] = nd;
          open.push({nd, nk});
        }
      }
    }
  }
  return -1.0;
}

TEST(GridPlanner, MatchesDijkstraOnRandomGrids) {
  std::mt19937 rng(7);
  int solved = 0, unreachable = 0;
  for (int map = 0; map < 4; ++map) {
    OccupancyGrid g(60, 45, 1.0, 0, 0);
    std::bernoulli_distribution blocked(0.25);
    for (int r = 0; r < g.height(); ++r) {
      for (int c = 0; c < g.width(); ++c) {
        if (blocked(rng)) g.set({c, r}, Cell::kOccupied);
      }
    }
    GridPlanner p(g);
    std::uniform_int_distribution<int> uc(0, g.width() - 1), ur(0, g.height() - 1);
    for (int q = 0; q < 40; ++q) {
      const CellIndex s{uc(rng), ur(rng)}, t{uc(rng), ur(rng)};
      if (g.IsBlocked(s) || g.IsBlocked(t)) continue;
      for (const bool cut : {false, true}) {
        for (const Heuristic hk : {Heuristic::kOctile, Heuristic::kEuclidean}) {
          PlannerOptions o;
          o.allow_corner_cutting = cut;
          o.heuristic = hk;
          const PlanResult r = p.Plan(s, t, o);
          const double ref = ReferenceLength(g, s, t, cut);
          if (ref < 0) {
            EXPECT_EQ(r.status, PlanStatus::kNoPath);
            ++unreachable;
            continue;
          }
          ASSERT_EQ(r.status, PlanStatus::kSolved) << r.message;
          EXPECT_NEAR(r.length_m, ref, 1e-9) << "map " << map << " query " << q;
          if (!cut) ExpectCollisionFree(p, r);  // a cut corner is not a line of sight
          ++solved;
        }
      }
    }
  }
  EXPECT_GT(solved, 300);
  EXPECT_GT(unreachable, 0);  // 25 % blocked leaves some cells cut off
}

TEST(GridPlanner, LineOfSight) {
  OccupancyGrid g(10, 10, 1.0, 0, 0);
  g.set({5, 5}, Cell::kOccupied);
  GridPlanner p(g);
  EXPECT_TRUE(p.LineOfSight({0, 0}, {9, 0}));
  EXPECT_FALSE(p.LineOfSight({0, 5}, {9, 5}));
  EXPECT_FALSE(p.LineOfSight({0, 0}, {9, 9}));  // through the centre of (5, 5)
  // A parallel diagonal crosses the corner between (4, 5) and (5, 6), beside (5, 5):
  // refused, like a diagonal move past a blocked cell.
  EXPECT_FALSE(p.LineOfSight({0, 1}, {8, 9}));
  EXPECT_TRUE(p.LineOfSight({0, 2}, {7, 9}));  // one diagonal further: clear
  EXPECT_FALSE(p.LineOfSight({4, 4}, {6, 6}));
  EXPECT_FALSE(p.LineOfSight({4, 6}, {6, 4}));  // exact corner crossings of (5, 5)
  // A segment grazing the corner of the obstacle between (4,4)-(5,5) cells.
  EXPECT_FALSE(p.LineOfSight({4, 5}, {5, 4}));
  EXPECT_TRUE(p.LineOfSight({3, 3}, {3, 3}));
}

// An 8 x 6 m room at 0.1 m with `count` pillars of w x h cells placed from `seed`; the
// corner cells (2, 2) and (77, 57) are free.
OccupancyGrid PillarRoom(unsigned seed, int count, int w, int h) {
  OccupancyGrid g(80, 60, 0.1, 0, 0);
  std::mt19937 rng(seed);
  for (int k = 0; k < count; ++k) {
    const int c = 5 + rng() % 70, r = 5 + rng() % 50;
    for (int dc = 0; dc < w; ++dc)
      for (int dr = 0; dr < h; ++dr) g.set({c + dc, r + dr}, Cell::kOccupied);
  }
  g.set({2, 2}, Cell::kFree);
  g.set({77, 57}, Cell::kFree);
  return g;
}

TEST(GridPlanner, ImprovedIsShorterWithFewTurns) {
  // A room with pillars: the improved planner's path must be collision-free, no
  // longer, and have far fewer inflection points than the baseline's.
  const OccupancyGrid g = PillarRoom(4, 25, 4, 4);
  GridPlanner p(g);
  const PlanResult b = p.Plan({2, 2}, {77, 57}, Baseline());
  const PlanResult i = p.Plan({2, 2}, {77, 57}, Improved());
  ASSERT_EQ(b.status, PlanStatus::kSolved);
  ASSERT_EQ(i.status, PlanStatus::kSolved);
  ExpectCollisionFree(p, i);
  const PathMetrics mb = ComputePathMetrics(b.points_m), mi = ComputePathMetrics(i.points_m);
  // The turning cost and the early exit trade a little length for far fewer turns.
  EXPECT_LE(mi.length_m, 1.03 * mb.length_m);
  EXPECT_LE(mi.inflection_points * 3, mb.inflection_points) << mi.inflection_points;
  EXPECT_LT(mi.turning_angle_deg, mb.turning_angle_deg);
  EXPECT_EQ(i.cells.front(), (CellIndex{2, 2}));
  EXPECT_EQ(i.cells.back(), (CellIndex{77, 57}));
}

// The default heuristic (auto) is the octile one for the improved planner and the
// paper's Euclidean one (Eq. 3) for the baseline and jps: the same searches as when
// each is asked for by name.
TEST(GridPlanner, AutoHeuristicIsOctileForImprovedAndEuclideanOtherwise) {
  const OccupancyGrid g = PillarRoom(7, 30, 3, 6);
  GridPlanner p(g);
  for (const PlannerKind kind :
       {PlannerKind::kBaseline, PlannerKind::kImproved, PlannerKind::kJps}) {
    PlannerOptions o;
    o.kind = kind;
    ASSERT_EQ(o.heuristic, Heuristic::kAuto);
    const PlanResult automatic = p.Plan({2, 2}, {77, 57}, o);
    o.heuristic = kind == PlannerKind::kImproved ? Heuristic::kOctile : Heuristic::kEuclidean;
    const PlanResult named = p.Plan({2, 2}, {77, 57}, o);
    o.heuristic = kind == PlannerKind::kImproved ? Heuristic::kEuclidean : Heuristic::kOctile;
    const PlanResult other = p.Plan({2, 2}, {77, 57}, o);
    ASSERT_EQ(automatic.status, PlanStatus::kSolved);
    EXPECT_EQ(automatic.summary.expansions, named.summary.expansions);
    EXPECT_EQ(automatic.cells, named.cells);
    EXPECT_NE(automatic.summary.expansions, other.summary.expansions);  // the test can tell
  }
}

TEST(GridPlanner, LineOfSightExitEndsEarly) {
  OccupancyGrid g(100, 100, 0.1, 0, 0);
  GridPlanner p(g);
  const PlanResult r = p.Plan({5, 5}, {90, 60}, Improved());
  ASSERT_EQ(r.status, PlanStatus::kSolved);
  EXPECT_TRUE(r.summary.early_exit);
  EXPECT_EQ(r.summary.expansions, 1);
  ASSERT_EQ(r.cells.size(), 2u);  // one straight segment
  EXPECT_NEAR(r.length_m, std::hypot(8.5, 5.5), 1e-9);
}

TEST(PathMetrics, KnownValues) {
  const std::vector<Eigen::Vector2d> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const PathMetrics m = ComputePathMetrics(square);
  EXPECT_NEAR(m.length_m, 3.0, 1e-12);
  EXPECT_NEAR(m.turning_angle_deg, 180.0, 1e-9);
  EXPECT_EQ(m.inflection_points, 2);
  const PathMetrics line = ComputePathMetrics({{0, 0}, {1, 1}, {2, 2}});
  EXPECT_EQ(line.inflection_points, 0);
}

TEST(Inflation, RadiusInCellsAndDisk) {
  EXPECT_EQ(InflationCells(0.45, 0.05), 9);  // Eq. (1): ceil(0.45 / 0.05)
  EXPECT_EQ(InflationCells(0.46, 0.05), 10);
  EXPECT_EQ(InflationCells(0.0, 0.05), 0);
  EXPECT_THROW(InflationCells(-1.0, 0.05), std::invalid_argument);
  OccupancyGrid g(21, 21, 0.1, 0, 0);
  g.set({10, 10}, Cell::kOccupied);
  g.set({0, 20}, Cell::kUnknown);
  const OccupancyGrid in = Inflate(g, 0.3);  // 3 cells
  int blocked = 0;
  for (int r = 0; r < 21; ++r) {
    for (int c = 0; c < 21; ++c) {
      const double d = std::hypot(c - 10, r - 10);
      if (c == 0 && r == 20) continue;
      EXPECT_EQ(in.at({c, r}) == Cell::kOccupied, d <= 3.0 + 1e-9) << c << "," << r;
      blocked += in.at({c, r}) == Cell::kOccupied;
    }
  }
  EXPECT_EQ(blocked, 29);  // lattice points in a disk of radius 3
  EXPECT_EQ(in.at({0, 20}), Cell::kUnknown);
  const auto field = DistanceField(g);
  EXPECT_NEAR(field[10 * 21 + 13], 0.3, 1e-5);
  EXPECT_NEAR(field[13 * 21 + 14], 0.5, 1e-5);  // (4, 3) cells away
}

// MovingAI: the baseline with the MovingAI convention reproduces the optimal lengths
// of a sample of every shared scenario file (every 7th scenario), Jump Point Search
// those of every scenario.
class MovingAiOptimal : public ::testing::TestWithParam<std::string> {};

TEST_P(MovingAiOptimal, MatchesTheOptimalLengths) {
  STRNAV_REQUIRE_DATA(map, "movingai/" + GetParam() + ".map");
  STRNAV_REQUIRE_DATA(scen, "movingai/" + GetParam() + ".map.scen");
  const OccupancyGrid g = LoadMovingAiMap(map);
  GridPlanner p(g);
  const auto scenarios = LoadMovingAiScenarios(scen);
  ASSERT_GT(scenarios.size(), 100u);
  for (const auto& [kind, every] : {std::pair{PlannerKind::kBaseline, 7}, {PlannerKind::kJps, 1}}) {
    PlannerOptions o;
    o.kind = kind;
    o.heuristic = Heuristic::kOctile;
    int checked = 0, wrong = 0;
    for (size_t k = 0; k < scenarios.size(); k += every) {
      const auto& s = scenarios[k];
      const PlanResult r = p.Plan({s.start_x, s.start_y}, {s.goal_x, s.goal_y}, o);
      ASSERT_EQ(r.status, PlanStatus::kSolved) << "scenario " << k << ": " << r.message;
      if (std::abs(r.length_m - s.optimal_length) > 1e-4) {
        ++wrong;
        ADD_FAILURE() << (kind == PlannerKind::kJps ? "jps" : "baseline") << " scenario " << k
                      << ": " << r.length_m << " instead of " << s.optimal_length;
      }
      ++checked;
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_GE(checked, static_cast<int>(scenarios.size()) / every);
  }
}

INSTANTIATE_TEST_SUITE_P(Maps, MovingAiOptimal,
                         ::testing::Values("arena", "den312d", "8room_000", "Berlin_0_256",
                                           "Berlin_0_512", "random512-10-0"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace strnav::planning
