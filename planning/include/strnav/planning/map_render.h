// Drawings onto a map image (OpenCV): paths, points and labels over the grid, for
// the figures a person would rather look at. Charts with axes go through gnuplot.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {

struct MapPolyline {
  std::vector<Eigen::Vector2d> points_m;
  std::array<unsigned char, 3> rgb = {220, 30, 30};
  int thickness_px = 2;
  std::string label;  ///< drawn in a legend box at the top left when not empty
};

/// Writes a PNG of the grid (free white, occupied black, unknown grey; `inflated`
/// cells, when given, light grey) with the polylines on top, upscaled by
/// `scale` (>= 1). Start and end of each polyline are marked. Atomic write; throws
/// std::runtime_error naming the path.
void RenderMapPng(const std::string& png_path, const OccupancyGrid& grid,
                  const std::vector<MapPolyline>& lines, const OccupancyGrid* inflated = nullptr,
                  int scale = 1);

}  // namespace strnav::planning
