// Trajectory-tracking controllers for an Ackermann vehicle (STR Robot paper,
// Sec. III-C):
//   mpc        the standard linear MPC baseline (Le et al. 2024): the kinematic
//              bicycle linearized about the reference, Euclidean error state
//              (x - x_r, y - y_r, psi - psi_r), inputs (v, delta), the position error
//              weighted in the reference's frame (longitudinal, lateral) and the
//              heading error, steering bounds;
//   agmpc      A-GMPC: error E = T_ref^-1 T, xi = Log(E), xi_{k+1} = A_d,k xi_k +
//              B_d,k u~_k (Euler, A_c,k = [[0, w_r, 0], [-w_r, 0, v_r], [0, 0, 0]],
//              B_c = [[1, 0], [0, 0], [0, 1]]), the input-increment cost R_delta,
//              bounds 0 <= v <= v_max, |omega| <= omega_max and the Ackermann coupling
//              |omega| <= v tan(delta_max) / L (linear in (v, omega), so exact in the
//              QP), condensed (optimization/ltv_mpc.h) and solved by a QP backend
//              warm-started from the previous solve; delta = atan(omega L / v);
//   agmpc_nlp  the same problem as a nonlinear program (Ipopt by default): the exact
//              SE(2) dynamics T_{k+1} = T_k Exp(dt [v_k, 0, omega_k]) and the exact
//              Log error, no linearization; single shooting over the inputs,
//              derivatives by automatic differentiation, warm-started from the
//              shifted previous solution.
// Both MPCs use the same horizon, step, solver and bounds so the comparison is fair.
//
// Beyond the paper (options, off by default so the paper's formulation is the
// default): delay compensation (the state is predicted over the known command
// delay with the commands already sent, and the problem solved from there) and
// spatial re-indexing (the reference is indexed from the nearest path point ahead
// of the robot instead of the clock).
//
// Every command carries a status. When a solve fails, returns a non-finite result
// or exceeds its time budget, the controller falls back to the shifted previous
// plan (the input it planned for this step last time), and when that is used up or
// there is none, to a controlled stop (decelerating at `stop_decel_mps2`, steering
// held); `TrackingCommand::source` and `message` say so.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "strnav/common/params.h"
#include "strnav/optimization/qp_problem.h"
#include "strnav/optimization/status.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/models.h"
#include "strnav/vehicle/reference.h"

