// The simulated vehicle ("plant") and the simulation profiles.
//
// A profile says how far the simulated robot departs from the controller's model:
//   ideal      the exact kinematic bicycle, no actuator dynamics, no delay, the true
//              pose fed back; speed and steering take a command within one step, so a
//              speed step dv is an acceleration dv / dt over that step (PlantState,
//              and the simulated IMU: 300 m/s^2 for 0 -> 1.5 m/s at 200 Hz), the
//              true acceleration of this plant, not an artefact;
//   realistic  fixed by docs/benchmarks.md (B3): steering lag 0.15 s and
//              rate limit 1.0 rad/s, speed lag 0.4 s and acceleration limit
//              1.5 m/s^2, command delay 0.1 s, plant wheelbase 5 % longer than the
//              controller's, steering offset 0.01 rad, the dynamic bicycle (50 kg,
//              2.8 kg m^2, 800 N/rad per axle), and the pose fed back with Gaussian
//              noise (0.02 m, 0.5 deg) where no estimator runs in the loop.
// Both ship as data/configs/profile_<name>.yaml and are built in (IdealProfile(),
// RealisticProfile(); a test checks they equal the files).
#pragma once

#include <string>

#include "strnav/common/params.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/models.h"

namespace strnav::vehicle {

enum class PlantModel { kKinematic, kDynamic };

struct PlantParams {
  PlantModel model = PlantModel::kKinematic;
  /// Plant wheelbase = scale x the controller's (nominal) wheelbase (mismatch).
  double wheelbase_scale = 1.0;
  /// Lags, limits and offset; `delay_steps` is ignored here, see delay_s.
  ActuatorParams actuators;
  /// Pure command delay in seconds, rounded to whole simulation steps.
  double delay_s = 0.0;
  /// Mass, inertia and tyres; its wheelbase is set from the nominal one x scale and
  /// the centre of mass midway between the axles ("axles at the wheelbase ends").
  DynamicBicycleParams dynamics;
};

/// What the controller is told about the pose.
struct FeedbackParams {
  enum class Source { kTruth, kNoisyTruth } source = Source::kTruth;
  double position_sigma_m = 0.0;  ///< per axis, Gaussian, independent per sample
  double yaw_sigma_rad = 0.0;
};

struct Profile {
  std::string name = "ideal";
  PlantParams plant;
  FeedbackParams feedback;
};

Profile IdealProfile();
Profile RealisticProfile();

/// The keys of a profile YAML (`strnav config describe profile`): name, plant: {...},
/// feedback: {...}.
const params::Schema<Profile>& ProfileSchema();
const params::Schema<PlantParams>& PlantParamsSchema();
const params::Schema<FeedbackParams>& FeedbackParamsSchema();
/// Reads a profile YAML (ProfileSchema). Missing keys take the ideal values; unknown
/// keys, NaN or out-of-range values throw std::runtime_error "file:line: key: what".
Profile LoadProfile(const std::string& path);

/// The steady-state slip coefficient k of the plant, for the controllers' slip model
/// (ControllerConfig::slip_coefficient_s2pm): with linear tyres the rear axle carries
/// the lateral force m a_y l_f / L, so its slip angle is m l_f / (L C_r) * v omega
/// (a_y = v omega): k = m l_f / (L C_r) in s^2/m; 0 for the kinematic model.
double SteadyStateSlipCoefficient(const PlantParams& params, const AckermannParams& nominal);

/// The true state of the plant.
struct PlantState {
  double t_s = 0.0;
  Pose2 pose;                       ///< rear-axle pose, world frame
  double v_mps = 0.0;               ///< actual speed along the body x axis (rear axle)
  double steer_rad = 0.0;           ///< actual road-wheel angle (offset included)
  double yaw_rate_radps = 0.0;      ///< body yaw rate
  double lateral_velocity_mps = 0;  ///< body-frame lateral velocity at the rear axle (slip)
  /// Body-frame acceleration of the rear-axle point (x forward, y left), without
  /// gravity: what an accelerometer there reads minus gravity.
  double accel_x_mps2 = 0.0, accel_y_mps2 = 0.0;
};

/// The plant: actuators + kinematic or dynamic bicycle, advanced by a fixed step.
/// Deterministic; no allocation per step.
class Plant {
 public:
  /// `nominal`: the controller's vehicle (wheelbase, bounds); `dt_s`: the step.
  /// Throws std::invalid_argument for dt_s <= 0.
  Plant(const PlantParams& params, const AckermannParams& nominal, double dt_s);
  void Reset(const Pose2& pose, double v_mps = 0.0, double steer_rad = 0.0);
  /// Applies the command (v, delta) for one step (through the actuators).
  void Step(double cmd_v_mps, double cmd_delta_rad);
  const PlantState& state() const { return s_; }
  double dt_s() const { return dt_; }
  /// The plant's own geometry (wheelbase after the mismatch).
  const AckermannParams& geometry() const { return geometry_; }

 private:
  PlantParams p_;
  AckermannParams geometry_;
  double dt_;
  Actuators actuators_;
  DynamicBicycle dynamic_;
  PlantState s_;
};

}  // namespace strnav::vehicle
