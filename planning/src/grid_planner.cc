#include "strnav/planning/grid_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace strnav::planning {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kSqrt2 = 1.4142135623730951;
constexpr uint8_t kNoDirection = 8;
// Directions 0..7 counter-clockwise from +x; odd ones are diagonal.
constexpr int kDc[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDr[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr double kStep[8] = {1, kSqrt2, 1, kSqrt2, 1, kSqrt2, 1, kSqrt2};

double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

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
  st_.assign(cells, CellState{0.0, -1, 0, 0, kNoDirection});
}

double GridPlanner::H(int col, int row, const CellIndex& goal, Heuristic h) {
  const double dx = std::abs(col - goal.col), dy = std::abs(row - goal.row);
  if (h == Heuristic::kOctile) return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
  return std::sqrt(dx * dx + dy * dy);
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

  if (++generation_ == 0) {  // wrapped: clear the stamps once every 2^32 queries
    for (CellState& c : st_) c.seen = c.closed = 0;
    generation_ = 1;
  }
  const uint32_t gen = generation_;
  const bool improved = o.kind == PlannerKind::kImproved;
  const double turn_cost = improved ? o.turning_cost_m / grid_.resolution_m() : 0.0;
  int offset[8];
  for (int d = 0; d < 8; ++d) offset[d] = kDr[d] * stride_ + kDc[d];
  auto heap_less = [](const Node& a, const Node& b) {  // top = smallest key
    return a.key > b.key;
  };
  // f >= 0, so its IEEE bits order like its value; the low 10 bits (about 1e-13
  // relative) hold the heuristic's rank so that ties in f go to the node nearer the
  // goal. Integer keys compare without the float compares' extra branches.
  auto key = [](double f, double h) {
    uint64_t bits;
    std::memcpy(&bits, &f, sizeof(bits));
    const uint64_t rank = static_cast<uint64_t>(std::min(1023.0, h * 0.25));
    return (bits & ~uint64_t{1023}) | rank;
  };

  const int s = Index(start), goal_index = Index(goal);
  heap_.clear();
  st_[s].g = 0.0;
  st_[s].parent = -1;
  st_[s].dir = kNoDirection;
  st_[s].seen = gen;
  const float h0 = static_cast<float>(H(start.col, start.row, goal, o.heuristic));
  heap_.push_back({key(h0, h0), s});
  double next_los_h = std::numeric_limits<double>::infinity();
  int reached = -1;  // the node the path ends at (goal, or the node that sees it)
  bool limit = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), heap_less);
    const Node node = heap_.back();
    heap_.pop_back();
    const int i = node.index;
    // Lazy deletion: a node's best entry has the smallest f and pops first; the
    // others find it closed.
    if (st_[i].closed == gen) continue;
    st_[i].closed = gen;
    ++r.summary.expansions;
    if (i == goal_index) {
      reached = i;
      break;
    }
    if ((o.max_expansions > 0 && r.summary.expansions >= o.max_expansions) ||
        ((r.summary.expansions & 255) == 0 && std::isfinite(o.time_limit_s) &&
         Seconds(t0, Clock::now()) > o.time_limit_s)) {
      limit = true;
      break;
    }
    if (improved && o.line_of_sight_exit) {
      // Check when the node is markedly closer to the goal than the last node
      // checked: at most O(distance) checks per query.
      const CellIndex ci = Cell(i);
      const double h = H(ci.col, ci.row, goal, Heuristic::kEuclidean);
      if (h <= next_los_h) {
        next_los_h = h - std::max(1.0, 0.05 * h);
        ++r.summary.line_of_sight_checks;
        if (LineOfSight(Cell(i), goal)) {
          reached = i;
          r.summary.early_exit = true;
          break;
        }
      }
    }
    const double gi = st_[i].g;
    const uint8_t din = st_[i].dir;
    const CellIndex here = Cell(i);
    for (int d = 0; d < 8; ++d) {
      const int j = i + offset[d];
      if (Blocked(j) || st_[j].closed == gen) continue;
      if ((d & 1) && !o.allow_corner_cutting &&
          (Blocked(i + kDc[d]) || Blocked(i + kDr[d] * stride_))) {
        continue;
      }
      double ng = gi + kStep[d];
      if (improved && din != kNoDirection && din != d) ng += turn_cost;
      if (st_[j].seen != gen || ng < st_[j].g) {
        st_[j].seen = gen;
        st_[j].g = ng;
        st_[j].parent = i;
        st_[j].dir = static_cast<uint8_t>(d);
        const double h = H(here.col + kDc[d], here.row + kDr[d], goal, o.heuristic);
        heap_.push_back({key(ng + h, h), j});
        std::push_heap(heap_.begin(), heap_.end(), heap_less);
      }
    }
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
  for (int k = reached; k >= 0; k = st_[k].parent) r.cells.push_back(Cell(k));
  std::reverse(r.cells.begin(), r.cells.end());
  if (reached != goal_index) r.cells.push_back(goal);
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
