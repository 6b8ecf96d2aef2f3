// Lazy Theta* (A. Nash, S. Koenig, C. Tovey, "Lazy Theta*: Any-Angle Path Planning and
// Path Length Analysis in 3D", AAAI 2010; Theta*: Nash, Daniel, Koenig, Felner, AAAI
// 2007) on the grid planner's movement rules.
//
// A generated cell takes its expanding cell's parent as its own when that gives a shorter
// straight-line cost, without checking the line; the line of sight is checked once, when
// the cell is expanded, and where it is blocked the cell takes the best of its expanded
// neighbours as parent instead. The path runs from parent to parent in straight lines
// that LineOfSight clears: an any-angle path close to the shortest one in its homotopy
// class.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

#include "grid_search_common.h"

namespace strnav::planning {

PlanResult AnyAnglePath(const GridPlanner& planner, const CellIndex& start, const CellIndex& goal) {
  const OccupancyGrid& grid = planner.grid();
  PlanResult r;
  if (!grid.Contains(start) || !grid.Contains(goal) || grid.IsBlocked(start) ||
      grid.IsBlocked(goal)) {
    r.status = !grid.Contains(start)   ? PlanStatus::kStartOutsideMap
               : !grid.Contains(goal)  ? PlanStatus::kGoalOutsideMap
               : grid.IsBlocked(start) ? PlanStatus::kStartInCollision
                                       : PlanStatus::kGoalInCollision;
    r.message = "start or goal off the map or blocked";
    return r;
  }
  const int w = grid.width(), h = grid.height();
  const size_t cells = static_cast<size_t>(w) * h;
  const auto index = [w](const CellIndex& c) { return static_cast<size_t>(c.row) * w + c.col; };
  const auto cell = [w](size_t i) {
    return CellIndex{static_cast<int>(i % w), static_cast<int>(i / w)};
  };
  const auto dist = [](const CellIndex& a, const CellIndex& b) {
    return std::hypot(a.col - b.col, a.row - b.row);
  };
  std::vector<double> g(cells, std::numeric_limits<double>::infinity());
  std::vector<size_t> parent(cells, 0);
  std::vector<uint8_t> closed(cells, 0);
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
  const size_t s = index(start), t = index(goal);
  g[s] = 0.0;
  parent[s] = s;
  open.push({dist(start, goal), s});
  using grid_search::kDc;
  using grid_search::kDr;
  // The 8-connected moves of the grid planner: a free target, no corner cutting.
  const auto move = [&](const CellIndex& c, int d, CellIndex* n) {
    *n = {c.col + kDc[d], c.row + kDr[d]};
    if (!grid.Contains(*n) || grid.IsBlocked(*n)) return false;
    return (d & 1) == 0 ||
           (!grid.IsBlocked({c.col + kDc[d], c.row}) && !grid.IsBlocked({c.col, c.row + kDr[d]}));
  };
  bool found = false;
  while (!open.empty()) {
    const auto [f, i] = open.top();
    open.pop();
    if (closed[i]) continue;
    const CellIndex c = cell(i);
    // The lazy check: keep the assumed parent only when it sees this cell.
    if (parent[i] != i && !planner.LineOfSight(cell(parent[i]), c)) {
      g[i] = std::numeric_limits<double>::infinity();
      for (int d = 0; d < 8; ++d) {
        CellIndex n;
        if (!move(c, d, &n) || !closed[index(n)]) continue;
        const double gn = g[index(n)] + dist(n, c);
        if (gn < g[i]) {
          g[i] = gn;
          parent[i] = index(n);
        }
      }
    }
    closed[i] = 1;
    ++r.summary.expansions;
    if (i == t) {
      found = true;
      break;
    }
    const size_t p = parent[i];
    const CellIndex pc = cell(p);
    for (int d = 0; d < 8; ++d) {
      CellIndex n;
      if (!move(c, d, &n)) continue;
      const size_t j = index(n);
      if (closed[j]) continue;
      // Through the parent in a straight line (checked when j is expanded).
      const double gj = g[p] + dist(pc, n);
      if (gj < g[j]) {
        g[j] = gj;
        parent[j] = p;
        open.push({gj + dist(n, goal), j});
      }
    }
  }
  if (!found) {
    r.status = PlanStatus::kNoPath;
    r.message = "no path";
    return r;
  }
  for (size_t k = t;; k = parent[k]) {
    r.cells.push_back(cell(k));
    if (k == s) break;
  }
  std::reverse(r.cells.begin(), r.cells.end());
  for (const CellIndex& c : r.cells) {
    double x = 0, y = 0;
    grid.CellToWorld(c, &x, &y);
    r.points_m.emplace_back(x, y);
  }
  r.length_m = g[t] * grid.resolution_m();
  r.status = PlanStatus::kSolved;
  return r;
}

}  // namespace strnav::planning
