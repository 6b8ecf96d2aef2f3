// Hybrid A* for an Ackermann vehicle (D. Dolgov, S. Thrun, M. Montemerlo, J. Diebel,
// "Practical search techniques in path planning for autonomous driving", STAIR 2008):
// the one search of strnav that plans with the car's kinematics, forward and reverse.
// The navigator's manoeuvres (maneuver.h, PlanManeuver) and `strnav plan --planner
// hybrid` both run it.
//
// States are continuous rear-axle poses (x, y, yaw); the lattice bins them at
// xy_resolution_m and yaw_resolution_rad, and a bin is expanded once. An expansion drives
// motion primitives of primitive_m metres, forward and reverse at steer_levels steering
// angles from -max_steer to +max_steer (the kinematic bicycle, exact arcs of curvature
// tan(steer) / wheelbase, so at most tan(max_steer) / wheelbase), checking the body with
// the collision test every check_step_m. A primitive that reaches the goal tolerance
// (goal_position_tol_m, goal_yaw_tol_rad) ends the search there.
//
// Cost g: length, reverse length times reverse_weight, switch_cost_m per change of gear
// (a start in reverse counts as one), steer_cost_m per metre at full lock (in proportion
// to |steer| / max_steer), steer_change_cost_m per full-lock change of steering between
// primitives.
//
// Heuristic: the Euclidean distance to the goal, or (heuristic reeds_shepp) the larger
// of it and the length of the shortest Reeds-Shepp path to the goal pose without
// obstacles (reeds_shepp.h, at the turning radius wheelbase / tan(max_steer)); and, when
// the caller passes an ObstacleDistance, the larger of that and the 2-D distance to the
// goal around the obstacles (Dolgov's two heuristics). The Reeds-Shepp term is
// admissible for the cost above to the exact goal pose (the goal tolerance lets a path
// end short of it); the grid distance is 8-connected and can exceed the true distance
// by up to 8 %; and a free Reeds-Shepp shot is taken when found, not when it is the
// cheapest way on: the result is feasible and near-optimal, not optimal. A state whose
// grid distance is infinite (walled off from the goal) is never queued.
//
// Analytic expansion: every analytic_every-th expansion (0: never) tries the shortest
// Reeds-Shepp path from the expanded state to the goal pose, sampled every check_step_m
// and checked with the collision test; a free one ends the search, exactly at the goal.
//
// Weighted: f = g + heuristic_weight h. Above 1 the search is no longer optimal on its
// lattice (the cost found is within that factor of the best) and expands far fewer
// states on long routes through narrow passages.
//
// Limits: max_expansions, time_limit_s (0: none; a time limit makes the outcome depend
// on the machine) and max_length_m (states whose cost exceeds it times reverse_weight are
// dropped). Otherwise the search is deterministic.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "strnav/common/params.h"
#include "strnav/planning/occupancy_grid.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/models.h"

namespace strnav::planning {

enum class HybridHeuristic { kEuclidean, kReedsShepp };

struct HybridAStarOptions {
  double primitive_m = 0.6;          ///< arc length of one motion primitive
  double check_step_m = 0.1;         ///< collision checks along a primitive
  int steer_levels = 3;              ///< odd >= 3: -max .. 0 .. +max, equally spaced
  double reverse_weight = 1.5;       ///< cost factor on reverse length
  double switch_cost_m = 1.0;        ///< cost of a change of gear
  double steer_cost_m = 0.0;         ///< cost per metre driven at full lock
  double steer_change_cost_m = 0.0;  ///< cost of a change of steering from -max to 0 (or 0 to max)
  double xy_resolution_m = 0.2;      ///< lattice bins
  double yaw_resolution_rad = 0.0873;  ///< 5 degrees
  double goal_position_tol_m = 0.3;
  double goal_yaw_tol_rad = 0.2;
  HybridHeuristic heuristic = HybridHeuristic::kEuclidean;
  double heuristic_weight = 1.0;  ///< f = g + weight * h; > 1 trades cost for expansions
  int analytic_every = 0;         ///< Reeds-Shepp shot every n-th expansion; 0: never
  int max_expansions = 30000;     ///< -> status expansion_limit beyond
  double time_limit_s = 0.0;      ///< -> status time_limit beyond; 0: no limit
  double max_length_m = 40.0;     ///< paths longer than this are not searched

