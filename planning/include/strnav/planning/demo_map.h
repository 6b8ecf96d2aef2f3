// The project's own demo map: an outdoor site of 60 m x 40 m at 0.05 m/cell with a
// boundary wall, buildings, a road loop around a central block, trees and a parking
// area with parked cars. Deterministic for a seed (the tree positions are random);
// `strnav map demo --out data/maps/demo.yaml` regenerates the shipped file.
#pragma once

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {

struct DemoMapOptions {
  double width_m = 60.0;
  double height_m = 40.0;
  double resolution_m = 0.05;
  unsigned seed = 7;
};

OccupancyGrid MakeDemoMap(const DemoMapOptions& options = {});

}  // namespace strnav::planning
