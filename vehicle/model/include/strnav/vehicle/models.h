// Vehicle models for the simulator and the controllers: the Ackermann kinematic
// bicycle (rear-axle reference), actuator dynamics (steering and speed lag, rate and
// acceleration limits, a pure command delay, a steering offset), and a dynamic
// bicycle with linear tyres for the realistic profile.
//
// Frames: the pose (x, y, yaw) is that of the rear-axle midpoint in the world frame;
// v is the speed along the vehicle's x axis at that point.
#pragma once

#include <deque>

#include "strnav/vehicle/ackermann.h"

namespace strnav::vehicle {

struct Pose2 {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;  ///< yaw unwrapped (not reduced to (-pi, pi])
};

/// The kinematic bicycle  x' = v cos(yaw), y' = v sin(yaw), yaw' = v tan(delta) / L,
/// integrated exactly for inputs held constant over dt (a circular arc of radius
/// L / tan(delta), or a straight segment). delta is clamped to +-max_steer_rad.
Pose2 KinematicStep(const AckermannParams& p, const Pose2& pose, double v_mps, double delta_rad,
                    double dt_s);

// ---- actuators ---------------------------------------------------------------

struct ActuatorParams {
  double steer_tau_s = 0.0;             ///< first-order lag of the steering (0: none)
  double steer_rate_limit_radps = 0.0;  ///< |d delta/dt| bound (0: none)
  double max_steer_rad = 0.52;
  double steer_offset_rad = 0.0;  ///< added to the actual angle (a miscalibration)
  /// Actuator gains (miscalibrations): the actuators aim at gain x command.
  double steer_gain = 1.0;
  double speed_gain = 1.0;
  double speed_tau_s = 0.0;     ///< first-order lag of the speed (0: none)
  double max_accel_mps2 = 0.0;  ///< |dv/dt| bound (0: none)
  double max_speed_mps = 2.0;
  int delay_steps = 0;  ///< commands act this many steps late
};

/// Turns commanded (v, delta) into the actual ones, one fixed step at a time. The
/// delay line starts filled with zero commands. Deterministic; no allocation per step
/// after construction.
class Actuators {
 public:
  explicit Actuators(const ActuatorParams& params);
  void Reset(double v_mps = 0.0, double delta_rad = 0.0);
  /// Advances by dt with the new command; returns nothing, read speed()/steer().
  void Step(double cmd_v_mps, double cmd_delta_rad, double dt_s);
  double speed_mps() const { return v_; }
  /// The actual road-wheel angle, offset included, within +-max_steer_rad.
  double steer_rad() const;
  const ActuatorParams& params() const { return p_; }

 private:
  ActuatorParams p_;
  std::deque<std::pair<double, double>> queue_;
  double v_ = 0.0, delta_ = 0.0;
};

// ---- dynamic bicycle ------------------------------------------------------------

struct DynamicBicycleParams {
  double wheelbase_m = 0.65;
  double mass_kg = 50.0;
  double yaw_inertia_kgm2 = 2.8;
  /// Centre of mass from the rear axle (the axles are at the wheelbase's ends; the
  /// default puts the mass midway).
  double cog_from_rear_m = 0.325;
  double cornering_stiffness_front_npr = 800.0;  ///< N/rad, per axle
  double cornering_stiffness_rear_npr = 800.0;
  /// Below this speed the tyre model is singular; the model follows the kinematic
  /// bicycle there (blended linearly up to twice this speed).
  double kinematic_below_mps = 0.3;
  double max_substep_s = 0.002;  ///< RK4 substeps
};

/// Planar single-track model with linear tyres: slip angles
///   alpha_f = delta - atan((v_y + l_f r) / v_x),  alpha_r = -atan((v_y - l_r r) / v_x),
/// lateral forces F = C alpha, and
///   m (v_y' + v_x r) = F_f cos(delta) + F_r,   I_z r' = l_f F_f cos(delta) - l_r F_r,
/// with v_x imposed by the speed actuator (longitudinal dynamics are the actuator's).
/// The lateral slip grows with speed and curvature. Pose reported at the rear axle.
class DynamicBicycle {
 public:
  explicit DynamicBicycle(const DynamicBicycleParams& params);
  void Reset(const Pose2& rear_axle_pose);
  void Step(double v_mps, double delta_rad, double dt_s);
  Pose2 pose() const;                                    ///< rear-axle pose
  double lateral_velocity_mps() const { return s_[3]; }  ///< at the centre of mass
  double yaw_rate_radps() const { return s_[4]; }
  /// Side-slip angle at the centre of mass, atan(v_y / v_x).
  double side_slip_rad() const;

 private:
  void Derivatives(const double s[5], double vx, double delta, double out[5]) const;
  DynamicBicycleParams p_;
  // x, y of the centre of mass, yaw, v_y, r
  double s_[5] = {0, 0, 0, 0, 0};
  double vx_ = 0.0;
};

}  // namespace strnav::vehicle
