// The simulator's world from planning's occupancy grid: every occupied cell becomes a
// column of the given height.
#pragma once

#include "strnav/planning/occupancy_grid.h"
#include "strnav/vehicle/world.h"

namespace strnav::vehicle {

/// Sets the scene's raster from `grid` (its origin, yaw and resolution kept): columns
/// of `height_m` on occupied cells, and on unknown cells when `unknown_occupied`.
void AddGridToScene(const planning::OccupancyGrid& grid, double height_m, Scene* scene,
                    bool unknown_occupied = true);

}  // namespace strnav::vehicle
