// The occupancy grid that planning owns (and estimation later matches scans
// against and writes when it builds maps). Row-major cells, row 0 at the origin's y.
//
// Frames: the grid's origin (x0, y0, yaw) is the world pose of cell (0, 0)'s outer
// corner, as in ROS map_server; in the grid's own frame cell (col, row) covers
//   [col * res, (col + 1) * res) x [row * res, (row + 1) * res),
// and world = (x0, y0) + R(yaw) * grid-frame point. Most maps have yaw 0.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace strnav::planning {

enum class Cell : std::uint8_t { kFree = 0, kOccupied = 100, kUnknown = 255 };

struct CellIndex {
  int col = 0;
  int row = 0;
  bool operator==(const CellIndex& o) const { return col == o.col && row == o.row; }
};

class OccupancyGrid {
 public:
  OccupancyGrid() = default;
  /// width x height cells of `resolution_m`, all `fill`. Throws std::invalid_argument
  /// for a non-positive size or resolution (naming the value).
  OccupancyGrid(int width, int height, double resolution_m, double origin_x_m, double origin_y_m,
                Cell fill = Cell::kFree, double origin_yaw_rad = 0.0);

  int width() const { return width_; }
  int height() const { return height_; }
  double resolution_m() const { return resolution_m_; }
  double origin_x_m() const { return origin_x_m_; }
  double origin_y_m() const { return origin_y_m_; }
  double origin_yaw_rad() const { return origin_yaw_rad_; }

  bool Contains(const CellIndex& c) const {
    return c.col >= 0 && c.row >= 0 && c.col < width_ && c.row < height_;
  }
  Cell at(const CellIndex& c) const { return cells_[Index(c)]; }
  void set(const CellIndex& c, Cell v) { cells_[Index(c)] = v; }
  /// Occupied or unknown (what a planner must not enter); outside the map counts too.
  bool IsBlocked(const CellIndex& c) const { return !Contains(c) || at(c) != Cell::kFree; }

  /// The cell containing the world point, or nullopt outside the grid.
  std::optional<CellIndex> WorldToCell(double x_m, double y_m) const;
  /// The world coordinates of a cell's centre.
  void CellToWorld(const CellIndex& c, double* x_m, double* y_m) const;

  const std::vector<Cell>& cells() const { return cells_; }

 private:
  size_t Index(const CellIndex& c) const {
    return static_cast<size_t>(c.row) * static_cast<size_t>(width_) + static_cast<size_t>(c.col);
  }
  int width_ = 0, height_ = 0;
  double resolution_m_ = 1.0, origin_x_m_ = 0.0, origin_y_m_ = 0.0, origin_yaw_rad_ = 0.0;
  double cos_yaw_ = 1.0, sin_yaw_ = 0.0;
  std::vector<Cell> cells_;
};

}  // namespace strnav::planning
