#include "strnav/vehicle/plant.h"

#include <cmath>
#include <stdexcept>

#include "strnav/common/yaml_reader.h"
#include "strnav/vehicle/profile_yaml.h"

namespace strnav::vehicle {

Profile IdealProfile() { return Profile{}; }

Profile RealisticProfile() {
  Profile p;
  p.name = "realistic";
  PlantParams& q = p.plant;
  q.model = PlantModel::kDynamic;
  q.wheelbase_scale = 1.05;
  q.actuators.steer_tau_s = 0.15;
  q.actuators.steer_rate_limit_radps = 1.0;
  q.actuators.steer_offset_rad = 0.01;
  q.actuators.speed_tau_s = 0.4;
  q.actuators.max_accel_mps2 = 1.5;
  q.delay_s = 0.1;
  q.dynamics.mass_kg = 50.0;
  q.dynamics.yaw_inertia_kgm2 = 2.8;
  q.dynamics.cornering_stiffness_front_npr = 800.0;
  q.dynamics.cornering_stiffness_rear_npr = 800.0;
  p.feedback.source = FeedbackParams::Source::kNoisyTruth;
  p.feedback.position_sigma_m = 0.02;
  p.feedback.yaw_sigma_rad = 0.5 * M_PI / 180.0;
  return p;
}

Profile LoadProfile(const std::string& path) {
  yaml::MapReader r(path, yaml::LoadFile(path));
  Profile p = ReadProfile(r);
  r.Finish();
  return p;
}

Profile ReadProfile(yaml::MapReader& r) {
  const std::string& path = r.file();
  const std::string ctx = r.Name("");
  Profile p;
  p.name = r.String("name", p.name);
  {
    yaml::MapReader q(path, r.Node("plant"), ctx + "plant.");
    PlantParams& pl = p.plant;
    pl.model = q.String("model", "kinematic", {"kinematic", "dynamic"}) == "dynamic"
                   ? PlantModel::kDynamic
                   : PlantModel::kKinematic;
    pl.wheelbase_scale = q.Number("wheelbase_scale", 1.0, 0.5, 2.0);
    ActuatorParams& a = pl.actuators;
    a.steer_tau_s = q.Number("steer_tau_s", 0.0, 0.0, 10.0);
    a.steer_rate_limit_radps = q.Number("steer_rate_limit_radps", 0.0, 0.0, 100.0);
    a.steer_offset_rad = q.Number("steer_offset_rad", 0.0, -0.5, 0.5);
    a.steer_gain = q.Number("steer_gain", 1.0, 0.5, 2.0);
    a.speed_gain = q.Number("speed_gain", 1.0, 0.5, 2.0);
    a.speed_tau_s = q.Number("speed_tau_s", 0.0, 0.0, 10.0);
    a.max_accel_mps2 = q.Number("max_accel_mps2", 0.0, 0.0, 100.0);
    pl.delay_s = q.Number("delay_s", 0.0, 0.0, 5.0);
    DynamicBicycleParams& d = pl.dynamics;
    d.mass_kg = q.Positive("mass_kg", d.mass_kg);
    d.yaw_inertia_kgm2 = q.Positive("yaw_inertia_kgm2", d.yaw_inertia_kgm2);
    d.cornering_stiffness_front_npr =
        q.Positive("cornering_stiffness_front_npr", d.cornering_stiffness_front_npr);
    d.cornering_stiffness_rear_npr =
        q.Positive("cornering_stiffness_rear_npr", d.cornering_stiffness_rear_npr);
    q.Finish();
  }
  {
    yaml::MapReader f(path, r.Node("feedback"), ctx + "feedback.");
    p.feedback.source = f.String("source", "truth", {"truth", "noisy_truth"}) == "noisy_truth"
                            ? FeedbackParams::Source::kNoisyTruth
                            : FeedbackParams::Source::kTruth;
    p.feedback.position_sigma_m = f.Number("position_sigma_m", 0.0, 0.0, 10.0);
    p.feedback.yaw_sigma_rad = f.Number("yaw_sigma_rad", 0.0, 0.0, 1.0);
    f.Finish();
  }
  return p;
}

double SteadyStateSlipCoefficient(const PlantParams& p, const AckermannParams& nominal) {
  if (p.model != PlantModel::kDynamic) return 0.0;
  const double L = nominal.wheelbase_m * p.wheelbase_scale, lf = 0.5 * L;  // CoG midway
  return p.dynamics.mass_kg * lf / (L * p.dynamics.cornering_stiffness_rear_npr);
}

namespace {
ActuatorParams PlantActuators(const PlantParams& p, const AckermannParams& nominal, double dt) {
  ActuatorParams a = p.actuators;
  a.max_steer_rad = nominal.max_steer_rad;
  a.max_speed_mps = nominal.max_speed_mps;
  a.delay_steps = static_cast<int>(std::lround(p.delay_s / dt));
  return a;
}
DynamicBicycleParams PlantDynamics(const PlantParams& p, const AckermannParams& nominal) {
  DynamicBicycleParams d = p.dynamics;
  d.wheelbase_m = nominal.wheelbase_m * p.wheelbase_scale;
  d.cog_from_rear_m = 0.5 * d.wheelbase_m;
  return d;
}
double CheckedStep(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    throw std::invalid_argument("Plant: dt_s must be > 0, got " + std::to_string(dt));
  }
  return dt;
}
}  // namespace

