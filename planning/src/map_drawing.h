// Drawing obstacles into a grid whose origin is (0, 0) with yaw 0, in metres: the
// primitives of the demo map and the generated maps (map_generator.h). Shapes may
// extend past the grid (clipped).
#pragma once

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning::drawing {

/// Sets every cell that overlaps the axis-aligned rectangle [x0, x1] x [y0, y1].
void FillRect(OccupancyGrid* g, double x0, double y0, double x1, double y1,
              Cell value = Cell::kOccupied);
/// Occupies the cells whose centre lies in the disc.
void FillDisk(OccupancyGrid* g, double cx, double cy, double radius);
/// Occupies the cells whose centre lies in the rectangle of size length x width
/// centred at (cx, cy) and rotated by yaw_rad.
void FillRotatedRect(OccupancyGrid* g, double cx, double cy, double length, double width,
                     double yaw_rad);

}  // namespace strnav::planning::drawing
