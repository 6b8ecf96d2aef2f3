// Random start-goal queries for benchmarks and tests (B1): drawn uniformly, with a
// seed, from the largest connected free region of a (usually inflated) grid, with a
// least straight-line distance between start and goal.
#pragma once

#include <utility>
#include <vector>

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {

/// The cells of the largest 8-connected free region (diagonal steps only where
/// both orthogonal neighbours are free, as the planner moves).
std::vector<CellIndex> LargestFreeRegion(const OccupancyGrid& grid);

/// `count` pairs at least `min_distance_m` apart. Throws std::runtime_error when the
/// region is too small to find them in 100000 draws.
std::vector<std::pair<CellIndex, CellIndex>> DrawQueries(const OccupancyGrid& grid, int count,
                                                         unsigned seed, double min_distance_m);

}  // namespace strnav::planning
