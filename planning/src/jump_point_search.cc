// Jump Point Search without corner cutting (grid_planner.h cites the papers).
//
// The movement rules are GridPlanner's: 8 directions, straight steps cost 1 and
// diagonal ones sqrt(2), a diagonal step needs its target and both orthogonal cells
// free. Under them a diagonal move has no forced neighbours (both cells beside it are
// free), and a straight move from p to x in direction d has a forced neighbour on side
// s (perpendicular to d) when the cell beside p on that side is blocked and the cell
// beside x is free: the optimal paths through x that turn toward s cannot leave p
// diagonally, so x is a jump point, and its successors are the straight jump toward s
// and the diagonal jump between d and s besides the natural straight jump along d.
// From a diagonal arrival the successors are the two straight jumps along its
// components and the diagonal jump onward; from the start, all eight.
//
// A straight jump stops at the first cell that is the goal or has a forced neighbour
// (a jump point), or ends before a blocked cell (nothing). A diagonal jump steps while
// the diagonal move is allowed and, at every cell, runs the two straight jumps along its
// components. Both are precomputed for every cell without the goal (PrepareJps: the
// steps to a straight jump's jump point or end, and to the first cell of a diagonal
// whose straight jumps find a jump point), and the goal is looked for on the way: on
// a straight jump's stretch, and on a diagonal where it comes level with the goal. A
// diagonal jump goes from one table stop to the next, runs the two straight jumps there
// and hands the jump points they find to the open list with their full cost, as
// successors of the node being expanded (no intermediate node). Every edge of the
// search is a diagonal run followed by a straight run, whose cost is the octile
// distance of its ends, so the path between two jump points is recovered from their
// positions alone.
#include <cstdlib>
#include <stdexcept>

#include "grid_search_common.h"

