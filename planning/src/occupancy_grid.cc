#include "strnav/planning/occupancy_grid.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "strnav/common/params.h"

namespace strnav::planning {

OccupancyGrid::OccupancyGrid(int width, int height, double resolution_m, double origin_x_m,
                             double origin_y_m, Cell fill, double origin_yaw_rad)
    : width_(width),
      height_(height),
      resolution_m_(resolution_m),
      origin_x_m_(origin_x_m),
      origin_y_m_(origin_y_m),
      origin_yaw_rad_(origin_yaw_rad),
      cos_yaw_(std::cos(origin_yaw_rad)),
      sin_yaw_(std::sin(origin_yaw_rad)) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("OccupancyGrid: size " + std::to_string(width) + "x" +
                                std::to_string(height) + " must be positive");
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("OccupancyGrid: resolution_m = " + params::Shortest(resolution_m) +
                                " must be finite and > 0");
  }
  if (!std::isfinite(origin_x_m) || !std::isfinite(origin_y_m) || !std::isfinite(origin_yaw_rad)) {
    throw std::invalid_argument("OccupancyGrid: origin must be finite");
  }
  cells_.assign(static_cast<size_t>(width) * static_cast<size_t>(height), fill);
}

std::optional<CellIndex> OccupancyGrid::WorldToCell(double x, double y) const {
  const double dx = x - origin_x_m_, dy = y - origin_y_m_;
  const double fc = std::floor((cos_yaw_ * dx + sin_yaw_ * dy) / resolution_m_);
  const double fr = std::floor((-sin_yaw_ * dx + cos_yaw_ * dy) / resolution_m_);
  if (!(fc >= 0 && fr >= 0 && fc < width_ && fr < height_)) return std::nullopt;  // NaN too
  return CellIndex{static_cast<int>(fc), static_cast<int>(fr)};
}

void OccupancyGrid::CellToWorld(const CellIndex& c, double* x, double* y) const {
  const double gx = (c.col + 0.5) * resolution_m_, gy = (c.row + 0.5) * resolution_m_;
  *x = origin_x_m_ + cos_yaw_ * gx - sin_yaw_ * gy;
  *y = origin_y_m_ + sin_yaw_ * gx + cos_yaw_ * gy;
}

}  // namespace strnav::planning