  /// The options of `strnav plan --planner hybrid`: the Reeds-Shepp heuristic weighted
  /// 1.5, a shot every 5th expansion, 5 steering levels, steering costs, 200000
  /// expansions, paths up to 500 m.
  static HybridAStarOptions Planner();
  /// Planner() towards a goal position in any heading (goal_yaw_tol_rad pi) with the
  /// Euclidean heuristic (the Reeds-Shepp one aims at one heading and over-estimates).
  static HybridAStarOptions AnyHeadingPlanner();
};

/// Its keys, units and ranges (`strnav config describe maneuver`; the struct's
/// initializers are the defaults).
const params::Schema<HybridAStarOptions>& HybridAStarOptionsSchema();

enum class HybridStatus { kFound, kNoPath, kExpansionLimit, kTimeLimit, kInvalidInput };
/// "found", "no_path", "expansion_limit", "time_limit", "invalid_input".
const char* ToString(HybridStatus status);

/// One stretch driven in one gear: poses (rear axle) every check_step_m or less,
/// first = the previous stretch's last pose (or the start).
struct MotionSegment {
  bool reverse = false;
  std::vector<vehicle::Pose2> poses;
  double length_m() const;  ///< sum of the chords between the poses
};

struct HybridAStarResult {
  bool found = false;
  HybridStatus status = HybridStatus::kNoPath;
  /// Consecutive, alternating gear; none when the start is within the goal tolerance.
  std::vector<MotionSegment> segments;
  double length_m = 0.0;  ///< of the segments
  int gear_changes = 0;
  int expansions = 0;
  bool analytic = false;  ///< ended by a Reeds-Shepp shot (exactly at the goal)
  double time_s = 0.0;
  std::string message;  ///< why not found
};

/// The 2-D heuristic: distances (m) to the goal around the obstacles, by Dijkstra from
/// the goal's cell over the free cells of a grid, 8-connected, steps the distances between
/// cell centres (the diagonal as 99/70 of a cell). Cost: O(cells) at construction (a
/// bucket queue on integer step costs).
class ObstacleDistance {
 public:
  /// `free_space`: where the rear axle may be (ReferencePointSpace). A goal cell that is
  /// blocked or outside still seeds the search (it is reachable from its neighbours).
  /// `cell_m` > the grid's resolution runs the search on coarser cells of about that
  /// size (a whole number of the grid's), each free where one of its cells is: a lower
  /// bound of the fine distance, for a fraction of the cost. Throws
  /// std::invalid_argument for a cell_m that is negative or not finite.
  ObstacleDistance(const OccupancyGrid& free_space, double goal_x_m, double goal_y_m,
                   double cell_m = 0.0);
  /// The distance at the cell of (x, y) less one cell (a lower bound for any point in
  /// it), >= 0; infinity outside the grid or where the goal cannot be reached.
  double At(double x_m, double y_m) const;

 private:
  OccupancyGrid grid_;
  std::vector<float> dist_;
};

/// The vehicle body as circles on its axis.
struct CircleFootprint {
  std::vector<double> offsets_m;  ///< circle centres ahead of the rear axle (< 0: behind)
  double radius_m = 0.45;
  /// One circle of `radius_m` at half the wheelbase ahead of the rear axle (the
  /// navigator's body model).
  static CircleFootprint Disc(const vehicle::AckermannParams& vehicle, double radius_m);
};

/// A collision test for PlanHybridAStar: true where a circle of the footprint may touch
/// an occupied or unknown cell of `raw`, or leaves the map. It reads the distance field of
/// `raw` (computed once here) conservatively: a circle collides where the field at its
/// centre's cell, less the cell's diagonal, is below the radius. Throws
/// std::invalid_argument for a footprint without circles or a radius out of (0, 100] m.
std::function<bool(const vehicle::Pose2&)> FootprintCollisionTest(const OccupancyGrid& raw,
                                                                  const CircleFootprint& fp);

/// The grid where the rear axle of a collision-free footprint can lie: `raw` inflated by
/// the largest radius - |offset| over the circles (the rear axle is that far inside a
/// free circle), less one cell. The free space of ObstacleDistance.
OccupancyGrid ReferencePointSpace(const OccupancyGrid& raw, const CircleFootprint& fp);

/// Plans from `start` to `goal` (rear-axle poses). `in_collision(pose)` is true where
/// the body at that pose touches an obstacle (or leaves the map). The start itself is
/// not checked (the vehicle may stand in a tight spot; the search drives it out).
/// `obstacle_distance` (may be null) adds the 2-D heuristic; it must be built for this
/// goal. Options out of range throw std::invalid_argument naming the key; a start or
/// goal that is not finite is status invalid_input.
HybridAStarResult PlanHybridAStar(const vehicle::Pose2& start, const vehicle::Pose2& goal,
                                  const vehicle::AckermannParams& vehicle,
                                  const std::function<bool(const vehicle::Pose2&)>& in_collision,
                                  const HybridAStarOptions& options = {},
                                  const ObstacleDistance* obstacle_distance = nullptr);

}  // namespace strnav::planning
