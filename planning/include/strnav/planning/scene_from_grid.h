// The adapter from planning's occupancy grid to the simulator's world (vehicle/
// cannot see planning): every occupied cell becomes a column of the given height.
#pragma once

#include "strnav/planning/occupancy_grid.h"
#include "strnav/vehicle/world.h"

namespace strnav::planning {

/// Sets the scene's raster from `grid` (its origin, yaw and resolution kept): columns
/// of `height_m` on occupied cells, and on unknown cells when `unknown_occupied`.
void AddGridToScene(const OccupancyGrid& grid, double height_m, vehicle::Scene* scene,
                    bool unknown_occupied = true);

}  // namespace strnav::planning