namespace strnav::vehicle {

/// ControllerConfig::controller: which tracking controller.
enum class ControllerKind { kMpc, kAgmpc, kAgmpcNlp };
/// ControllerConfig::reference_input.
enum class ReferenceInput { kRaw, kFeasible };
/// ControllerConfig::nlp_warm_start.
enum class NlpWarmStart { kPrimal, kPrimalDual };
/// ControllerConfig::indexing.
enum class Indexing { kTime, kSpatial };
/// ControllerConfig::discretization.
enum class Discretization { kEuler, kExact };
/// The names the YAML and the CLI use ("mpc", "agmpc", "agmpc_nlp"; "raw", "feasible";
/// "primal", "primal_dual"; "time", "spatial"; "euler", "exact"): the tables of
/// ControllerConfigSchema(). nullptr for a value outside the enum.
const char* ToString(ControllerKind value);
const char* ToString(ReferenceInput value);
const char* ToString(NlpWarmStart value);
const char* ToString(Indexing value);
const char* ToString(Discretization value);
/// The controller named `name`; std::invalid_argument listing the names otherwise.
ControllerKind ControllerKindFromName(const std::string& name);
/// "mpc", "agmpc", "agmpc_nlp".
std::vector<std::string> ControllerNames();

/// Defaults: hand-tuned for the B3 ideal runs (lemniscate and square at 1.1 m/s) with
/// the same grid for both MPCs (prediction step, Q, R, R_delta); the prediction step
/// is longer than the 30 Hz control period so that the 20-step horizon (2.5 s) sees a
/// corner in time to turn before it.
struct ControllerConfig {
  ControllerKind controller = ControllerKind::kAgmpc;
  int horizon = 20;     ///< N
  double dt_s = 0.125;  ///< prediction step (the control period may be shorter)
  /// State weights: agmpc (e_x, e_y, e_psi) of xi; mpc (longitudinal, lateral,
  /// heading) errors in the reference's frame, the longitudinal one only with
  /// mpc_longitudinal_error.
  std::array<double, 3> q = {2.0, 40.0, 0.5};
  /// The mpc baseline's cost. false (default, the paper's baseline, Le et al. 2024 as
  /// the STR paper describes it, Sec. III-C: "minimize local lateral and heading
  /// errors"): the position error is weighted across the reference's heading only, q[0]
  /// is not used. true (beyond the paper): also along it with q[0], as A-GMPC weights
  /// e_x; a time-indexed baseline that then also slows down before a sharp corner.
  bool mpc_longitudinal_error = false;
  double q_terminal_scale = 1.0;  ///< Q_N = scale * Q
  /// Input-deviation weights: agmpc (v~, omega~); mpc (v~, delta~).
  std::array<double, 2> r = {0.2, 0.1};
  /// Input-increment weights on (v, omega) for agmpc, (v, delta) for mpc.
  std::array<double, 2> r_delta = {0.5, 0.05};
  /// Optional increment bounds per step, as rates: |dv/dt| <= max_accel_mps2 and
  /// |domega/dt| (agmpc) or |ddelta/dt| (mpc) <= max_turn_rate_rate (0: none). The
  /// first step's increment, from the command of the previous control tick, is bounded
  /// by the rate times the time since that tick (when shorter than dt_s), so the rates
  /// hold between consecutive commands too.
  double max_accel_mps2 = 0.0;
  double max_turn_rate_rate = 0.0;
  /// Beyond the paper: the steering actuator's rate limit (rad/s) known to the
  /// controller (0: none). mpc bounds its steering increments, |delta_k - delta_{k-1}|
  /// <= rate dt; agmpc and agmpc_nlp the turn-rate increments it allows at the
  /// reference speed, |omega_k - omega_{k-1}| <= rate dt v_ref / L (d omega / d delta =
  /// v / (L cos^2 delta) >= v / L, so the bound is on the safe side). Combined with
  /// max_turn_rate_rate (the tighter wins).
  double steer_rate_limit_radps = 0.0;
  /// Beyond the paper: kFeasible ("feasible") bounds the reference input of the cost (u_ref of
  /// R ||u - u_ref||^2) to what the vehicle can do, as the mpc baseline's reference
  /// steering atan(omega_r L / v_r) is bounded by the steering bound: agmpc and
  /// agmpc_nlp then clamp omega_r to |omega| <= min(omega_max, v_r tan(delta_max) / L)
  /// in the cost (agmpc keeps the error dynamics about the true reference through the
  /// affine term B_k (u_ref,clamped - u_ref)). At a sharp corner the sampled omega_r
  /// is many times what can be steered. kRaw ("raw", the paper): the reference's own
  /// input.
  ReferenceInput reference_input = ReferenceInput::kRaw;
  /// agmpc_nlp's warm start: kPrimal ("primal": the shifted previous plan as the
  /// starting point) or kPrimalDual ("primal_dual": also its constraint and bound
  /// multipliers, shifted alike, with Ipopt's warm_start_init_point and a small
  /// initial barrier).
  NlpWarmStart nlp_warm_start = NlpWarmStart::kPrimalDual;
  /// QP backend (mpc, agmpc: active_set | ipopt | a registered one) or NLP backend
  /// (agmpc_nlp: ipopt | nlopt).
  std::string solver = "active_set";
  /// A solve that takes longer is treated as failed (fallback). > 0.
  double time_budget_s = 0.025;
  /// Enforce time_budget_s on the wall clock (a robot's control deadline: the solvers
  /// stop at it, and a later answer is a fallback). false makes simulations
  /// reproducible whatever the machine's load: the solvers run to their iteration
  /// limits, and over-budget solves are only flagged (TrackingCommand::over_budget).
  /// The strnav CLI's simulations set it false unless the config file says otherwise.
  bool wall_clock_budget = true;
  bool delay_compensation = false;
  double delay_s = 0.0;  ///< the known command delay to compensate
  /// kTime: reference at the clock (the paper); kSpatial: from the nearest point.
  Indexing indexing = Indexing::kTime;
  /// agmpc's error dynamics: kEuler (the paper: A_d = I + A_c dt, B_d = B_c dt) or
  /// kExact (the discrete error map E_{k+1} = Exp(-tau_r) E_k Exp(tau) linearized:
  /// A_d = Ad(Exp(-tau_r)), B_d = Jr(tau_r) B_c dt, tau_r = dt [v_r, 0, omega_r]),
  /// which stays right when omega_r dt is large (a sharp corner).
  Discretization discretization = Discretization::kExact;
  /// Beyond the paper: steady-state tyre slip. With linear tyres the rear axle slides
  /// outwards with side-slip beta = -k v omega (k = m l_f / (L C_r) for a bicycle);
  /// with k > 0 the reference heading is turned by -beta, so that the slipping
  /// vehicle travels along the path, and every model moves with the reference's
  /// lateral velocity v_y = v tan(beta) (agmpc_nlp: v_y = -k v^2 omega of its own
  /// inputs). 0 (default): no slip, the paper's models.
  double slip_coefficient_s2pm = 0.0;
  /// Beyond the paper: the actuators' first-order lags known to the controller (s; 0:
  /// none, the paper's models, which take the command as executed at once). With a
  /// lag, the prediction of every MPC carries the actuators' state (achieved speed, and
  /// the achieved steering for mpc, turn rate for agmpc and agmpc_nlp, or curvature for
  /// both with curvature_input) following the
  /// commands through p' = (w - p) / tau (opt::AugmentWithInputLag; agmpc_nlp
  /// integrates the same lag in its shooting), and the controller estimates that state
  /// by running the lags (and steer_rate_limit_radps) on the commands it sent, over
  /// the compensated delay too; with a speed lag, omega and delta are converted into
  /// each other at the estimated achieved speed (the one the vehicle turns at). The
  /// realistic profile's lags are steering 0.15 s and speed 0.4 s;
  /// tracking_realistic.yaml leaves both at 0, data/configs/tuned/agmpc models the
  /// steering lag.
  double steer_tau_s = 0.0;
  double speed_tau_s = 0.0;
  /// Beyond the paper, agmpc and agmpc_nlp (mpc ignores it, so that one config file
  /// serves all three): the second input is the path curvature kappa the steering
  /// sets (tan(delta) / L), scaled to a turn rate at the first reference speed V0
  /// (s = V0 kappa, so that r, r_delta and the rate bounds keep their units while v is near
  /// V0; V0 is at least 0.1 m/s, so from a standing reference they weigh 0.1 kappa), instead
  /// of the turn rate omega. agmpc's error dynamics take omega = v kappa linearized
  /// about the previous tick's plan (a real-time iteration; about the reference at the
  /// first tick), agmpc_nlp's exactly; the steering bound is |kappa| <= tan(delta_max) / L at any
  /// speed (no Ackermann coupling rows; max_omega_radps is not imposed), the steering rate bound
  /// |kappa_k - kappa_{k-1}| <= rate dt / L, the cost's reference curvature is always
  /// bounded, and the lags (steer_tau_s, speed_tau_s) act on kappa and v as the
  /// actuators do on the steering and the speed. With the paper's omega input and a
  /// speed lag in the model, the coupling |omega| <= v tan(delta_max) / L binds the
  /// commanded speed, not the lagging one the vehicle turns at, so the plan turns
  /// tighter than the vehicle can (docs/control.md). false: the paper's (v, omega).
  bool curvature_input = false;
  /// Beyond the paper: a friction-circle bound on the lateral acceleration of the plan,
  /// |v omega| <= max_lateral_accel_mps2 = a at every step (m/s^2; 0: none, the default),
  /// on the commanded inputs (omega = v kappa with curvature_input, v tan(delta) / L for
  /// mpc). Without it the input (v, omega) with the Ackermann coupling |omega| <= v
  /// tan(delta_max) / L lets speed buy turn rate at full lock (a sharp corner taken
  /// faster than the reference), which real tyres pay for in slip. mpc and agmpc write it
  /// as a bound on the turn input, |omega| <= a / v (|kappa| <= a / v^2, mpc |delta| <=
  /// atan(a L / v^2)), convex in v where it binds, and take per step its tangent at the
  /// previous tick's planned speed (the reference's at the first tick; at least
  /// sqrt(a / kappa_max), below which the steering bound binds first): two linear rows per
  /// step, +-turn input + slope v <= intercept, the same real-time iteration about the
  /// previous plan as curvature_input's omega = v kappa. The tangent lies below the convex
  /// bound, so every command keeps |v omega| <= a exactly; it is tighter than the true
  /// bound where the speed moves away from the previous plan's, and its zero caps each
  /// step's speed at 2x (1.5x for kappa, about 1.6x for mpc's delta) the speed it is taken
  /// at: the plan's speed grows at most that much from one tick to the next. agmpc_nlp imposes
  /// it exactly (a nonlinear row per step; with curvature_input and the bound active it
  /// may stop at Ipopt's iteration limit). With the linear tyres of the dynamic
  /// plant the rear axle's slip angle is k v omega (k of slip_coefficient_s2pm), so the
  /// bound also caps the slip.
  double max_lateral_accel_mps2 = 0.0;
  /// Beyond the paper, every controller: online calibration of the steering (s; 0: off,
  /// the default). A real steering is rarely where its model says: an offset o (the
  /// wheels' straight-ahead is not the servo's zero) and an effective wheelbase L / g that
  /// is not the nominal L (tyres, linkage). With the plant's yaw rate
  /// omega = g v tan(delta + o) / L, linear in theta = (g, g o) to first order in o
  /// (tan(delta + o) = tan(delta) + o / cos^2(delta)), theta is estimated by recursive
  /// least squares with exponential forgetting (Ljung & Soderstrom 1983; Astrom &
  /// Wittenmark, Adaptive Control, ch. 2) from the measured heading's change over
  /// non-overlapping windows of steer_calibration_window_s against the integrals of
  /// v tan(delta) / L and v / (L cos^2 delta) of the achieved actuators (the commands sent,
  /// through the delay and the lags the controller knows); this value is the forgetting's
  /// time constant. The controllers plan in the calibrated steering (omega = v tan(delta) / L
  /// exactly) and each command is sent as delta_sent = atan(tan(delta) / g) - o, within
  /// the steering bound. The prior is g = 1, o = 0 (sigmas 0.3 and 0.05 rad), and the
  /// estimate is held within g in [0.5, 2], |o| <= 0.2 rad. It removes the steady errors of
  /// a steering offset and a wheelbase mismatch, which a controller without integral action
  /// keeps.
  double steer_calibration_s = 0.0;
  double steer_calibration_window_s = 0.5;  ///< > 0, the regression's window
  double stop_decel_mps2 = 1.0;
  AckermannParams vehicle;  ///< the controller's model (wheelbase, bounds)
  /// |omega| bound; 0: v_max tan(delta_max) / L.
  double max_omega_radps = 0.0;
};

/// The keys of a controller YAML, their units, ranges and meaning (`strnav config
/// describe controller`): every field above but `vehicle`, which comes from the vehicle
/// config (it is checked by Validate: wheelbase, max steer and max speed > 0).
const params::Schema<ControllerConfig>& ControllerConfigSchema();
/// Reads a controller YAML (ControllerConfigSchema's keys); keys not given keep the values
/// of `base`. Throws std::runtime_error "file:line: key: what" for unknown keys, values of
/// the wrong type or out of range.
ControllerConfig LoadControllerConfig(const std::string& path, const ControllerConfig& base = {});
/// Writes every key (atomically); LoadControllerConfig reads it back.
void SaveControllerConfig(const std::string& path, const ControllerConfig& config);
/// The same rules as LoadControllerConfig; throws std::invalid_argument "controller: key:
/// what".
void ValidateControllerConfig(const ControllerConfig& config);

/// What the controller is told at each control tick.
struct TrackingInput {
  double t_s = 0.0;
  Pose2 pose;  ///< measured rear-axle pose
};

enum class CommandSource {
  kOptimal,      ///< the solve of this tick
  kShiftedPlan,  ///< fallback: the previous plan, shifted
  kStop,         ///< fallback: controlled stop
};
const char* ToString(CommandSource source);

/// The online steering calibration's estimate (ControllerConfig::steer_calibration_s):
/// the plant turns at omega = gain v tan(delta + offset_rad) / L.
struct SteerCalibration {
  double gain = 1.0;
  double offset_rad = 0.0;
  int windows = 0;  ///< regression windows used
};

struct TrackingCommand {
  double v_mps = 0.0;
  double omega_radps = 0.0;
  /// delta = atan(omega L / v), held near standstill: the steering to send (with
  /// steer_calibration_s, the calibrated steering's command, atan(tan(delta) / g) - o).
  double steer_rad = 0.0;
  CommandSource source = CommandSource::kOptimal;
  opt::SolveStatus status = opt::SolveStatus::kNotSolved;
  double solve_time_s = 0.0;  ///< the solver's time (QP/NLP), not the set-up
  double total_time_s = 0.0;  ///< the whole Compute call
  int iterations = 0;
  bool over_budget = false;  ///< the solve took longer than time_budget_s
  std::string message;       ///< why a fallback was taken (empty otherwise)
};

class TrackingController {
 public:
  virtual ~TrackingController() = default;
  virtual std::string Name() const = 0;
  /// Forgets the previous plan, the warm start and the command history.
  virtual void Reset() = 0;
  /// After Reset(): the command the actuators are executing when the controller takes
  /// over (the "previous input" of the increment cost and bounds). Default (0, 0).
  virtual void SetCurrentCommand(double v_mps, double steer_rad) = 0;
  /// One control tick. `reference` must outlive the call.
  virtual TrackingCommand Compute(const ReferenceTrajectory& reference,
                                  const TrackingInput& input) = 0;
  /// The predicted poses of the last optimal solve (for plots), may be empty.
  virtual std::vector<Pose2> PredictedPoses() const { return {}; }
  /// The commanded (v, omega) of the last optimal solve's steps 0..N-1 (for checks and
  /// plots), may be empty.
  virtual std::vector<std::array<double, 2>> PlannedInputs() const { return {}; }
  /// The condensed QP of the last tick for QP-based controllers (mpc, agmpc), else
  /// nullptr (benchmarks solve the same problems on other backends).
  virtual const opt::QpProblem* last_qp() const { return nullptr; }
  /// ControllerConfig::steer_calibration_s: the current estimate (gain g, offset o in rad,
  /// windows used); {1, 0, 0} when off.
  virtual SteerCalibration steer_calibration() const { return {}; }
};

/// Creates the controller named in config.controller; throws std::invalid_argument
/// for an unknown name, an invalid config or an unknown solver backend.
std::unique_ptr<TrackingController> CreateController(const ControllerConfig& config);

}  // namespace strnav::vehicle
