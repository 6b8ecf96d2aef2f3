// Low-speed manoeuvres with reverse gear for an Ackermann vehicle, from the robot's pose
// to a pose on its route: the Hybrid A* search (hybrid_astar.h) with its options as
// given, the caller's collision test and no 2-D heuristic.
//
// The grid A* plans positions; it cannot turn a car round in a dead end, nor drive it
// out of a corner it stopped in facing a wall. This search does. With the default
// options it drives forward and reverse arcs at full lock and straight lines of
// primitive_m metres, costs length, reverse length times reverse_weight and
// switch_cost_m per change of gear, and is guided by the Euclidean distance to the goal
// position (admissible for the length term); a state within goal_position_tol_m and
// goal_yaw_tol_rad of the goal ends it.
#pragma once

#include <functional>

#include "strnav/common/params.h"
#include "strnav/planning/hybrid_astar.h"
#include "strnav/vehicle/models.h"

namespace strnav::planning {

using ManeuverOptions = HybridAStarOptions;
using ManeuverSegment = MotionSegment;
using ManeuverResult = HybridAStarResult;

/// Its keys, units and ranges (`strnav config describe maneuver`): HybridAStarOptionsSchema.
const params::Schema<ManeuverOptions>& ManeuverOptionsSchema();
/// Throws std::invalid_argument "maneuver: key: what" for options out of range.
void ValidateManeuverOptions(const ManeuverOptions& o);

/// PlanHybridAStar without the 2-D heuristic. `in_collision(pose)` is true where the
/// body at that rear-axle pose touches an obstacle (or leaves the map). The start itself
/// is not checked (the robot may already be in a tight spot; the search drives it out).
/// Curvature bound: tan(max_steer) / wheelbase.
ManeuverResult PlanManeuver(const vehicle::Pose2& start, const vehicle::Pose2& goal,
                            const vehicle::AckermannParams& vehicle,
                            const std::function<bool(const vehicle::Pose2&)>& in_collision,
                            const ManeuverOptions& options = {});

}  // namespace strnav::planning