namespace strnav::planning {
namespace {

using grid_search::Clock;
using grid_search::kDc;
using grid_search::kDr;
using grid_search::kSqrt2;

// A straight run of the table longer than this continues at the cell this far ahead.
constexpr int kOpenRun = 32767;

int Sign(int v) { return (v > 0) - (v < 0); }

// The direction (0-7) of a step (dc, dr), each in -1..1, not both 0.
int Direction(int dc, int dr) {
  static constexpr int kOf[3][3] = {{5, 6, 7}, {4, -1, 0}, {3, 2, 1}};
  return kOf[dr + 1][dc + 1];
}

}  // namespace

inline int GridPlanner::Jump(int j, int col, int row, int d, const CellIndex& goal) const {
  // The steps to the goal when it lies ahead on this line, else 0.
  int to_goal = 0;
  if (d == 0 || d == 4) {
    if (goal.row == row && (goal.col - col) * kDc[d] > 0) to_goal = std::abs(goal.col - col);
  } else if (goal.col == col && (goal.row - row) * kDr[d] > 0) {
    to_goal = std::abs(goal.row - row);
  }
  const int step = kDr[d] * stride_ + kDc[d];
  int steps = 0;
  for (;;) {
    const int n = jump_[8 * static_cast<size_t>(j) + d];
    const int span = n == kOpenRun ? kOpenRun : std::abs(n);
    if (to_goal > steps && to_goal <= steps + span) {
      steps = to_goal;
      break;
    }
    if (n != kOpenRun) {
      if (n <= 0) return -1;
      steps += n;
      break;
    }
    steps += kOpenRun;
    j += kOpenRun * step;
  }
  return d == 0 ? col + steps : d == 4 ? col - steps : d == 2 ? row + steps : row - steps;
}

double GridPlanner::PrepareJps() {
  if (!jump_.empty()) return 0.0;
  const auto t0 = Clock::now();
  const int w = grid_.width(), h = grid_.height();
  // A diagonal run is at most min(w, h) steps: an int16 holds it on any grid that
  // fits in memory (below 2^30 cells). Straight runs longer than kOpenRun are chained.
  if (std::min(w, h) >= kOpenRun) throw std::length_error("jps: grid sides above 32766 cells");
  const size_t cells = st_.size();
  int offset[8];
  for (int d = 0; d < 8; ++d) offset[d] = kDr[d] * stride_ + kDc[d];
  // Visits every cell of the grid so that the cell one step away in direction d
  // comes first.
  const auto each_cell = [&](int d, auto&& visit) {
    for (int a = 0; a < h; ++a) {
      const int r = kDr[d] > 0 ? h - 1 - a : a;
      for (int b = 0; b < w; ++b) visit(Index({kDc[d] > 0 ? w - 1 - b : b, r}));
    }
  };
  jump_.assign(8 * cells, 0);
  for (int d = 0; d < 8; d += 2) {
    each_cell(d, [&](int j) {
      const int x = j + offset[d];
      if (Blocked(j) || Blocked(x)) return;  // 0: no step
      bool forced = false;
      for (const int side : {(d + 2) & 7, (d + 6) & 7}) {
        forced = forced || (Blocked(j + offset[side]) && !Blocked(x + offset[side]));
      }
      const int next = jump_[8 * static_cast<size_t>(x) + d];
      int n = forced ? 1 : next == kOpenRun ? kOpenRun : next > 0 ? next + 1 : next - 1;
      if (std::abs(n) >= kOpenRun) n = kOpenRun;
      jump_[8 * static_cast<size_t>(j) + d] = static_cast<int16_t>(n);
    });
  }
  // Whether the straight jump from j in direction d finds a jump point (not the goal).
  const auto finds = [&](int j, int d) {
    for (;;) {
      const int n = jump_[8 * static_cast<size_t>(j) + d];
      if (n != kOpenRun) return n > 0;
      j += kOpenRun * offset[d];
    }
  };
  for (int d = 1; d < 8; d += 2) {
    const int along_col = kDc[d] > 0 ? 0 : 4, along_row = kDr[d] > 0 ? 2 : 6;
    each_cell(d, [&](int j) {
      if (!((moves_[j] >> d) & 1)) return;  // no diagonal step: 0
      const int y = j + offset[d];
      const int16_t next = jump_[8 * static_cast<size_t>(y) + d];
      jump_[8 * static_cast<size_t>(j) + d] = finds(y, along_col) || finds(y, along_row) ? 1
                                              : next > 0                                 ? next + 1
                                                                                         : next - 1;
    });
  }
  return grid_search::Seconds(t0, Clock::now());
}

template <Heuristic kHeuristic>
int GridPlanner::SearchJps(int start, int goal, const CellIndex& goal_cell, const PlannerOptions& o,
                           PlanSummary* summary, bool* limit) {
  const auto t0 = Clock::now();
  // A node's stamp: `open` when seen in this query, `closed` once expanded (two
  // generations; earlier queries' stamps are neither).
  const uint32_t open = NextGeneration(), closed = NextGeneration();
  CellState* const nodes = st_.data();
  const int16_t* const jump = jump_.data();
  int offset[8];
  for (int d = 0; d < 8; ++d) offset[d] = kDr[d] * stride_ + kDc[d];
  const long max_expansions = o.max_expansions > 0 ? o.max_expansions : -1;
  const bool timed = o.time_limit_s > 0.0;

  // A successor j = (col, row) at cost g through the expanded node `from`.
  const auto reach = [&](int j, int col, int row, double g, int from) {
    CellState& n = nodes[j];
    if (n.stamp == closed || (n.stamp == open && g >= n.g)) return;
    n = {g, open, from};
    heap_.Push(
        grid_search::FixedKey(g + grid_search::HeuristicCells<kHeuristic>(col, row, goal_cell)), j);
  };
  heap_.Clear();
  {
    const CellIndex c = Cell(start);
    nodes[start] = {0.0, open, -1};
    heap_.Push(
        grid_search::FixedKey(grid_search::HeuristicCells<kHeuristic>(c.col, c.row, goal_cell)),
        start);
  }
  long expansions = 0;
  int reached = -1;
  while (!heap_.Empty()) {
    const int i = heap_.Pop().index;
    if (nodes[i].stamp == closed) continue;  // a stale entry (lazy deletion)
    nodes[i].stamp = closed;
    ++expansions;
    if (i == goal) {
      reached = i;
      break;
    }
    if (expansions == max_expansions || (timed && (expansions & 255) == 0 &&
                                         grid_search::Seconds(t0, Clock::now()) > o.time_limit_s)) {
      *limit = true;
      break;
    }
    const CellIndex x = Cell(i);
    const double g = nodes[i].g;
    // The directions to jump in, a bit each.
    unsigned dirs = 0xFF;
    if (nodes[i].link >= 0) {
      const CellIndex p = Cell(nodes[i].link);
      const int dc = x.col - p.col, dr = x.row - p.row;
      const int adc = std::abs(dc), adr = std::abs(dr);
      // The last step of the diagonal-then-straight run from the parent.
      const int d = Direction(adc >= adr ? Sign(dc) : 0, adr >= adc ? Sign(dr) : 0);
      if (d & 1) {
        dirs = (1u << d) | (1u << (d - 1)) | (1u << ((d + 1) & 7));
      } else {
        dirs = 1u << d;
        for (const int side : {(d + 2) & 7, (d + 6) & 7}) {
          if (Blocked(i - offset[d] + offset[side]) && !Blocked(i + offset[side])) {
            const int diagonal = side == ((d + 2) & 7) ? d + 1 : (d + 7) & 7;
            dirs |= (1u << side) | (1u << diagonal);
          }
        }
      }
    }
    for (; dirs != 0; dirs &= dirs - 1) {
      const int d = __builtin_ctz(dirs);
      if ((d & 1) == 0) {
        const int k = Jump(i, x.col, x.row, d, goal_cell);
        if (k < 0) continue;
        if (d == 0 || d == 4) {
          reach(Index({k, x.row}), k, x.row, g + std::abs(k - x.col), i);
        } else {
          reach(Index({x.col, k}), x.col, k, g + std::abs(k - x.row), i);
        }
        continue;
      }
      // A diagonal jump, from one stretch of the table to the next.
      const int along_col = kDc[d] > 0 ? 0 : 4, along_row = kDr[d] > 0 ? 2 : 6;
      int j = i, col = x.col, row = x.row;
      double gd = g;
      for (;;) {
        const int n = jump[8 * static_cast<size_t>(j) + d];
        // The goal ahead of this stretch, off its start's row and column: the diagonal
        // cell level with it is where a straight run can reach it. Before the stretch's
        // end no straight jump along d's components finds a jump point, so that run
        // finds the goal or nothing.
        const int gx = (goal_cell.col - col) * kDc[d], gy = (goal_cell.row - row) * kDr[d];
        if (gx > 0 && gy > 0) {
          const int m = std::min(gx, gy);
          if (n > 0 ? m < n : m <= -n) {
            const int tc = col + m * kDc[d], tr = row + m * kDr[d];
            const double gt = gd + m * kSqrt2;
            if (gx == gy) {
              reach(goal, tc, tr, gt, i);
              break;
            }
            const bool by_col = gx > gy;
            const int k =
                Jump(j + m * offset[d], tc, tr, by_col ? along_col : along_row, goal_cell);
            if (k == (by_col ? goal_cell.col : goal_cell.row)) {
              reach(goal, goal_cell.col, goal_cell.row, gt + std::abs(gx - gy), i);
            }
          }
        }
        if (n <= 0) break;
        j += n * offset[d];
        col += n * kDc[d];
        row += n * kDr[d];
        gd += n * kSqrt2;
        if (j == goal) {
          reach(j, col, row, gd, i);
          break;
        }
        int k = Jump(j, col, row, along_col, goal_cell);
        if (k >= 0) reach(Index({k, row}), k, row, gd + std::abs(k - col), i);
        k = Jump(j, col, row, along_row, goal_cell);
        if (k >= 0) reach(Index({col, k}), col, k, gd + std::abs(k - row), i);
      }
    }
  }
  summary->expansions = expansions;
  return reached;
}

template int GridPlanner::SearchJps<Heuristic::kOctile>(int, int, const CellIndex&,
                                                        const PlannerOptions&, PlanSummary*, bool*);
template int GridPlanner::SearchJps<Heuristic::kEuclidean>(int, int, const CellIndex&,
                                                           const PlannerOptions&, PlanSummary*,
                                                           bool*);

void GridPlanner::JpsPath(int start, int goal, std::vector<CellIndex>* cells) const {
  std::vector<CellIndex> nodes;
  for (int k = goal;; k = st_[k].link) {
    nodes.push_back(Cell(k));
    if (k == start) break;
  }
  cells->assign(1, nodes.back());
  // Appends c, dropping the last vertex when it lies on the way on to c.
  const auto add = [cells](const CellIndex& c) {
    const size_t n = cells->size();
    if (n >= 2) {
      const CellIndex &a = (*cells)[n - 2], &b = (*cells)[n - 1];
      const long ax = b.col - a.col, ay = b.row - a.row, bx = c.col - b.col, by = c.row - b.row;
      if (ax * by - ay * bx == 0 && ax * bx + ay * by > 0) {
        cells->back() = c;
        return;
      }
    }
    cells->push_back(c);
  };
  for (size_t k = nodes.size() - 1; k > 0; --k) {
    const CellIndex &a = nodes[k], &b = nodes[k - 1];
    const int dc = b.col - a.col, dr = b.row - a.row;
    const int diagonal = std::min(std::abs(dc), std::abs(dr));
    if (diagonal > 0 && std::abs(dc) != std::abs(dr)) {
      add({a.col + diagonal * Sign(dc), a.row + diagonal * Sign(dr)});
    }
    add(b);
  }
}

}  // namespace strnav::planning
