#include "strnav/planning/maneuver.h"

namespace strnav::planning {

ManeuverResult PlanManeuver(const vehicle::Pose2& start, const vehicle::Pose2& goal,
                            const vehicle::AckermannParams& vehicle,
                            const std::function<bool(const vehicle::Pose2&)>& in_collision,
                            const ManeuverOptions& options) {
  return PlanHybridAStar(start, goal, vehicle, in_collision, options);
}

}  // namespace strnav::planning
