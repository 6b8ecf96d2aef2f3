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
// (a jump point), or ends before a blocked cell (nothing). It reads the free cells as
// bits, 64 at a time (the block-based jumps of Harabor & Grastien, ICAPS 2014): the rows
// of the padded grid for horizontal jumps, a transposed copy for vertical ones, and
// where a jump along each in each direction stops (PrepareJps builds them, 6 bits a
// cell, in O(cells)). A diagonal jump steps while the diagonal move
// is allowed and, at every cell, runs the two straight jumps along its components; it
// hands the jump points they find to the open list with their full cost, as successors
// of the node being expanded (no intermediate node), and goes on. Every edge of the
// search is a diagonal run followed by a straight run, whose cost is the octile
// distance of its ends, so the path between two jump points is recovered from their
// positions alone.
#include <cstdlib>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "grid_search_common.h"

namespace strnav::planning {
namespace {

using grid_search::Clock;
using grid_search::kDc;
using grid_search::kDr;
using grid_search::kSqrt2;

int Sign(int v) { return (v > 0) - (v < 0); }

// The direction (0-7) of a step (dc, dr), each in -1..1, not both 0.
int Direction(int dc, int dr) {
  static constexpr int kOf[3][3] = {{5, 6, 7}, {4, -1, 0}, {3, 2, 1}};
  return kOf[dr + 1][dc + 1];
}

// A straight jump along a line of the padded grid (a row or, transposed, a column)
// stops at the first cell that is blocked or has a forced neighbour: free on a side
// line and blocked there one step back. `StopBits` marks those cells for the forward
// (kForward) or backward direction, a word of 64 cells at a time; `line` and the side
// lines `a` and `b` are bit lines of `words` words, free = 1. Bits past a line's end
// and its first position (the padded border) are blocked, so every scan stops in it.
template <bool kForward>
void StopBits(const uint64_t* line, const uint64_t* a, const uint64_t* b, int words,
              uint64_t* stop) {
  for (int w = 0; w < words; ++w) {
    const auto back = [&](const uint64_t* l) {
      if constexpr (kForward) return (l[w] << 1) | (w > 0 ? l[w - 1] >> 63 : 0);
      return (l[w] >> 1) | (w + 1 < words ? l[w + 1] << 63 : 0);
    };
    stop[w] = (a[w] & ~back(a)) | (b[w] & ~back(b)) | ~line[w];
  }
}

// Calls f(std::integral_constant<int, d>) for the direction d in 0..7: the direction as a
// compile-time constant.
template <class F, int... kD>
void WithDirection(int d, F&& f, std::integer_sequence<int, kD...> /*all*/) {
  ((d == kD ? f(std::integral_constant<int, kD>{}) : void()), ...);
}
template <class F>
void WithDirection(int d, F&& f) {
  WithDirection(d, f, std::make_integer_sequence<int, 8>{});
}

// The free cells as bit lines and where straight jumps stop (GridPlanner::row_bits_,
// col_bits_).
struct BitLines {
  const std::vector<uint64_t>* rows;
  const std::vector<uint64_t>* cols;
  int row_words, col_words;
};

// The jump point (or the goal) reached from cell (col, row) in straight direction kD (0,
// 2, 4, 6), as a column (kD 0, 4) or row (kD 2, 6), or -1 at a dead end.
template <int kD>
inline int StraightJump(const BitLines& b, int col, int row, const CellIndex& goal) {
  // Along a row (kD 0, 4) or a column (kD 2, 6), in padded positions.
  constexpr bool kAlongRow = kD == 0 || kD == 4, kForward = kD == 0 || kD == 2;
  const int words = kAlongRow ? b.row_words : b.col_words;
  const int line = (kAlongRow ? row : col) + 1, p = (kAlongRow ? col : row) + 1;
  const size_t at = static_cast<size_t>(line) * words;
  const std::vector<uint64_t>* const planes = kAlongRow ? b.rows : b.cols;
  const uint64_t* const stop = planes[kForward ? 1 : 2].data() + at;
  int q;
  if constexpr (kForward) {
    int w = (p + 1) >> 6;
    uint64_t m = stop[w] & (~uint64_t{0} << ((p + 1) & 63));
    while (m == 0) m = stop[++w];
    q = (w << 6) + __builtin_ctzll(m);
  } else {
    int w = (p - 1) >> 6;
    uint64_t m = stop[w] & (~uint64_t{0} >> (63 - ((p - 1) & 63)));
    while (m == 0) m = stop[--w];
    q = (w << 6) + 63 - __builtin_clzll(m);
  }
  // The goal on this line ahead, at or before the stop (the goal cell is free).
  if ((kAlongRow ? goal.row : goal.col) + 1 == line) {
    const int gq = (kAlongRow ? goal.col : goal.row) + 1;
    if (kForward ? gq > p && gq <= q : gq < p && gq >= q) return gq - 1;
  }
  const uint64_t* const free = planes[0].data() + at;
  return (free[q >> 6] >> (q & 63)) & 1 ? q - 1 : -1;
}

}  // namespace

double GridPlanner::PrepareJps() {
  if (!row_bits_[0].empty()) return 0.0;
  const auto t0 = Clock::now();
  const int rows = grid_.height() + 2;
  row_words_ = (stride_ + 63) / 64;
  col_words_ = (rows + 63) / 64;
  std::vector<uint64_t>&row_free = row_bits_[0], &col_free = col_bits_[0];
  row_free.assign(static_cast<size_t>(rows) * row_words_, 0);
  col_free.assign(static_cast<size_t>(stride_) * col_words_, 0);
  for (int r = 1; r + 1 < rows; ++r) {
    const uint8_t* const blocked = blocked_.data() + static_cast<size_t>(r) * stride_;
    uint64_t* const row = row_free.data() + static_cast<size_t>(r) * row_words_;
    for (int c = 1; c + 1 < stride_; ++c) {
      if (blocked[c] != 0) continue;
      row[c >> 6] |= uint64_t{1} << (c & 63);
      col_free[static_cast<size_t>(c) * col_words_ + (r >> 6)] |= uint64_t{1} << (r & 63);
    }
  }
  // The stops of the lines a jump runs along (not the border lines).
  const auto stops = [](std::vector<uint64_t>* planes, int lines, int words) {
    const uint64_t* const free = planes[0].data();
    for (int k : {1, 2}) planes[k].assign(static_cast<size_t>(lines) * words, ~uint64_t{0});
    for (int l = 1; l + 1 < lines; ++l) {
      const uint64_t* const line = free + static_cast<size_t>(l) * words;
      const size_t at = static_cast<size_t>(l) * words;
      StopBits<true>(line, line - words, line + words, words, planes[1].data() + at);
      StopBits<false>(line, line - words, line + words, words, planes[2].data() + at);
    }
  };
  stops(row_bits_, rows, row_words_);
  stops(col_bits_, stride_, col_words_);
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
  const uint8_t* const moves = moves_.data();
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
  const BitLines bits{row_bits_, col_bits_, row_words_, col_words_};
  // The straight jump of direction kD from (col, row), reached at cost g through the
  // expanded node i.
  const auto straight = [&](auto dir, int i, int col, int row, double g) {
    constexpr int kD = decltype(dir)::value;
    const int k = StraightJump<kD>(bits, col, row, goal_cell);
    if (k < 0) return;
    if constexpr (kD == 0 || kD == 4) {
      reach(Index({k, row}), k, row, g + std::abs(k - col), i);
    } else {
      reach(Index({col, k}), col, k, g + std::abs(k - row), i);
    }
  };
  // A diagonal jump of direction kD: cell by cell while the diagonal move is allowed,
  // with the straight jumps along its components from every cell.
  const auto diagonal = [&](auto dir, int i, const CellIndex& x, double g) {
    constexpr int kD = decltype(dir)::value;
    constexpr int kCol = kDc[kD] > 0 ? 0 : 4, kRow = kDr[kD] > 0 ? 2 : 6;
    const int step = offset[kD];
    int j = i, col = x.col, row = x.row;
    double gd = g;
    while ((moves[j] >> kD) & 1) {
      j += step;
      col += kDc[kD];
      row += kDr[kD];
      gd += kSqrt2;
      if (j == goal) {
        reach(j, col, row, gd, i);
        return;
      }
      straight(std::integral_constant<int, kCol>{}, i, col, row, gd);
      straight(std::integral_constant<int, kRow>{}, i, col, row, gd);
    }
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
      WithDirection(__builtin_ctz(dirs), [&](auto dir) {
        if constexpr (decltype(dir)::value & 1) {
          diagonal(dir, i, x, g);
        } else {
          straight(dir, i, x.col, x.row, g);
        }
      });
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
