// A* on an 8-connected occupancy grid: the paper's baseline and improved planners
// (STR Robot, Sec. III-B) sharing one search core, and Jump Point Search for the
// uniform-cost case.
//
// - baseline: F = G + H (Eq. 2) with the Euclidean heuristic (Eq. 3) and step cost
//   the distance between cell centres (Eq. 4).
// - improved: the turning cost C added to G whenever the direction of motion changes
//   (Eq. 5); the early exit when the expanded node sees the goal without collision
//   (a line-of-sight check on the grid); then removal of collinear nodes (Eq. 6) and
//   of redundant inflection points (a node is dropped when its neighbours see each
//   other). As in the paper the search state is the cell alone (the direction of
//   arrival is that of the best parent found so far), so C shapes the search rather
//   than being minimized exactly.
// - jps: Jump Point Search (D. Harabor, A. Grastien, "Online Graph Pruning for
//   Pathfinding on Grid Maps", AAAI 2011), in the variant without corner cutting, with
//   ideas of Harabor & Grastien, "Improving Jump Point Search", ICAPS 2014: straight
//   jumps scan the grid as bits, 64 cells a step (block-based jumps; the bit lines, 6
//   bits a cell, are built by PrepareJps or the first jps query in O(cells)), and a
//   diagonal jump makes no intermediate nodes (it hands the jump points its straight
//   jumps find to the open list directly and goes on). The same optimal lengths as the
//   baseline with far fewer expansions; it needs no corner cutting (the option is
//   refused) and ignores the improved planner's
//   options. The path is returned as its turning cells.
//
// The planner works on the grid as given: inflate it first (inflation.h). Unknown
// and occupied cells are blocked. Diagonal moves past a blocked orthogonal neighbour
// are forbidden by default (the MovingAI convention, no corner cutting).
//
// Cost: the planner keeps its buffers between queries and allocates nothing per
// expanded node. The cell state (G, direction of arrival, a generation stamp in
// place of clearing; an expanded bit per cell, cleared per query) lives in flat
// arrays over a padded grid whose blocked border removes the bounds checks; the allowed moves of
// every cell (free target, no corner cut) are precomputed as 8-bit masks. The open list is a radix
// heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990, "Faster algorithms for the shortest path problem", J.
// ACM 37(2)) on fixed-point f = G + H keys: A* with a consistent heuristic pops keys in
// non-decreasing order, which is all a radix heap needs; among equal keys the last pushed pops
// first (ties go deep, toward larger G). Keys are f rounded to 2^-16 cells, so the returned length
// is within 2^-16 cells of the optimum (far below the B2 tolerance of 1e-4). Not thread-safe; one
// planner per thread.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/common/params.h"
#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {

enum class PlannerKind { kBaseline, kImproved, kJps };
enum class Heuristic { kEuclidean, kOctile, kAuto };

struct PlannerOptions {
  PlannerKind kind = PlannerKind::kBaseline;
  /// Euclidean (the paper's Eq. 3) or octile distance; both are admissible, octile
  /// expands fewer nodes on 8-connected grids. Auto: octile for the improved planner,
  /// Euclidean (as in the paper) for the baseline and jps.
  Heuristic heuristic = Heuristic::kAuto;
  bool allow_corner_cutting = false;
  /// improved: the turning cost C of Eq. 5, in metres of path.
  double turning_cost_m = 0.5;
  /// improved: stop as soon as the expanded node sees the goal.
  bool line_of_sight_exit = true;
  /// improved: remove collinear nodes and redundant inflection points.
  bool simplify = true;
  /// Stop with PlanStatus::kLimit after this many expansions (0: no limit).
  long max_expansions = 0;
  /// Stop with PlanStatus::kLimit after this much wall time (0: no limit).
  double time_limit_s = 0.0;
};
/// Its keys, units and ranges (`strnav config describe planner`).
const params::Schema<PlannerOptions>& PlannerOptionsSchema();

enum class PlanStatus {
  kSolved,
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartInCollision,
  kGoalInCollision,
  kNoPath,
  kLimit,
};
const char* ToString(PlanStatus status);

struct PlanSummary {
  long expansions = 0;
  int line_of_sight_checks = 0;
  bool early_exit = false;  ///< improved: ended by the line-of-sight exit
  double search_time_s = 0.0;
  double simplify_time_s = 0.0;
  double total_time_s = 0.0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  /// The path's vertices, start to goal: every cell for the baseline, the remaining
  /// nodes after simplification for the improved planner, the cells where the
  /// direction changes for jps (consecutive ones joined by a straight or diagonal run
  /// of free cells).
  std::vector<CellIndex> cells;
  /// The same vertices in world coordinates (cell centres), metres.
  std::vector<Eigen::Vector2d> points_m;
  double length_m = 0.0;
  PlanSummary summary;
  std::string message;  ///< why it failed, naming the cell / limit
};

