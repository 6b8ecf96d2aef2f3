// Reading and writing occupancy maps.
//
// ROS map_server (YAML + PGM/PNG image), all keys: image, resolution, origin [x, y,
// yaw], negate, occupied_thresh, free_thresh, mode (trinary | scale | raw). As in
// map_server, a pixel p (0-255, averaged over colour channels) has occupancy
// probability (255 - p) / 255 (p / 255 with negate); above occupied_thresh it is
// occupied, below free_thresh free, otherwise unknown. Image row 0 is the top of
// the map: grid row 0 (at the origin) is the image's last row. The origin yaw is
// kept in the grid (see occupancy_grid.h). Modes scale and raw are accepted and read
// with the same thresholds on p (strnav grids are ternary).
//
// MovingAI `.map` (Sturtevant 2012): `type octile`, `height H`, `width W`, `map`,
// then H rows of W characters; `.`, `G`, `S` are passable, everything else blocked.
// CRLF line endings are accepted. The grid has resolution 1 and origin (0, 0), and
// grid cell (col, row) is the file's (x, y) = (col, row) with no flip, so MovingAI
// coordinates index the grid directly.
//
// Every error throws std::runtime_error naming the file and the key or line.
#pragma once

#include <string>
#include <vector>

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {

/// Loads a map_server YAML file and the image it names (relative to the YAML's folder).
OccupancyGrid LoadRosMap(const std::string& yaml_path);

/// Writes `yaml_path` and an 8-bit image next to it (same stem, `image_format` "pgm"
/// or "png"): free 254, occupied 0,
/// unknown 205 (p = 0.196, between free_thresh 0.19 and occupied_thresh 0.65). Atomic: temporary
/// names then rename, so a failure leaves neither file half-written.
void SaveRosMap(const std::string& yaml_path, const OccupancyGrid& grid,
                const std::string& image_format = "pgm");

OccupancyGrid LoadMovingAiMap(const std::string& path);

/// One line of a MovingAI `.scen` file.
struct MovingAiScenario {
  int bucket = 0;
  std::string map;
  int width = 0, height = 0;
  int start_x = 0, start_y = 0, goal_x = 0, goal_y = 0;
  double optimal_length = 0.0;
};

/// Reads a `.scen` file (`version 1` header). Errors name the file and line.
std::vector<MovingAiScenario> LoadMovingAiScenarios(const std::string& path);

}  // namespace strnav::planning
