#include "strnav/planning/grid_planner.h"

#include <algorithm>
#include <cmath>

#include "grid_search_common.h"

namespace strnav::planning {

using grid_search::Clock;
using grid_search::kDc;
using grid_search::kDr;
using grid_search::kNoDirection;
using grid_search::kStep;
using grid_search::Seconds;

const char* ToString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kStartOutsideMap:
      return "start_outside_map";
    case PlanStatus::kGoalOutsideMap:
      return "goal_outside_map";
    case PlanStatus::kStartInCollision:
      return "start_in_collision";
    case PlanStatus::kGoalInCollision:
      return "goal_in_collision";
    case PlanStatus::kNoPath:
      return "no_path";
    case PlanStatus::kLimit:
      return "limit";
  }
  return "unknown";
}

PathMetrics ComputePathMetrics(const std::vector<Eigen::Vector2d>& p) {
  PathMetrics m;
  int last_sign = 0;
  for (size_t i = 1; i < p.size(); ++i) m.length_m += (p[i] - p[i - 1]).norm();
  for (size_t i = 1; i + 1 < p.size(); ++i) {
    const Eigen::Vector2d a = p[i] - p[i - 1], b = p[i + 1] - p[i];
    if (a.squaredNorm() == 0.0 || b.squaredNorm() == 0.0) continue;
    const double signed_turn = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    const double turn = std::abs(signed_turn);
    m.turning_angle_deg += turn * 180.0 / M_PI;
    if (turn > 1e-6) ++m.inflection_points;
    if (turn > 1e-4) {
      const int sign = signed_turn > 0 ? 1 : -1;
      if (last_sign != 0 && sign != last_sign) ++m.curvature_sign_changes;
      last_sign = sign;
    }
  }
  return m;
}

GridPlanner::GridPlanner(const OccupancyGrid& grid) : grid_(grid), stride_(grid.width() + 2) {
  const size_t cells = static_cast<size_t>(stride_) * (grid.height() + 2);
  blocked_.assign(cells, 1);
  for (int r = 0; r < grid.height(); ++r) {
    for (int c = 0; c < grid.width(); ++c) blocked_[Index({c, r})] = grid.IsBlocked({c, r});
  }
  moves_.assign(cells, 0);
  moves_cutting_.assign(cells, 0);
  for (int r = 0; r < grid.height(); ++r) {
    for (int c = 0; c < grid.width(); ++c) {
      const int i = Index({c, r});
      for (int d = 0; d < 8; ++d) {
        if (Blocked(i + kDr[d] * stride_ + kDc[d])) continue;
        moves_cutting_[i] |= 1u << d;
        const bool cuts = (d & 1) && (Blocked(i + kDc[d]) || Blocked(i + kDr[d] * stride_));
        if (!cuts) moves_[i] |= 1u << d;
      }
    }
  }
  st_.assign(cells, CellState{0.0, 0, kNoDirection});
  closed_.assign((cells + 63) / 64, 0);
}

bool GridPlanner::LineOfSight(const CellIndex& a, const CellIndex& b) const {
  // Walks every cell the segment between the two centres touches: at each step the
  // sign of `err` tells whether the segment leaves the current cell through a
  // vertical side, a horizontal side, or exactly through a corner (then both cells
  // beside the corner must be free, as for a diagonal move without corner cutting).
  int x = a.col, y = a.row;
  const int dx = std::abs(b.col - a.col), dy = std::abs(b.row - a.row);
  const int sx = b.col > a.col ? 1 : -1, sy = b.row > a.row ? 1 : -1;
  auto blocked = [&](int cx, int cy) { return blocked_[(cy + 1) * stride_ + (cx + 1)] != 0; };
  if (blocked(x, y)) return false;
  long err = static_cast<long>(dx) - dy;
  const long dx2 = 2L * dx, dy2 = 2L * dy;
  for (int n = dx + dy; n > 0; --n) {
    if (err > 0) {
      x += sx;
      err -= dy2;
    } else if (err < 0) {
      y += sy;
      err += dx2;
    } else {  // through a corner
      if (blocked(x + sx, y) || blocked(x, y + sy)) return false;
      x += sx;
      y += sy;
      err += dx2 - dy2;
      --n;
    }
    if (blocked(x, y)) return false;
  }
  return true;
}

