// Reading and writing occupancy maps.
//
// ROS map_server and Nav2 map YAML (+ PGM/PNG image), every key they read: image,
// resolution, origin [x, y, yaw], negate (0/1 or a boolean), occupied_thresh,
// free_thresh, mode (trinary | scale | raw). Other keys (Nav2 maps carry `map_type`,
// for one) are ignored with one warning naming them, as map_server ignores them;
// a known key with a bad value is an error naming the file, line and key. A pixel p
// (0-255, averaged over the colour channels) has occupancy (255 - p) / 255 (p / 255
// with negate):
// - trinary (the default): above occupied_thresh occupied, below free_thresh free,
//   otherwise unknown; alpha is not read.
// - scale: the same thresholds; a fully transparent pixel (alpha 0) is unknown, and
//   values between the thresholds (which map_server scales to 1-99) are unknown in
//   strnav's ternary grid.
// - raw: p itself is the occupancy in percent (0-100; above 100 unknown), thresholded
//   as above; negate is not applied (as in map_server).
// Image row 0 is the top of the map: grid row 0 (at the origin) is the image's last
// row. The origin yaw is kept in the grid (see occupancy_grid.h). Images of more than
// kMaxMapCells pixels are refused before they are decoded.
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

/// The largest map read or made: 10^8 cells (a 500 m square at 0.05 m).
inline constexpr long long kMaxMapCells = 100000000;

/// Loads a map_server YAML file and the image it names (relative to the YAML's folder).
/// The warning about ignored keys goes to `warnings` if given, else to stderr.
OccupancyGrid LoadRosMap(const std::string& yaml_path,
                         std::vector<std::string>* warnings = nullptr);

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

/// Reads a `.scen` file (`version 1` header, at least one scenario). Errors name the file
/// and line: a line without its nine fields, a map size outside 1 to 100000 cells a side,
/// a start or goal outside that size, an optimal length outside [0, W H sqrt 2].
std::vector<MovingAiScenario> LoadMovingAiScenarios(const std::string& path);

}  // namespace strnav::planning