Plant::Plant(const PlantParams& params, const AckermannParams& nominal, double dt_s)
    : p_(params),
      geometry_(nominal),
      dt_(CheckedStep(dt_s)),
      actuators_(PlantActuators(params, nominal, dt_s)),
      dynamic_(PlantDynamics(params, nominal)) {
  geometry_.wheelbase_m = nominal.wheelbase_m * params.wheelbase_scale;
  Reset({});
}

void Plant::Reset(const Pose2& pose, double v, double steer) {
  actuators_.Reset(v, steer);
  dynamic_.Reset(pose);
  s_ = PlantState{};
  s_.pose = pose;
  s_.v_mps = v;
  s_.steer_rad = actuators_.steer_rad();
  s_.yaw_rate_radps = YawRateFromSteering(geometry_, v, s_.steer_rad);
}

void Plant::Step(double cmd_v, double cmd_delta) {
  // World-frame velocity of the rear axle before the step, for the acceleration.
  const double yaw0 = s_.pose.yaw_rad, c0 = std::cos(yaw0), s0 = std::sin(yaw0);
  const double vwx0 = s_.v_mps * c0 - s_.lateral_velocity_mps * s0;
  const double vwy0 = s_.v_mps * s0 + s_.lateral_velocity_mps * c0;

  actuators_.Step(cmd_v, cmd_delta, dt_);
  const double v = actuators_.speed_mps(), delta = actuators_.steer_rad();
  if (p_.model == PlantModel::kKinematic) {
    s_.pose = KinematicStep(geometry_, s_.pose, v, delta, dt_);
    s_.yaw_rate_radps = YawRateFromSteering(geometry_, v, delta);
    s_.lateral_velocity_mps = 0.0;
  } else {
    dynamic_.Step(v, delta, dt_);
    s_.pose = dynamic_.pose();
    s_.yaw_rate_radps = dynamic_.yaw_rate_radps();
    s_.lateral_velocity_mps =
        dynamic_.lateral_velocity_mps() - 0.5 * geometry_.wheelbase_m * s_.yaw_rate_radps;
  }
  s_.v_mps = v;
  s_.steer_rad = delta;
  s_.t_s += dt_;

  const double c1 = std::cos(s_.pose.yaw_rad), s1 = std::sin(s_.pose.yaw_rad);
  const double ax = (v * c1 - s_.lateral_velocity_mps * s1 - vwx0) / dt_;
  const double ay = (v * s1 + s_.lateral_velocity_mps * c1 - vwy0) / dt_;
  // The difference quotient is the acceleration at mid-step: rotate it by that yaw.
  const double ym = 0.5 * (yaw0 + s_.pose.yaw_rad);
  const double cm = std::cos(ym), sm = std::sin(ym);
  s_.accel_x_mps2 = cm * ax + sm * ay;
  s_.accel_y_mps2 = -sm * ax + cm * ay;
}

}  // namespace strnav::vehicle
