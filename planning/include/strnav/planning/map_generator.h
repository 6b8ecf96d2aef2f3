// Generated maps for planning and navigation suites: kinds of places an Ackermann
// robot drives in, each drawn at random from a seed (std::mt19937, the same map for
// the same seed, kind, size and resolution on every platform's libstdc++).
//
// - office: an outer wall, corridors 1.2-2.5 m wide (a spine along the map and one to
//   three cross corridors), rooms 3-6 m wide off them behind 0.15 m walls, one door
//   of 0.8-1.2 m per room into a corridor (some rooms a second), desks and round tables
//   in the rooms (never in front of a door).
// - maze: a perfect maze (depth-first, from the seed) of passages 1.2-2.0 m wide between
//   0.2 m walls, with a tenth of the inner walls removed so that routes have
//   alternatives; narrow passages and tight turns.
// - parking: a lot with aisles 3.5-5 m wide between double rows of stalls; each stall
//   holds a parked car (1.8 x 4.2 m, slightly off-centre) with probability 0.5-0.9;
//   pillars between the rows, a kerb round the lot.
// - open: an open field with 25-70 scattered obstacles (discs of 0.2-1 m radius and
//   rotated boxes of 0.4-3 m).
// Every map has a boundary wall; free space is kFree and obstacles kOccupied (no
// unknown cells). The origin is (0, 0) with yaw 0.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "strnav/planning/occupancy_grid.h"

namespace strnav::planning {

enum class MapKind { kOffice, kMaze, kParking, kOpen };

/// "office", "maze", "parking", "open".
std::string ToString(MapKind kind);
/// The kind of a name above, or nullopt.
std::optional<MapKind> ParseMapKind(const std::string& name);
/// Every kind, in the order above.
std::vector<MapKind> AllMapKinds();

struct GeneratedMapOptions {
  MapKind kind = MapKind::kOffice;
  unsigned seed = 1;
  double resolution_m = 0.05;  ///< [0.01, 1] m per cell
  /// Size of the map (m), [10, 500]; 0 takes the kind's default: office 40 x 30,
  /// maze 15 x 15, parking 40 x 30, open 40 x 40.
  double width_m = 0.0;
  double height_m = 0.0;
};

/// A map of square cells (a MovingAI grid, say) as a grid of `resolution_m` per cell
/// where each of its cells covers `cell_size_m` metres: a new cell takes the value of
/// the source cell under its centre. Cropped to at most max_width x max_height cells
/// (from the origin). Throws std::invalid_argument for sizes <= 0 or above
/// kMaxMapCells.
OccupancyGrid ResampleMap(const OccupancyGrid& source, double cell_size_m, double resolution_m,
                          int max_width, int max_height);

/// The map of a kind and seed. Throws std::invalid_argument naming the option when the
/// resolution or size is outside its range or the map would exceed kMaxMapCells.
OccupancyGrid GenerateMap(const GeneratedMapOptions& options);

}  // namespace strnav::planning
