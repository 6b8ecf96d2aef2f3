#include "tracking_base.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "strnav/common/atomic_file.h"

namespace strnav::vehicle {

const char* ToString(CommandSource s) {
  switch (s) {
    case CommandSource::kOptimal:
      return "optimal";
    case CommandSource::kShiftedPlan:
      return "shifted_plan";
    case CommandSource::kStop:
      return "stop";
  }
  return "?";
}

namespace {
// The YAML names of the enum options: the one table per enum that the schema, the
// writer and ToString use (function-local, so they exist whenever they are first used).
const params::EnumNames<ControllerKind>& ControllerKinds() {
  static const params::EnumNames<ControllerKind> t = {{ControllerKind::kMpc, "mpc"},
                                                      {ControllerKind::kAgmpc, "agmpc"},
                                                      {ControllerKind::kAgmpcNlp, "agmpc_nlp"}};
  return t;
}
const params::EnumNames<ReferenceInput>& ReferenceInputs() {
  static const params::EnumNames<ReferenceInput> t = {{ReferenceInput::kRaw, "raw"},
                                                      {ReferenceInput::kFeasible, "feasible"}};
  return t;
}
const params::EnumNames<NlpWarmStart>& NlpWarmStarts() {
  static const params::EnumNames<NlpWarmStart> t = {{NlpWarmStart::kPrimal, "primal"},
                                                    {NlpWarmStart::kPrimalDual, "primal_dual"}};
  return t;
}
const params::EnumNames<Indexing>& Indexings() {
  static const params::EnumNames<Indexing> t = {{Indexing::kTime, "time"},
                                                {Indexing::kSpatial, "spatial"}};
  return t;
}
const params::EnumNames<Discretization>& Discretizations() {
  static const params::EnumNames<Discretization> t = {{Discretization::kEuler, "euler"},
                                                      {Discretization::kExact, "exact"}};
  return t;
}
}  // namespace

const char* ToString(ControllerKind v) { return params::NameOf(ControllerKinds(), v); }
const char* ToString(ReferenceInput v) { return params::NameOf(ReferenceInputs(), v); }
const char* ToString(NlpWarmStart v) { return params::NameOf(NlpWarmStarts(), v); }
const char* ToString(Indexing v) { return params::NameOf(Indexings(), v); }
const char* ToString(Discretization v) { return params::NameOf(Discretizations(), v); }

ControllerKind ControllerKindFromName(const std::string& name) {
  return params::ValueOf(ControllerKinds(), name, "controller");
}

std::vector<std::string> ControllerNames() {
  std::vector<std::string> out;
  for (const auto& [kind, name] : ControllerKinds()) out.emplace_back(name);
  return out;
}

const params::Schema<ControllerConfig>& ControllerConfigSchema() {
  using C = ControllerConfig;
  using params::AboveUpTo;
  using params::Between;
  static const params::Schema<C> s =
      params::Schema<C>("controller",
                        "The tracking controller (`strnav track --config`, the `controller:` key "
                        "of a mission). Keys not given keep their defaults.")
          .Enum("controller", &C::controller, ControllerKinds(), "which controller")
          .Integer("horizon", &C::horizon, 1, 500, "N, the prediction steps")
          .Number("dt_s", &C::dt_s, "s", AboveUpTo(0.0, 10.0), "the prediction step")
          .Numbers("q", &C::q, "", Between(0.0, 1e6),
                   "state weights: agmpc (e_x, e_y, e_psi); mpc (longitudinal, lateral, heading)")
          .Number("q_terminal_scale", &C::q_terminal_scale, "", Between(0.0, 1e6), "Q_N = scale Q")
          .Bool("mpc_longitudinal_error", &C::mpc_longitudinal_error,
                "mpc also weighs the error along the reference's heading with q[0]")
          .Numbers("r", &C::r, "", AboveUpTo(0.0, 1e6),
                   "input-deviation weights: agmpc (v, omega); mpc (v, delta)")
          .Numbers("r_delta", &C::r_delta, "", Between(0.0, 1e6), "input-increment weights")
          .Number("max_accel_mps2", &C::max_accel_mps2, "m/s^2", Between(0.0, 1e3),
                  "|dv/dt| bound on the increments (0: none)")
          .Number("max_turn_rate_rate", &C::max_turn_rate_rate, "rad/s^2 or rad/s",
                  Between(0.0, 1e3),
                  "|domega/dt| (agmpc) or |ddelta/dt| (mpc) bound on the increments (0: none)")
          .Number("steer_rate_limit_radps", &C::steer_rate_limit_radps, "rad/s", Between(0.0, 1e3),
                  "the steering actuator's rate limit known to it (0: none)")
          .Enum("reference_input", &C::reference_input, ReferenceInputs(),
                "the cost's reference input: the reference's own, or bounded to what the vehicle "
                "can do")
          .Enum("nlp_warm_start", &C::nlp_warm_start, NlpWarmStarts(),
                "agmpc_nlp's warm start: the shifted plan, or also its multipliers")
          .String("solver", &C::solver,
                  "QP backend (mpc, agmpc: active_set, ipopt, a registered one) or NLP backend "
                  "(agmpc_nlp: ipopt, nlopt)",
                  [](const std::string& v) { return v.empty() ? std::string("empty") : ""; })
          .Number("time_budget_s", &C::time_budget_s, "s", AboveUpTo(0.0, 10.0),
                  "a slower solve is treated as failed")
          .Bool("wall_clock_budget", &C::wall_clock_budget,
                "enforce time_budget_s on the wall clock (false: reproducible simulations)")
          .Bool("delay_compensation", &C::delay_compensation,
                "predict over the known command delay before solving")
          .Number("delay_s", &C::delay_s, "s", Between(0.0, 5.0), "the known command delay")
          .Enum("indexing", &C::indexing, Indexings(),
                "the reference at the clock, or from the nearest path point")
          .Enum("discretization", &C::discretization, Discretizations(),
                "agmpc's error dynamics: Euler (the paper) or the exact discrete map")
          .Number("slip_coefficient_s2pm", &C::slip_coefficient_s2pm, "s^2/m", Between(0.0, 1.0),
                  "steady-state tyre slip beta = -k v omega (0: none)")
          .Number("steer_tau_s", &C::steer_tau_s, "s", Between(0.0, 10.0),
                  "the steering's first-order lag known to it (0: none)")
          .Number("speed_tau_s", &C::speed_tau_s, "s", Between(0.0, 10.0),
                  "the speed's first-order lag known to it (0: none)")
          .Bool("curvature_input", &C::curvature_input,
                "agmpc, agmpc_nlp: the path curvature as the second input instead of omega")
          .Number("max_lateral_accel_mps2", &C::max_lateral_accel_mps2, "m/s^2",
                  Between(0.0, 100.0), "|v omega| bound on the plan (0: none)")
          .Number("steer_calibration_s", &C::steer_calibration_s, "s", Between(0.0, 1e4),
                  "the online steering calibration's forgetting time constant (0: off)")
          .Number("steer_calibration_window_s", &C::steer_calibration_window_s, "s",
                  AboveUpTo(0.0, 100.0), "the calibration's regression window")
          .Number("stop_decel_mps2", &C::stop_decel_mps2, "m/s^2", AboveUpTo(0.0, 100.0),
                  "the controlled stop's deceleration")
          .Number("max_omega_radps", &C::max_omega_radps, "rad/s", Between(0.0, 100.0),
                  "|omega| bound (0: v_max tan(delta_max) / L)")
          .Rule([](const C& c) -> std::string {
            if (!(c.vehicle.wheelbase_m > 0.0) || !(c.vehicle.max_steer_rad > 0.0) ||
                !(c.vehicle.max_speed_mps > 0.0) || !std::isfinite(c.vehicle.wheelbase_m) ||
                !std::isfinite(c.vehicle.max_steer_rad) ||
                !std::isfinite(c.vehicle.max_speed_mps)) {
              return "vehicle: wheelbase, max steer and max speed must be finite and > 0";
            }
            return "";
          });
  return s;
}

void ValidateControllerConfig(const ControllerConfig& c) { ControllerConfigSchema().Validate(c); }

ControllerConfig LoadControllerConfig(const std::string& path, const ControllerConfig& base) {
  return ControllerConfigSchema().Load(path, base);
}

void SaveControllerConfig(const std::string& path, const ControllerConfig& c) {
  WriteFileAtomic(path, "# strnav controller configuration (strnav track --config)\n" +
                            ControllerConfigSchema().Yaml(c));
}

std::unique_ptr<TrackingController> CreateController(const ControllerConfig& config) {
  ValidateControllerConfig(config);
  switch (config.controller) {
    case ControllerKind::kMpc:
      return CreateLinearMpc(config);
    case ControllerKind::kAgmpc:
      return CreateAgmpc(config);
    case ControllerKind::kAgmpcNlp:
      return CreateAgmpcNlp(config);
  }
  throw std::invalid_argument("controller config: controller: not one of mpc|agmpc|agmpc_nlp");
}

namespace {
// The actuators as the controller knows them: its lags and steering rate limit, no
// delay (the delay is applied by the choice of the acting command).
ActuatorParams KnownActuators(const ControllerConfig& c) {
  ValidateControllerConfig(c);
  ActuatorParams a;
  a.steer_tau_s = c.steer_tau_s;
  a.speed_tau_s = c.speed_tau_s;
  a.steer_rate_limit_radps = c.steer_rate_limit_radps;
  a.max_steer_rad = c.vehicle.max_steer_rad;
  a.max_speed_mps = c.vehicle.max_speed_mps;
  return a;
}
}  // namespace

MpcTrackerBase::MpcTrackerBase(const ControllerConfig& config)
    : c_(config), est_(KnownActuators(config)), sent_est_(KnownActuators(config)) {
  ref_.resize(static_cast<size_t>(c_.horizon) + 1);
}

double MpcTrackerBase::MaxOmega() const {
  return c_.max_omega_radps > 0.0 ? c_.max_omega_radps
                                  : MaxYawRate(c_.vehicle, c_.vehicle.max_speed_mps);
}

double MpcTrackerBase::SteerRateTurnIncrement(const std::vector<ReferenceState>& ref,
                                              const Eigen::Vector2d& previous) const {
  if (!(c_.steer_rate_limit_radps > 0.0)) return std::numeric_limits<double>::infinity();
  const double v = std::max({ref.empty() ? 0.0 : ref[0].v_mps, previous[0], 0.1});
  return c_.steer_rate_limit_radps * c_.dt_s * v / c_.vehicle.wheelbase_m;
}

double MpcTrackerBase::MaxCurvature() const { return vehicle::MaxCurvature(c_.vehicle); }

double MpcTrackerBase::ReferenceCurvature(const ReferenceState& r) const {
  const double kappa_max = MaxCurvature();
  return std::clamp(r.omega_radps / std::max(r.v_mps, kMinCurvatureSpeed), -kappa_max, kappa_max);
}

double MpcTrackerBase::SteerRateCurvatureIncrement(double v0) const {
  if (!(c_.steer_rate_limit_radps > 0.0)) return std::numeric_limits<double>::infinity();
  return v0 * c_.steer_rate_limit_radps * c_.dt_s / c_.vehicle.wheelbase_m;
}

std::vector<std::array<double, 2>> MpcTrackerBase::PlannedInputs() const {
  std::vector<std::array<double, 2>> out;
  for (const Eigen::Vector2d& u : plan_) out.push_back({u[0], u[1]});
  return out;
}

void MpcTrackerBase::Reset() {
  plan_.clear();
  plan_time_s_ = 0.0;
  last_ = Eigen::Vector2d::Zero();
  last_steer_ = 0.0;
  last_time_s_ = std::numeric_limits<double>::quiet_NaN();
  history_.clear();
  initial_.setZero();
  est_.Reset();
  est_time_s_ = std::numeric_limits<double>::quiet_NaN();
  achieved_.setZero();
  sent_est_.Reset();
  cal_ = FreshCalibration();
  segment_ = -1;
  predicted_.clear();
  ResetSolver();
}

void MpcTrackerBase::SetCurrentCommand(double v, double steer) {
  last_steer_ = std::isfinite(steer) ? steer : 0.0;
  last_ = {std::isfinite(v) ? v : 0.0, YawRateFromSteering(c_.vehicle, v, last_steer_)};
  initial_ = {last_[0], last_steer_};
  est_.Reset(initial_[0], initial_[1]);
  sent_est_.Reset(initial_[0], initial_[1]);
  achieved_ = initial_;
}

const MpcTrackerBase::Sent* MpcTrackerBase::SentActing(double s) const {
  const Sent* acting = nullptr;
  for (const Sent& h : history_) {
    if (h.t_s > s - CompensatedDelay() + 1e-9) break;
    acting = &h;
  }
  return acting;
}

const Eigen::Vector2d* MpcTrackerBase::SentCommandActing(double s) const {
  const Sent* h = SentActing(s);
  return h != nullptr ? &h->command : nullptr;
}

namespace {
// steer_calibration_s (tracking.h): the prior sigmas of g and g o, and the nominal
// noise of a window's measured heading change (rad; the realistic profile's 0.5 deg
// per pose, differenced, is 0.012).
constexpr double kCalibrationPrior[2] = {0.3, 0.05};
constexpr double kCalibrationYawSigma = 0.01;
constexpr double kCalibrationHuber = 2.0;  ///< Huber's k on the normalized innovation
}  // namespace

MpcTrackerBase::Calibration MpcTrackerBase::FreshCalibration() {
  Calibration c;
  c.P = Eigen::Vector2d(kCalibrationPrior[0] * kCalibrationPrior[0],
                        kCalibrationPrior[1] * kCalibrationPrior[1])
            .asDiagonal();
  return c;
}

SteerCalibration MpcTrackerBase::steer_calibration() const {
  if (!Calibrates()) return {};
  return {cal_.theta[0], cal_.theta[1] / cal_.theta[0], cal_.windows};
}

double MpcTrackerBase::SentSteer(double delta) const {
  if (!Calibrates()) return delta;
  const SteerCalibration k = steer_calibration();
  const double m = c_.vehicle.max_steer_rad;
  return std::clamp(std::atan(std::tan(delta) / k.gain) - k.offset_rad, -m, m);
}

void MpcTrackerBase::UpdateCalibration(double t, double yaw) {
  Calibration& c = cal_;
  if (!c.started) {
    c.started = true;
    c.window_t_s = t;
    c.yaw = c.window_yaw = c.last_yaw = yaw;
    c.phi.setZero();
    return;
  }
  c.yaw += std::atan2(std::sin(yaw - c.last_yaw), std::cos(yaw - c.last_yaw));
  c.last_yaw = yaw;
  const double span = t - c.window_t_s;
  if (span < c_.steer_calibration_window_s) return;
  // Recursive least squares with exponential forgetting (tracking.h): the window's
  // heading change y = phi^T theta + noise of variance kCalibrationYawSigma^2.
  c.P /= std::exp(-span / c_.steer_calibration_s);
  const Eigen::Vector2d Pphi = c.P * c.phi;
  const double innovation = (c.yaw - c.window_yaw) - c.phi.dot(c.theta);
  double R = kCalibrationYawSigma * kCalibrationYawSigma;
  // Huber's weight on the normalized innovation (one IRLS step): a window the model
  // does not explain (a transient the controller's actuator model misses: a rate limit,
  // the tyres at a sharp corner) counts less.
  const double e = std::abs(innovation) / std::sqrt(c.phi.dot(Pphi) + R);
  if (e > kCalibrationHuber) R *= e / kCalibrationHuber;
  const Eigen::Vector2d K = Pphi / (c.phi.dot(Pphi) + R);
  c.theta += K * innovation;
  c.P -= K * Pphi.transpose();
  c.P = 0.5 * (c.P + c.P.transpose()).eval();
  // Without excitation the forgetting would grow P without bound (wind-up): each
  // variance is held at most at the prior's.
  for (int i = 0; i < 2; ++i) {
    const double cap = kCalibrationPrior[i] * kCalibrationPrior[i];
    if (c.P(i, i) > cap) {
      const double f = std::sqrt(cap / c.P(i, i));
      c.P.row(i) *= f;
      c.P.col(i) *= f;
    }
  }
  c.theta[0] = std::clamp(c.theta[0], 0.5, 2.0);
  c.theta[1] = std::clamp(c.theta[1], -0.2 * c.theta[0], 0.2 * c.theta[0]);
  ++c.windows;
  c.window_t_s = t;
  c.window_yaw = c.yaw;
  c.phi.setZero();
}

void MpcTrackerBase::AdvanceActuatorEstimate(double t) {
  if (!std::isfinite(est_time_s_) || !(t > est_time_s_)) {
    if (!std::isfinite(est_time_s_)) est_time_s_ = t;
    return;
  }
  const double span = t - est_time_s_;
  const int steps = std::max(1, static_cast<int>(std::ceil(span / (0.25 * c_.dt_s))));
  const double h = span / steps;
  const double L = c_.vehicle.wheelbase_m;
  for (int i = 0; i < steps; ++i) {
    const Sent* acting = SentActing(est_time_s_ + (i + 0.5) * h);
    const Eigen::Vector2d& u = acting != nullptr ? acting->command : initial_;
    est_.Step(u[0], u[1], h);
    if (Calibrates()) {
      sent_est_.Step(u[0], acting != nullptr ? acting->sent_steer_rad : initial_[1], h);
      const double v = sent_est_.speed_mps(), d = sent_est_.steer_rad();
      const double c = std::cos(d);
      cal_.phi += h * Eigen::Vector2d(v * std::tan(d) / L, v / (L * c * c));
    }
  }
  est_time_s_ = t;
}

Pose2 MpcTrackerBase::PredictOverDelay(const Pose2& pose, double t) {
  // The pose measured at t reflects the commands sent before t - d; those sent in
  // [t - d, t) act during [t, t + d): replay them on the kinematic model, through the
  // estimated actuators (at once without lags).
  AdvanceActuatorEstimate(t);
  const double d = CompensatedDelay();
  Actuators act = est_;
  Pose2 q = pose;
  if (d > 0.0) {
    const int steps = std::max(1, static_cast<int>(std::ceil(d / (0.25 * c_.dt_s))));
    const double h = d / steps;
    for (int i = 0; i < steps; ++i) {
      const double s = t + (i + 0.5) * h;
      // Without the lag model, the replay of the paper-style delay compensation: no
      // motion before the first command (the take-over command is only modelled with
      // the lags).
      if (!ModelsLag() && SentCommandActing(s) == nullptr) continue;
      const Eigen::Vector2d& u = ActingCommand(s);
      act.Step(u[0], u[1], h);
      q = KinematicStep(c_.vehicle, q, act.speed_mps(), act.steer_rad(), h);
    }
  }
  achieved_ = {act.speed_mps(), act.steer_rad()};
  return q;
}

bool MpcTrackerBase::Solution::Take(opt::SolveStatus solver_status, double time_s,
                                    int solver_iterations, const char* solver,
                                    const std::string& detail) {
  status = solver_status;
  solve_time_s = time_s;
  iterations = solver_iterations;
  if (status == opt::SolveStatus::kSolved) return true;
  message = std::string(solver) + " status " + opt::ToString(status);
  if (!detail.empty()) message += " (" + detail + ")";
  return false;
}

void MpcTrackerBase::Solution::Fail(const char* step, const std::string& error) {
  status = opt::SolveStatus::kEvaluationError;
  message = std::string(step) + ": " + error;
}

TrackingCommand MpcTrackerBase::Compute(const ReferenceTrajectory& reference,
                                        const TrackingInput& in) {
  const auto t_begin = std::chrono::steady_clock::now();
  TrackingCommand cmd;
  const int N = c_.horizon;
  bool finite = std::isfinite(in.t_s) && std::isfinite(in.pose.x_m) && std::isfinite(in.pose.y_m) &&
                std::isfinite(in.pose.yaw_rad);
  Solution sol;
  if (!finite) {
    sol.status = opt::SolveStatus::kEvaluationError;
    sol.message = "non-finite pose or time";
  } else {
    if (Calibrates()) {
      AdvanceActuatorEstimate(in.t_s);
      UpdateCalibration(in.t_s, in.pose.yaw_rad);
    }
    Pose2 start = in.pose;
    double t0 = in.t_s;
    if ((c_.delay_compensation && c_.delay_s > 0.0) || ModelsLag()) {
      start = PredictOverDelay(in.pose, in.t_s);
      t0 += CompensatedDelay();
    }
    if (c_.indexing == Indexing::kSpatial) {
      if (segment_ < 0) {  // first tick: start from the clock's segment
        segment_ = reference.Project(reference.At(t0).x_m, reference.At(t0).y_m).segment;
      }
      const PathProjection p = reference.Project(start.x_m, start.y_m, segment_);
      segment_ = p.segment;
      t0 = p.t_s;
    }
    for (int k = 0; k <= N; ++k) ref_[k] = reference.At(t0 + k * c_.dt_s);
    // The reference turn rate over each prediction step from the sampled headings, so
    // that T_ref,k+1 = T_ref,k Exp(dt u_ref,k) holds whatever the reference's own
    // sampling (a sharp corner between two samples is then seen, never skipped).
    for (int k = 0; k < N; ++k) {
      ref_[k].omega_radps = (ref_[k + 1].yaw_rad - ref_[k].yaw_rad) / c_.dt_s;
    }
    ref_[N].omega_radps = ref_[N - 1 < 0 ? 0 : N - 1].omega_radps;
    if (c_.slip_coefficient_s2pm > 0.0) {
      // Side-slip beta = -k v omega: the heading that makes the slipping vehicle
      // travel along the path is the tangent minus beta.
      for (int k = 0; k <= N; ++k) {
        const double beta = -c_.slip_coefficient_s2pm * ref_[k].v_mps * ref_[k].omega_radps;
        ref_[k].yaw_rad -= beta;
        ref_[k].vy_mps = ref_[k].v_mps * std::tan(beta);
      }
      for (int k = 0; k < N; ++k) {
        ref_[k].omega_radps = (ref_[k + 1].yaw_rad - ref_[k].yaw_rad) / c_.dt_s;
      }
      ref_[N].omega_radps = ref_[N - 1 < 0 ? 0 : N - 1].omega_radps;
    }
    first_step_fraction_ = std::isfinite(last_time_s_) && in.t_s > last_time_s_
                               ? std::min(1.0, (in.t_s - last_time_s_) / c_.dt_s)
                               : 1.0;
    sol = Solve(ref_, start, last_, last_steer_);
    if (sol.status == opt::SolveStatus::kSolved) {
      bool ok = static_cast<int>(sol.plan.size()) == N;
      for (const auto& u : sol.plan) ok = ok && u.allFinite();
      if (!ok) {
        sol.status = opt::SolveStatus::kNumericalError;
        sol.message = "the solution is not finite";
      } else if (sol.solve_time_s > c_.time_budget_s && c_.wall_clock_budget) {
        sol.status = opt::SolveStatus::kTimeLimit;
        sol.message = "solve took " + std::to_string(sol.solve_time_s * 1e3) + " ms > budget " +
                      std::to_string(c_.time_budget_s * 1e3) + " ms";
      }
    }
  }
  cmd.status = sol.status;
  cmd.solve_time_s = sol.solve_time_s;
  cmd.over_budget = sol.solve_time_s > c_.time_budget_s;
  cmd.iterations = sol.iterations;
  Eigen::Vector2d u;
  // The step of the previous plan that applies now (plans may be sampled more
  // coarsely than the controller is called).
  const int age = plan_.empty() || !finite
                      ? -1
                      : static_cast<int>(std::floor((in.t_s - plan_time_s_) / c_.dt_s + 0.5));
  if (sol.status == opt::SolveStatus::kSolved) {
    plan_ = std::move(sol.plan);
    plan_time_s_ = in.t_s;
    predicted_ = std::move(sol.predicted);
    u = plan_[0];
    cmd.source = CommandSource::kOptimal;
  } else if (age >= 0 && age < static_cast<int>(plan_.size())) {
    u = plan_[age];
    cmd.source = CommandSource::kShiftedPlan;
    cmd.message =
        "fallback to the shifted previous plan (step " + std::to_string(age) + "): " + sol.message;
  } else {
    plan_.clear();
    const double v = std::max(0.0, last_[0] - c_.stop_decel_mps2 * c_.dt_s);
    u = {v, YawRateFromSteering(c_.vehicle, v, last_steer_)};
    cmd.source = CommandSource::kStop;
    cmd.message = "fallback to a controlled stop: " + sol.message;
  }
  cmd.v_mps = std::clamp(u[0], 0.0, c_.vehicle.max_speed_mps);
  cmd.omega_radps = u[1];
  const double v_turn = SteerSpeed(cmd.v_mps);
  cmd.steer_rad = SteeringFromYawRate(c_.vehicle, v_turn, cmd.omega_radps, last_steer_);
  cmd.omega_radps = YawRateFromSteering(c_.vehicle, v_turn, cmd.steer_rad);
  last_ = {cmd.v_mps, cmd.omega_radps};
  last_steer_ = cmd.steer_rad;
  cmd.steer_rad = SentSteer(cmd.steer_rad);  // the calibrated steering's command
  if (finite) last_time_s_ = in.t_s;
  if (KeepsHistory() && finite) {
    history_.push_back({in.t_s, Eigen::Vector2d(cmd.v_mps, last_steer_), cmd.steer_rad});
    // Keep what acts from the estimate's time on (and the command acting then).
    const double keep = in.t_s - CompensatedDelay() - 2.0 * c_.dt_s;
    while (history_.size() > 1 && history_[1].t_s <= keep) history_.pop_front();
  }
  cmd.total_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
  return cmd;
}

}  // namespace strnav::vehicle
