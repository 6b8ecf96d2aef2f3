#include "strnav/vehicle/ackermann.h"

#include <algorithm>
#include <cmath>

namespace strnav::vehicle {

namespace {
double ClampSteer(const AckermannParams& p, double delta) {
  return std::clamp(delta, -p.max_steer_rad, p.max_steer_rad);
}
}  // namespace

double SteeringFromYawRate(const AckermannParams& p, double v, double omega, double last_delta) {
  if (!std::isfinite(v) || !std::isfinite(omega) || std::abs(v) < p.min_speed_for_steer_mps) {
    return ClampSteer(p, std::isfinite(last_delta) ? last_delta : 0.0);
  }
  return ClampSteer(p, std::atan(omega * p.wheelbase_m / v));
}

double YawRateFromSteering(const AckermannParams& p, double v, double delta) {
  return v * std::tan(ClampSteer(p, delta)) / p.wheelbase_m;
}

// |v| tan(delta_max) / L in this order (not |v| MaxCurvature(p)): the closed loops'
// figures depend on these bits.
double MaxYawRate(const AckermannParams& p, double v) {
  return std::abs(v) * std::tan(p.max_steer_rad) / p.wheelbase_m;
}

double MaxCurvature(const AckermannParams& p) { return std::tan(p.max_steer_rad) / p.wheelbase_m; }

}  // namespace strnav::vehicle
