#include "strnav/planning/queries.h"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "strnav/common/params.h"

namespace strnav::planning {

std::vector<CellIndex> LargestFreeRegion(const OccupancyGrid& g) {
  std::vector<char> seen(static_cast<size_t>(g.width()) * g.height(), 0);
  auto mark = [&](const CellIndex& c) -> char& {
    return seen[static_cast<size_t>(c.row) * g.width() + c.col];
  };
  std::vector<CellIndex> best, current, stack;
  for (int r = 0; r < g.height(); ++r) {
    for (int c = 0; c < g.width(); ++c) {
      if (g.IsBlocked({c, r}) || mark({c, r})) continue;
      current.clear();
      stack.assign(1, {c, r});
      mark({c, r}) = 1;
      while (!stack.empty()) {
        const CellIndex u = stack.back();
        stack.pop_back();
        current.push_back(u);
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const CellIndex v{u.col + dc, u.row + dr};
            if ((dr == 0 && dc == 0) || g.IsBlocked(v) || mark(v)) continue;
            if (dr != 0 && dc != 0 &&
                (g.IsBlocked({u.col + dc, u.row}) || g.IsBlocked({u.col, u.row + dr}))) {
              continue;
            }
            mark(v) = 1;
            stack.push_back(v);
          }
        }
      }
      if (current.size() > best.size()) best.swap(current);
    }
  }
  return best;
}

std::vector<std::pair<CellIndex, CellIndex>> DrawQueries(const OccupancyGrid& grid, int count,
                                                         unsigned seed, double min_distance_m) {
  const std::vector<CellIndex> free = LargestFreeRegion(grid);
  std::vector<std::pair<CellIndex, CellIndex>> out;
  if (free.size() < 2) throw std::runtime_error("no free region to draw queries from");
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<size_t> pick(0, free.size() - 1);
  const double min_cells = min_distance_m / grid.resolution_m();
  for (int tries = 0; static_cast<int>(out.size()) < count && tries < 100000; ++tries) {
    const CellIndex s = free[pick(rng)], g = free[pick(rng)];
    if (std::hypot(s.col - g.col, s.row - g.row) >= min_cells) out.push_back({s, g});
  }
  if (static_cast<int>(out.size()) < count) {
    throw std::runtime_error("cannot draw " + std::to_string(count) + " queries at least " +
                             params::Shortest(min_distance_m) + " m apart");
  }
  return out;
}

}  // namespace strnav::planning
