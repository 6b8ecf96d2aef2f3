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
// (a jump point), or ends before a blocked cell (nothing); it reads the bit rows, 63
// cells per step. A diagonal jump steps while the diagonal move is allowed; the cells
// where its straight jumps along its components find a jump point are precomputed
// (PrepareJps: per cell and diagonal, the steps to the first such cell), so it goes
// from one of those to the next, runs the two straight jumps there and hands the jump
// points they find to the open list with their full cost, as successors of the node
// being expanded (no intermediate node). The goal, which the table does not know, is
// looked for where the diagonal comes level with it. Every edge of the search is a
// diagonal run followed by a straight run, whose cost is the octile distance of its
// ends, so the path between two jump points is recovered from their positions alone.
#include <cstdlib>
#include <stdexcept>

#include "grid_search_common.h"

namespace strnav::planning {
namespace {

using grid_search::Clock;
using grid_search::kDc;
using grid_search::kDr;
using grid_search::kSqrt2;

// The 64 bits of a bit line from bit `pos` on: bit j of the result is bit pos + j.
inline uint64_t Window(const uint64_t* line, int pos) {
  const int k = pos >> 6, s = pos & 63;
  return (line[k] >> s) | ((line[k + 1] << 1) << (63 - s));
}

// A straight jump along the bit line `self` from bit p toward higher bits, with the
// lines on both sides `a` and `b`; `target` is the goal's bit on this line or -1.
// Returns the jump point's bit, or -1 when a blocked bit comes first. A bit i stops
// the scan when it is blocked, or when a side has i free and i - 1 blocked (a forced
// neighbour), or it is the target; 63 bits are tested per round.
inline int ScanUp(const uint64_t* self, const uint64_t* a, const uint64_t* b, int p, int target) {
  for (;;) {
    const uint64_t m = Window(self, p), u = Window(a, p), v = Window(b, p);
    uint64_t stop = (~m | (u & ~(u << 1)) | (v & ~(v << 1))) & ~uint64_t{1};
    if (target > p && target - p < 64) stop |= uint64_t{1} << (target - p);
    if (stop != 0) {
      const int j = __builtin_ctzll(stop);
      return (m >> j) & 1 ? p + j : -1;
    }
    p += 63;
  }
}

// The same toward lower bits (a side's bit i free and i + 1 blocked forces).
inline int ScanDown(const uint64_t* self, const uint64_t* a, const uint64_t* b, int p, int target) {
  for (;;) {
    const int q = p - 63;  // the window holds bits q .. p
    const uint64_t m = Window(self, q), u = Window(a, q), v = Window(b, q);
    uint64_t stop = (~m | (u & ~(u >> 1)) | (v & ~(v >> 1))) & ~(uint64_t{1} << 63);
    if (target >= q && target < p) stop |= uint64_t{1} << (target - q);
    if (stop != 0) {
      const int j = 63 - __builtin_clzll(stop);
      return (m >> j) & 1 ? q + j : -1;
    }
    p = q;
  }
}

int Sign(int v) { return (v > 0) - (v < 0); }

// The direction (0-7) of a step (dc, dr), each in -1..1, not both 0.
int Direction(int dc, int dr) {
  static constexpr int kOf[3][3] = {{5, 6, 7}, {4, -1, 0}, {3, 2, 1}};
  return kOf[dr + 1][dc + 1];
}

}  // namespace

inline int GridPlanner::Jump(int col, int row, int d, const CellIndex& goal) const {
  // Bit k + 64 of a line stands for cell k (see the header).
  int p;
  if (d == 0 || d == 4) {
    const uint64_t* line = rows_.data() + static_cast<size_t>(row + 1) * row_words_;
    const int target = goal.row == row ? goal.col + 64 : -1;
    p = d == 0 ? ScanUp(line, line - row_words_, line + row_words_, col + 64, target)
               : ScanDown(line, line - row_words_, line + row_words_, col + 64, target);
  } else {
    const uint64_t* line = cols_.data() + static_cast<size_t>(col + 1) * col_words_;
    const int target = goal.col == col ? goal.row + 64 : -1;
    p = d == 2 ? ScanUp(line, line - col_words_, line + col_words_, row + 64, target)
               : ScanDown(line, line - col_words_, line + col_words_, row + 64, target);
  }
  return p < 0 ? -1 : p - 64;
}

double GridPlanner::PrepareJps() {
  if (!diag_.empty()) return 0.0;
  const auto t0 = Clock::now();
  const int w = grid_.width(), h = grid_.height();
  // A diagonal run is at most min(w, h) steps: int16 holds it on any grid that fits
  // in memory (below 2^30 cells).
  if (std::min(w, h) > 32767) throw std::length_error("jps: grid sides above 32767 cells");
  parent_.assign(st_.size(), -1);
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
  // finds[d / 2][j]: the straight jump from j in direction d finds a jump point other
  // than the goal (the rule of ScanUp / ScanDown, cell by cell).
  std::vector<uint8_t> finds[4];
  for (int d = 0; d < 8; d += 2) {
    std::vector<uint8_t>& f = finds[d / 2];
    f.assign(st_.size(), 0);
    each_cell(d, [&](int j) {
      const int x = j + offset[d];
      if (Blocked(j) || Blocked(x)) return;
      bool forced = false;
      for (const int side : {(d + 2) & 7, (d + 6) & 7}) {
        forced = forced || (Blocked(j + offset[side]) && !Blocked(x + offset[side]));
      }
      f[j] = forced || f[x];
    });
  }
  diag_.assign(4 * st_.size(), 0);
  for (int d = 1; d < 8; d += 2) {
    const int along_col = kDc[d] > 0 ? 0 : 4, along_row = kDr[d] > 0 ? 2 : 6;
    each_cell(d, [&](int j) {
      if (!((moves_[j] >> d) & 1)) return;  // no diagonal step: 0
      const int y = j + offset[d];
      const int16_t next = diag_[4 * y + d / 2];
      diag_[4 * j + d / 2] = finds[along_col / 2][y] || finds[along_row / 2][y] ? 1
                             : next > 0                                         ? next + 1
                                                                                : next - 1;
    });
  }
  return grid_search::Seconds(t0, Clock::now());
}

template <Heuristic kHeuristic>
int GridPlanner::SearchJps(int start, int goal, const CellIndex& goal_cell, const PlannerOptions& o,
                           PlanSummary* summary, bool* limit) {
  const auto t0 = Clock::now();
  const uint32_t seen = NextGeneration();
  // CellState::dir holds whether a node seen in this query is expanded.
  constexpr uint8_t kOpen = 0, kClosed = 1;
  CellState* const st = st_.data();
  int32_t* const parent = parent_.data();
  const int16_t* const diag = diag_.data();
  int offset[8];
  for (int d = 0; d < 8; ++d) offset[d] = kDr[d] * stride_ + kDc[d];
  const long max_expansions = o.max_expansions > 0 ? o.max_expansions : -1;
  const bool timed = o.time_limit_s > 0.0;

  // A successor j = (col, row) at cost g through the expanded node `from`.
  const auto reach = [&](int j, int col, int row, double g, int from) {
    CellState& s = st[j];
    if (s.stamp == seen && (s.dir == kClosed || g >= s.g)) return;
    s = {g, seen, kOpen};
    parent[j] = from;
    heap_.Push(
        grid_search::FixedKey(g + grid_search::HeuristicCells<kHeuristic>(col, row, goal_cell)), j);
  };
  heap_.Clear();
  {
    const CellIndex c = Cell(start);
    st[start] = {0.0, seen, kOpen};
    parent[start] = -1;
    heap_.Push(
        grid_search::FixedKey(grid_search::HeuristicCells<kHeuristic>(c.col, c.row, goal_cell)),
        start);
  }
  long expansions = 0;
  int reached = -1;
  while (!heap_.Empty()) {
    const int i = heap_.Pop().index;
    if (st[i].dir == kClosed) continue;  // a stale entry (lazy deletion)
    st[i].dir = kClosed;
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
    const double g = st[i].g;
    // The directions to jump in, a bit each.
    unsigned dirs = 0xFF;
    if (parent[i] >= 0) {
      const CellIndex p = Cell(parent[i]);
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
        const int k = Jump(x.col, x.row, d, goal_cell);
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
        const int n = diag[4 * j + d / 2];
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
            const int k = Jump(tc, tr, by_col ? along_col : along_row, goal_cell);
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
        int k = Jump(col, row, along_col, goal_cell);
        if (k >= 0) reach(Index({k, row}), k, row, gd + std::abs(k - col), i);
        k = Jump(col, row, along_row, goal_cell);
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
  for (int k = goal;; k = parent_[k]) {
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