void GridPlanner::Simplify(std::vector<CellIndex>* cells) const {
  std::vector<CellIndex>& v = *cells;
  if (v.size() < 3) return;
  // Eq. (6): drop n_k when n_{k-1} n_k is parallel to n_k n_{k+1} (same direction).
  std::vector<CellIndex> kept{v.front()};
  for (size_t k = 1; k + 1 < v.size(); ++k) {
    const CellIndex& p = kept.back();
    const long ax = v[k].col - p.col, ay = v[k].row - p.row;
    const long bx = v[k + 1].col - v[k].col, by = v[k + 1].row - v[k].row;
    if (ax * by - ay * bx != 0 || ax * bx + ay * by <= 0) kept.push_back(v[k]);
  }
  kept.push_back(v.back());
  // Redundant inflection points: from each kept node, jump to the farthest node
  // still in sight.
  std::vector<CellIndex> out{kept.front()};
  size_t i = 0;
  while (i + 1 < kept.size()) {
    size_t j = i + 1;
    while (j + 1 < kept.size() && LineOfSight(kept[i], kept[j + 1])) ++j;
    out.push_back(kept[j]);
    i = j;
  }
  v.swap(out);
}

uint32_t GridPlanner::NextGeneration() {
  if (++generation_ == 0) {  // wrapped: clear the stamps once every 2^32 queries
    for (CellState& c : st_) c.stamp = 0;
    generation_ = 1;
  }
  return generation_;
}

template <bool kImproved, Heuristic kHeuristic>
int GridPlanner::Search(int start, int goal, const CellIndex& goal_cell, const PlannerOptions& o,
                        PlanSummary* summary, bool* limit) {
  const auto t0 = Clock::now();
  const uint32_t seen = NextGeneration();
  // Expanded cells: a bit each, cleared per query (tens of kB that stay in cache;
  // the neighbours of an expanded cell are mostly expanded ones, so their state is
  // rarely read).
  std::fill(closed_.begin(), closed_.end(), 0);
  uint64_t* const closed = closed_.data();
  const auto is_closed = [closed](int k) { return (closed[k >> 6] >> (k & 63)) & 1; };
  CellState* const st = st_.data();
  const double turn_cost = kImproved ? o.turning_cost_m / grid_.resolution_m() : 0.0;
  const uint8_t* const moves = o.allow_corner_cutting ? moves_cutting_.data() : moves_.data();
  int offset[8];
  for (int d = 0; d < 8; ++d) offset[d] = kDr[d] * stride_ + kDc[d];
  const auto h_of = [&](int col, int row) {
    return grid_search::HeuristicCells<kHeuristic>(col, row, goal_cell);
  };
  const auto key = grid_search::FixedKey;
  const long max_expansions = o.max_expansions > 0 ? o.max_expansions : -1;
  const bool timed = o.time_limit_s > 0.0;

  heap_.Clear();
  st[start] = {0.0, seen, kNoDirection};
  {
    const CellIndex c = Cell(start);
    heap_.Push(key(h_of(c.col, c.row)), start);
  }
  double next_los_h = std::numeric_limits<double>::infinity();
  long expansions = 0;
  int reached = -1;  // the node the path ends at (goal, or the node that sees it)
  while (!heap_.Empty()) {
    const int i = heap_.Pop().index;
    // Lazy deletion: a node's best entry has the smallest f and pops first; the
    // others find it closed.
    if (is_closed(i)) continue;
    closed[i >> 6] |= uint64_t{1} << (i & 63);
    ++expansions;
    if (i == goal) {
      reached = i;
      break;
    }
    if (expansions == max_expansions ||
        (timed && (expansions & 255) == 0 && Seconds(t0, Clock::now()) > o.time_limit_s)) {
      *limit = true;
      break;
    }
    const int row = i / stride_ - 1, col = i - (row + 1) * stride_ - 1;
    if (kImproved && o.line_of_sight_exit) {
      // Check when the node is markedly closer to the goal than the last node
      // checked: at most O(distance) checks per query.
      const double dx = col - goal_cell.col, dy = row - goal_cell.row;
      const double h = std::sqrt(dx * dx + dy * dy);
      if (h <= next_los_h) {
        next_los_h = h - std::max(1.0, 0.05 * h);
        ++summary->line_of_sight_checks;
        if (LineOfSight({col, row}, goal_cell)) {
          reached = i;
          summary->early_exit = true;
          break;
        }
      }
    }
    const double gi = st[i].g;
    const int32_t din = st[i].link;
    for (unsigned m = moves[i]; m != 0; m &= m - 1) {
      const int d = __builtin_ctz(m);
      const int j = i + offset[d];
      if (is_closed(j)) continue;
      CellState& sj = st[j];
      double ng = gi + kStep[d];
      if (kImproved && din != kNoDirection && din != d) ng += turn_cost;
      if (sj.stamp != seen || ng < sj.g) {
        sj.g = ng;
        sj.stamp = seen;
        sj.link = d;
        heap_.Push(key(ng + h_of(col + kDc[d], row + kDr[d])), j);
      }
    }
  }
  summary->expansions = expansions;
  return reached;
}

