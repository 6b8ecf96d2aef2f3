#include "strnav/vehicle/scene_from_grid.h"

namespace strnav::vehicle {

void AddGridToScene(const planning::OccupancyGrid& grid, double height_m, Scene* scene,
                    bool unknown_occupied) {
  RasterColumns r;
  r.width = grid.width();
  r.height = grid.height();
  r.resolution_m = grid.resolution_m();
  r.origin_x_m = grid.origin_x_m();
  r.origin_y_m = grid.origin_y_m();
  r.origin_yaw_rad = grid.origin_yaw_rad();
  r.height_m = height_m;
  r.occupied.resize(grid.cells().size());
  for (size_t k = 0; k < r.occupied.size(); ++k) {
    const planning::Cell c = grid.cells()[k];
    r.occupied[k] =
        c == planning::Cell::kOccupied || (unknown_occupied && c == planning::Cell::kUnknown);
  }
  scene->SetRaster(r);
}

}  // namespace strnav::vehicle