/// The path metrics of B1: length, the sum of |heading change| over the vertices,
/// and the number of vertices where the direction changes (by more than 1e-6 rad).
struct PathMetrics {
  double length_m = 0.0;
  double turning_angle_deg = 0.0;
  int inflection_points = 0;
  /// Sign changes of the turn direction (turns below 1e-4 rad ignored): the
  /// inflection points of a smooth curve, whose every sample turns a little.
  int curvature_sign_changes = 0;
};
PathMetrics ComputePathMetrics(const std::vector<Eigen::Vector2d>& points_m);

class GridPlanner {
 public:
  /// Keeps a reference to `grid`, which must outlive the planner and not change
  /// (create a new planner for a new grid).
  explicit GridPlanner(const OccupancyGrid& grid);

  PlanResult Plan(const CellIndex& start, const CellIndex& goal, const PlannerOptions& options);
  /// World coordinates (metres); outside the grid gives kStartOutsideMap/kGoalOutsideMap.
  PlanResult PlanWorld(const Eigen::Vector2d& start_m, const Eigen::Vector2d& goal_m,
                       const PlannerOptions& options);

  /// Builds what Jump Point Search reads (the free cells and where straight jumps stop,
  /// as bit rows and bit columns, 6 bits per cell) unless built; the first jps query
  /// calls it. Returns the seconds it took.
  double PrepareJps();

  /// True when the segment between the centres of a and b crosses no blocked cell
  /// (every cell the segment touches, both sides of an exact corner crossing).
  bool LineOfSight(const CellIndex& a, const CellIndex& b) const;

  const OccupancyGrid& grid() const { return grid_; }

 private:
  int Index(const CellIndex& c) const { return (c.row + 1) * stride_ + (c.col + 1); }
  CellIndex Cell(int index) const { return {index % stride_ - 1, index / stride_ - 1}; }
  bool Blocked(int index) const { return blocked_[index] != 0; }
  void Simplify(std::vector<CellIndex>* cells) const;
  // The stamp of a new query (CellState::stamp == it: seen in this query).
  uint32_t NextGeneration();
  template <bool kImproved, Heuristic kHeuristic>
  int Search(int start, int goal, const CellIndex& goal_cell, const PlannerOptions& options,
             PlanSummary* summary, bool* limit);
  // Jump Point Search (jump_point_search.cc): the goal's index when reached (st_
  // then links the jump points back to the start), else -1.
  template <Heuristic kHeuristic>
  int SearchJps(int start, int goal, const CellIndex& goal_cell, const PlannerOptions& options,
                PlanSummary* summary, bool* limit);
  // The path's turning cells from the jump points linked by CellState::link.
  void JpsPath(int start, int goal, std::vector<CellIndex>* cells) const;

  /// A monotone priority queue on 64-bit keys (see the header comment): push keys
  /// >= the last popped key (smaller ones are raised to it), pop the smallest.
  class RadixHeap {
   public:
    struct Item {
      uint64_t key;
      int32_t index;
    };
    void Clear();
    bool Empty() const { return size_ == 0; }
    void Push(uint64_t key, int32_t index);
    Item Pop();  ///< not empty

   private:
    static int Bucket(uint64_t key, uint64_t last) {
      return key == last ? 0 : 64 - __builtin_clzll(key ^ last);
    }
    std::vector<Item> buckets_[65];
    uint64_t last_ = 0;
    size_t size_ = 0;
  };

  const OccupancyGrid& grid_;
  int stride_;                    // width + 2 (a blocked border of one cell)
  std::vector<uint8_t> blocked_;  // padded
  // Bit d set: the move in direction d (0-7, see grid_planner.cc) leaves the cell for
  // a free cell; without / with corner cutting.
  std::vector<uint8_t> moves_, moves_cutting_;
  // Search state of a cell of the padded grid: 16 bytes.
  struct CellState {
    double g;
    uint32_t stamp;  // == generation_: g and dir valid (seen in this query)
    // A*: the direction of arrival (0-7, 8 = none), the parent one step back; jps: the
    // jump point the node was reached from (-1: none).
    int32_t link;
  };
  std::vector<CellState> st_;
  uint32_t generation_ = 0;
  std::vector<uint64_t> closed_;  // a bit per cell: expanded in this query
  RadixHeap heap_;
  // jps, built by PrepareJps. row_bits_[0]: bit c of padded row r's row_words_ words is
  // set where cell (c, r) of the padded grid is free; [1] and [2]: where a jump along
  // the row stops going toward +x and toward -x (a blocked cell, or a forced neighbour).
  // col_bits_ the same by columns (bit r of column c's col_words_ words), toward +y and
  // -y. The search state is st_.
  std::vector<uint64_t> row_bits_[3], col_bits_[3];
  int row_words_ = 0, col_words_ = 0;
};

/// An any-angle path from `start` to `goal` on the planner's grid and movement rules
/// (Lazy Theta*, any_angle.cc): straight lines between its vertices that
/// GridPlanner::LineOfSight clears, close to the shortest path in its homotopy class.
/// B1 uses its turning as the geometric floor of a route's turning. O(cells) memory per
/// call; the failure statuses are Plan's.
PlanResult AnyAnglePath(const GridPlanner& planner, const CellIndex& start, const CellIndex& goal);

}  // namespace strnav::planning
