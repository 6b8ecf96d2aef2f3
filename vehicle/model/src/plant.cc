#include "strnav/vehicle/plant.h"

#include <cmath>
#include <stdexcept>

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

const params::Schema<PlantParams>& PlantParamsSchema() {
  using P = PlantParams;
  using params::AboveUpTo;
  using params::Between;
  static const params::Schema<P> s =
      params::Schema<P>("plant",
                        "The simulated vehicle: its model and how it departs from the "
                        "controller's (a profile's `plant:` mapping).")
          .Enum("model", &P::model,
                {{PlantModel::kKinematic, "kinematic"}, {PlantModel::kDynamic, "dynamic"}},
                "the kinematic bicycle or the dynamic bicycle with linear tyres")
          .Number("wheelbase_scale", &P::wheelbase_scale, "", Between(0.5, 2.0),
                  "the plant's wheelbase over the controller's")
          .NumberAt(
              "steer_tau_s", [](P& p) -> double& { return p.actuators.steer_tau_s; }, "s",
              Between(0.0, 10.0), "first-order lag of the steering (0: none)")
          .NumberAt(
              "steer_rate_limit_radps",
              [](P& p) -> double& { return p.actuators.steer_rate_limit_radps; }, "rad/s",
              Between(0.0, 100.0), "|d delta / dt| bound (0: none)")
          .NumberAt(
              "steer_offset_rad", [](P& p) -> double& { return p.actuators.steer_offset_rad; },
              "rad", Between(-0.5, 0.5), "added to the actual steering angle (miscalibration)")
          .NumberAt(
              "steer_gain", [](P& p) -> double& { return p.actuators.steer_gain; }, "",
              Between(0.5, 2.0), "the steering aims at gain x command")
          .NumberAt(
              "speed_gain", [](P& p) -> double& { return p.actuators.speed_gain; }, "",
              Between(0.5, 2.0), "the speed aims at gain x command")
          .NumberAt(
              "speed_tau_s", [](P& p) -> double& { return p.actuators.speed_tau_s; }, "s",
              Between(0.0, 10.0), "first-order lag of the speed (0: none)")
          .NumberAt(
              "max_accel_mps2", [](P& p) -> double& { return p.actuators.max_accel_mps2; }, "m/s^2",
              Between(0.0, 100.0), "|dv / dt| bound (0: none)")
          .Number("delay_s", &P::delay_s, "s", Between(0.0, 5.0),
                  "pure command delay (whole simulation steps)")
          .NumberAt(
              "mass_kg", [](P& p) -> double& { return p.dynamics.mass_kg; }, "kg",
              AboveUpTo(0.0, 1e4), "dynamic model: mass")
          .NumberAt(
              "yaw_inertia_kgm2", [](P& p) -> double& { return p.dynamics.yaw_inertia_kgm2; },
              "kg m^2", AboveUpTo(0.0, 1e5), "dynamic model: yaw inertia")
          .NumberAt(
              "cornering_stiffness_front_npr",
              [](P& p) -> double& { return p.dynamics.cornering_stiffness_front_npr; }, "N/rad",
              AboveUpTo(0.0, 1e6), "dynamic model: front axle's cornering stiffness")
          .NumberAt(
              "cornering_stiffness_rear_npr",
              [](P& p) -> double& { return p.dynamics.cornering_stiffness_rear_npr; }, "N/rad",
              AboveUpTo(0.0, 1e6), "dynamic model: rear axle's cornering stiffness");
  return s;
}

const params::Schema<FeedbackParams>& FeedbackParamsSchema() {
  using F = FeedbackParams;
  static const params::Schema<F> s =
      params::Schema<F>("feedback",
                        "What a controller is told of the pose where no estimator runs "
                        "(a profile's `feedback:` mapping).")
          .Enum("source", &F::source,
                {{F::Source::kTruth, "truth"}, {F::Source::kNoisyTruth, "noisy_truth"}},
                "the true pose, or with Gaussian noise")
          .Number("position_sigma_m", &F::position_sigma_m, "m", params::Between(0.0, 10.0),
                  "noise per axis")
          .Number("yaw_sigma_rad", &F::yaw_sigma_rad, "rad", params::Between(0.0, 1.0),
                  "heading noise");
  return s;
}

const params::Schema<Profile>& ProfileSchema() {
  static const params::Schema<Profile> s =
      params::Schema<Profile>(
          "profile",
          "A simulation profile (`--profile FILE`, data/configs/profile_*.yaml): "
          "keys not given take the ideal profile's values.")
          .String("name", &Profile::name, "the profile's name",
                  [](const std::string& v) { return v.empty() ? std::string("empty") : ""; })
          .Nested("plant", &Profile::plant, PlantParamsSchema(), "the simulated vehicle")
          .Nested("feedback", &Profile::feedback, FeedbackParamsSchema(), "the pose fed back");
  return s;
}

Profile LoadProfile(const std::string& path) { return ProfileSchema().Load(path); }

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