PlanResult GridPlanner::PlanWorld(const Eigen::Vector2d& s, const Eigen::Vector2d& g,
                                  const PlannerOptions& o) {
  const auto sc = grid_.WorldToCell(s.x(), s.y());
  const auto gc = grid_.WorldToCell(g.x(), g.y());
  PlanResult r;
  if (!sc) {
    r.status = PlanStatus::kStartOutsideMap;
    r.message =
        "start (" + std::to_string(s.x()) + ", " + std::to_string(s.y()) + ") is outside the map";
    return r;
  }
  if (!gc) {
    r.status = PlanStatus::kGoalOutsideMap;
    r.message =
        "goal (" + std::to_string(g.x()) + ", " + std::to_string(g.y()) + ") is outside the map";
    return r;
  }
  return Plan(*sc, *gc, o);
}

PlanResult GridPlanner::Plan(const CellIndex& start, const CellIndex& goal,
                             const PlannerOptions& o) {
  PlannerOptionsSchema().Validate(o);
  const auto t0 = Clock::now();
  PlanResult r;
  auto where = [](const CellIndex& c) {
    return "(" + std::to_string(c.col) + ", " + std::to_string(c.row) + ")";
  };
  if (!grid_.Contains(start)) {
    r.status = PlanStatus::kStartOutsideMap;
    r.message = "start cell " + where(start) + " is outside the map";
    return r;
  }
  if (!grid_.Contains(goal)) {
    r.status = PlanStatus::kGoalOutsideMap;
    r.message = "goal cell " + where(goal) + " is outside the map";
    return r;
  }
  if (Blocked(Index(start))) {
    r.status = PlanStatus::kStartInCollision;
    r.message = "start cell " + where(start) + " is occupied or unknown (after inflation)";
    return r;
  }
  if (Blocked(Index(goal))) {
    r.status = PlanStatus::kGoalInCollision;
    r.message = "goal cell " + where(goal) + " is occupied or unknown (after inflation)";
    return r;
  }

  bool limit = false;
  const int s = Index(start), goal_index = Index(goal);
  const bool improved = o.kind == PlannerKind::kImproved;
  const bool octile =
      o.heuristic == Heuristic::kOctile || (o.heuristic == Heuristic::kAuto && improved);
  int reached;
  if (o.kind == PlannerKind::kJps) {
    PrepareJps();
    reached = octile ? SearchJps<Heuristic::kOctile>(s, goal_index, goal, o, &r.summary, &limit)
                     : SearchJps<Heuristic::kEuclidean>(s, goal_index, goal, o, &r.summary, &limit);
  } else if (improved) {
    reached = octile
                  ? Search<true, Heuristic::kOctile>(s, goal_index, goal, o, &r.summary, &limit)
                  : Search<true, Heuristic::kEuclidean>(s, goal_index, goal, o, &r.summary, &limit);
  } else {
    reached =
        octile ? Search<false, Heuristic::kOctile>(s, goal_index, goal, o, &r.summary, &limit)
               : Search<false, Heuristic::kEuclidean>(s, goal_index, goal, o, &r.summary, &limit);
  }
  const auto t_search = Clock::now();
  r.summary.search_time_s = Seconds(t0, t_search);
  if (reached < 0) {
    r.status = limit ? PlanStatus::kLimit : PlanStatus::kNoPath;
    r.message =
        limit ? "search limit reached after " + std::to_string(r.summary.expansions) + " expansions"
              : "no path from " + where(start) + " to " + where(goal);
    r.summary.total_time_s = r.summary.search_time_s;
    return r;
  }
  if (o.kind == PlannerKind::kJps) {
    JpsPath(s, reached, &r.cells);
  } else {
    int offset[8];
    for (int d = 0; d < 8; ++d) offset[d] = kDr[d] * stride_ + kDc[d];
    for (int k = reached;; k -= offset[st_[k].link]) {
      r.cells.push_back(Cell(k));
      if (st_[k].link == kNoDirection) break;
    }
    std::reverse(r.cells.begin(), r.cells.end());
    if (reached != goal_index) r.cells.push_back(goal);
  }
  if (improved && o.simplify) Simplify(&r.cells);
  r.points_m.reserve(r.cells.size());
  for (const CellIndex& c : r.cells) {
    Eigen::Vector2d p;
    grid_.CellToWorld(c, &p.x(), &p.y());
    r.points_m.push_back(p);
  }
  for (size_t k = 1; k < r.points_m.size(); ++k) {
    r.length_m += (r.points_m[k] - r.points_m[k - 1]).norm();
  }
  r.status = PlanStatus::kSolved;
  const auto t_end = Clock::now();
  r.summary.simplify_time_s = Seconds(t_search, t_end);
  r.summary.total_time_s = Seconds(t0, t_end);
  return r;
}

}  // namespace strnav::planning
