// Ackermann (kinematic bicycle) conversions between the controllers' inputs
// (v, omega) and the actuators' (v, delta), rear-axle reference point:
//   omega = v tan(delta) / L,   delta = atan(omega L / v)   (STR Robot paper, Sec. III-C)
#pragma once

namespace strnav::vehicle {

struct AckermannParams {
  double wheelbase_m = 0.65;    ///< L, rear to front axle
  double max_steer_rad = 0.52;  ///< |delta| bound
  double max_speed_mps = 2.0;   ///< |v| bound
  /// Below this |v| the steering angle is not determined by omega (see below).
  double min_speed_for_steer_mps = 1e-3;
};

/// delta = atan(omega L / v), clamped to +-max_steer_rad.
/// Near standstill (|v| < min_speed_for_steer_mps) omega says nothing about delta
/// (any delta gives omega = 0 at v = 0), so the function returns `last_delta`
/// clamped to the bounds: the wheels hold their angle instead of snapping, and the
/// result is never NaN. Reversing (v < 0) uses the same formula, so the sign of delta
/// follows the sign of omega / v.
double SteeringFromYawRate(const AckermannParams& p, double v_mps, double omega_radps,
                           double last_delta_rad = 0.0);

/// omega = v tan(delta) / L, with delta clamped to +-max_steer_rad.
double YawRateFromSteering(const AckermannParams& p, double v_mps, double delta_rad);

/// The largest |omega| reachable at speed v: |v| tan(max_steer_rad) / L.
double MaxYawRate(const AckermannParams& p, double v_mps);

/// The largest path curvature |kappa| = tan(max_steer_rad) / L (1/m): the inverse of the
/// minimum turning radius.
double MaxCurvature(const AckermannParams& p);

}  // namespace strnav::vehicle
