#include "strnav/planning/occupancy_grid.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace strnav::planning {

OccupancyGrid::OccupancyGrid(int width, int height, double resolution_m, double origin_x_m,
                             double origin_y_m, Cell fill)
    : width_(width),
      height_(height),
      resolution_m_(resolution_m),
      origin_x_m_(origin_x_m),
      origin_y_m_(origin_y_m) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OccupancyGrid: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive");
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("OccupancyGrid: resolution_m = " + std::to_string(resolution_m) +
                                " must be finite and > 0");
  }
  if (!std::isfinite(origin_x_m) || !std::isfinite(origin_y_m)) {
    throw std::invalid_argument("OccupancyGrid: origin must be finite");
  }
  cells_.assign(static_cast<size_t>(width) * static_cast<size_t>(height), fill);
}

std::optional<CellIndex> OccupancyGrid::WorldToCell(double x, double y) const {
  const double fc = std::floor((x - origin_x_m_) / resolution_m_);
  const double fr = std::floor((y - origin_y_m_) / resolution_m_);
  if (!(fc >= 0 && fr >= 0 && fc < width_ && fr < height_)) return std::nullopt;  // NaN too
  return CellIndex{static_cast<int>(fc), static_cast<int>(fr)};
}

void OccupancyGrid::CellToWorld(const CellIndex& c, double* x, double* y) const {
  *x = origin_x_m_ + (c.col + 0.5) * resolution_m_;
  *y = origin_y_m_ + (c.row + 0.5) * resolution_m_;
}

}  // namespace strnav::planning
