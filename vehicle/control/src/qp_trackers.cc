// A-GMPC as a condensed QP (STR Robot paper, Sec. III-C, error on SE(2) and the
// input-increment augmentation) and the linear MPC baseline on the same machinery.
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "strnav/optimization/ltv_mpc.h"
#include "strnav/optimization/se2.h"
#include "strnav/optimization/solver_registry.h"
#include "tracking_base.h"

namespace strnav::vehicle {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

opt::SE2 ToSE2(const ReferenceState& r) { return opt::SE2(r.x_m, r.y_m, r.yaw_rad); }
opt::SE2 ToSE2(const Pose2& p) { return opt::SE2(p.x_m, p.y_m, p.yaw_rad); }

// A QP-based tracker: the derived class fills problem_ (sizes fixed at construction).
class QpTracker : public MpcTrackerBase {
 public:
  explicit QpTracker(const ControllerConfig& c) : MpcTrackerBase(c) {
    opt::Error e;
    solver_ = opt::CreateQpSolver(c.solver, &e);
    if (!solver_) throw std::invalid_argument("controller config: solver: " + e.message);
    const int N = c.horizon;
    problem_.A.assign(N, Eigen::MatrixXd::Identity(3, 3));
    problem_.B.assign(N, Eigen::MatrixXd::Zero(3, 2));
    problem_.offset.assign(N, Eigen::VectorXd::Zero(2));
    problem_.Q.assign(N, Eigen::MatrixXd::Zero(3, 3));
    problem_.R = Eigen::Vector2d(c.r[0], c.r[1]).asDiagonal();
    if (c.r_delta[0] > 0.0 || c.r_delta[1] > 0.0) {
      problem_.R_delta = Eigen::Vector2d(c.r_delta[0], c.r_delta[1]).asDiagonal();
    }
    if (c.max_accel_mps2 > 0.0 || c.max_turn_rate_rate > 0.0 || c.steer_rate_limit_radps > 0.0) {
      // The turn-rate (steering for mpc) entry is refined by the derived class.
      const double a = c.max_accel_mps2 > 0.0 ? c.max_accel_mps2 * c.dt_s : kInf;
      problem_.increment_lower = Eigen::Vector2d(-a, -TurnIncrementBound());
      problem_.increment_upper = Eigen::Vector2d(a, TurnIncrementBound());
    }
    if (c.max_lateral_accel_mps2 > 0.0) {  // two rows per step, set by SetLateralAccelRows
      problem_.step_rows.assign(N, Eigen::MatrixXd::Zero(2, 2));
      problem_.step_rows_lower.assign(N, Eigen::Vector2d::Constant(-kInf));
      problem_.step_rows_upper.assign(N, Eigen::VectorXd::Zero(2));
    }
    options_.warm_start = true;
    options_.time_limit_s = c.wall_clock_budget ? c.time_budget_s : kInf;
  }

  const opt::QpProblem* last_qp() const override { return &qp_; }

  /// The bound of max_turn_rate_rate on the second input's increment per step.
  double TurnIncrementBound() const {
    const ControllerConfig& c = config();
    return c.max_turn_rate_rate > 0.0 ? c.max_turn_rate_rate * c.dt_s : kInf;
  }

 protected:
  virtual void Formulate(const std::vector<ReferenceState>& ref, const Pose2& start,
                         const Eigen::Vector2d& previous, double previous_steer) = 0;
  /// Poses 1..N from the predicted states.
  virtual std::vector<Pose2> Poses(const std::vector<ReferenceState>& ref,
                                   const Eigen::VectorXd& x) const = 0;
  /// The actual input of step k as (v, omega).
  virtual Eigen::Vector2d ToVOmega(const Eigen::Vector2d& w) const = 0;
  /// The achieved (v, delta) of the actuators as the model's input (ModelsLag()).
  virtual Eigen::Vector2d ToModelInput(const Eigen::Vector2d& v_delta) const = 0;

  Solution Solve(const std::vector<ReferenceState>& ref, const Pose2& start,
                 const Eigen::Vector2d& previous, double previous_steer) override {
    Solution s;
    Formulate(ref, start, previous, previous_steer);
    problem_.first_increment_scale = FirstStepFraction();
    // With the actuator lags in the model (ControllerConfig::steer_tau_s), the state
    // is augmented by the achieved inputs; the condensed QP is over the same inputs.
    const opt::LtvMpcProblem* p = &problem_;
    opt::Error e;
    if (ModelsLag()) {
      const Eigen::Vector2d tau(config().speed_tau_s, config().steer_tau_s);
      e = opt::AugmentWithInputLag(problem_, tau, config().dt_s, ToModelInput(AchievedAtStart()),
                                   &augmented_);
      p = &augmented_;
    }
    if (e.ok()) e = opt::Condense(*p, opt::MpcVariables::kInputs, &qp_);
    if (!e.ok()) {
      s.Fail("condensing", e.message);
      return s;
    }
    const opt::Error se = solver_->Solve(qp_, options_, &solution_);
    if (!se.ok()) {
      s.Fail("QP", se.message);
      return s;
    }
    if (!s.Take(solution_.summary, "QP")) return s;
    const Eigen::VectorXd w = opt::ActualInputs(*p, opt::MpcVariables::kInputs, solution_.z);
    const int N = config().horizon, nx = p->num_states();
    s.plan.resize(N);
    for (int k = 0; k < N; ++k) s.plan[k] = ToVOmega(w.segment<2>(2 * k));
    const Eigen::VectorXd x = opt::PredictStates(*p, solution_.z);
    Eigen::VectorXd pose_states(3 * N);  // the error states without the actuators'
    for (int k = 0; k < N; ++k) pose_states.segment<3>(3 * k) = x.segment<3>(nx * k);
    s.predicted = Poses(ref, pose_states);
    KeepPlan(*p, w, x);
    return s;
  }
  void ResetSolver() override {
    solver_->Reset();
    linearization_plan_.clear();
  }

  /// A step of the last solution as the controller's (v, turn input) in physical units
  /// (agmpc (v, omega), with curvature_input (v, kappa); mpc (v, delta)): `commanded` as
  /// sent, `acting` as the model receives it (through the known lags).
  struct PlanStep {
    Eigen::Vector2d commanded, acting;
  };
  /// Step k of the previous tick's plan (not shifted: a tick is shorter than a step),
  /// about which curvature_input and max_lateral_accel_mps2 linearize (a real-time
  /// iteration, Diehl et al. 2005: one QP per tick about the previous plan); nullptr
  /// at the first tick and after Reset (the callers then take the reference).
  const PlanStep* PreviousStep(int k) const {
    return k < static_cast<int>(linearization_plan_.size()) ? &linearization_plan_[k] : nullptr;
  }
  /// The second input w[1] per physical turn unit of PlanStep (agmpc's curvature_input: V0).
  virtual double TurnInputScale() const { return 1.0; }
  /// max_lateral_accel_mps2 (a): |v omega| <= a is a bound |u| <= g(v) on the turn input
  /// u of PlanStep (omega <= a / v; kappa <= a / v^2; mpc's delta <= atan(a L / v^2)),
  /// g convex in v where it binds (v >= sqrt(a / kappa_max); for delta while delta_max <
  /// 60 deg). Step k takes its tangent at v_lin, two rows
  ///   +-w[1] / scale - g'(v_lin) v <= g(v_lin) - g'(v_lin) v_lin   (w[1] = scale u),
  /// which lies below the convex g: every solution keeps |v omega| <= a exactly (no
  /// linearization error), the bound being tighter than the true one where v moves
  /// away from v_lin. (Linearizing v omega at the plan's own (v, omega) instead would give
  /// a strip that a solution may leave by a multiple of a in a closed-loop transient.)
  void SetLateralAccelRows(int k, double v_lin, double g, double dg, double scale) {
    problem_.step_rows[k] << -scale * dg, 1.0, -scale * dg, -1.0;
    problem_.step_rows_upper[k].setConstant(scale * (g - dg * v_lin));
  }
  /// The speed step k's lateral bound is linearized at: the previous tick's plan's
  /// (PlanStep::commanded, else the reference's v_ref), at least sqrt(a / kappa_max),
  /// below which the steering bound binds first (so the tangent is on the convex part).
  double LateralLinearizationSpeed(int k, double v_ref) const {
    const PlanStep* previous_step = PreviousStep(k);
    const double v = previous_step ? previous_step->commanded[0] : v_ref;
    return std::max(v, std::sqrt(config().max_lateral_accel_mps2 / MaxCurvature()));
  }

  opt::LtvMpcProblem problem_;
  opt::LtvMpcProblem augmented_;  ///< problem_ with the input lags (ModelsLag())
  opt::QpProblem qp_;
  opt::QpSolution solution_;
  opt::QpOptions options_;
  std::unique_ptr<opt::QpSolver> solver_;

 private:
  /// Keeps a solved problem's plan (actual inputs w and predicted states x, stacked)
  /// for the next tick's linearization, when one is used.
  void KeepPlan(const opt::LtvMpcProblem& p, const Eigen::VectorXd& w, const Eigen::VectorXd& x) {
    const ControllerConfig& c = config();
    if (!c.curvature_input && !(c.max_lateral_accel_mps2 > 0.0)) return;
    const int N = c.horizon, nx = p.num_states();
    const opt::LagCoefficients lag[2] = {
        opt::InputLagCoefficients(ModelsLag() ? c.speed_tau_s : 0.0, c.dt_s),
        opt::InputLagCoefficients(ModelsLag() ? c.steer_tau_s : 0.0, c.dt_s)};
    const double scale = TurnInputScale();
    linearization_plan_.resize(N);
    for (int k = 0; k < N; ++k) {
      const Eigen::Vector2d commanded = w.segment<2>(2 * k);
      Eigen::Vector2d acting = commanded;
      if (ModelsLag()) {  // the step's average b p_k + (1 - b) w_k
        const Eigen::Vector2d pk =
            k == 0 ? Eigen::Vector2d(p.x0.tail<2>()) : Eigen::Vector2d(x.segment<2>(nx * k - 2));
        for (int i = 0; i < 2; ++i) acting[i] = lag[i].b * pk[i] + (1.0 - lag[i].b) * acting[i];
      }
      linearization_plan_[k] = {{commanded[0], commanded[1] / scale},
                                {acting[0], acting[1] / scale}};
    }
  }
  /// The last solution's steps (KeepPlan); not MpcTrackerBase::plan_, the commands
  /// (v, omega) it falls back on.
  std::vector<PlanStep> linearization_plan_;
};

// ---- A-GMPC ------------------------------------------------------------------------

class Agmpc final : public QpTracker {
 public:
  explicit Agmpc(const ControllerConfig& c) : QpTracker(c) {
    const double wmax = MaxOmega();
    problem_.input_lower = Eigen::Vector2d(0.0, -wmax);  // 0 <= v <= v_max, |omega| <= w_max
    problem_.input_upper = Eigen::Vector2d(c.vehicle.max_speed_mps, wmax);
    // Ackermann coupling |omega| <= v tan(delta_max) / L: omega - k v <= 0, -omega - k v <= 0.
    const double k = MaxCurvature();
    if (c.curvature_input) {  // the curvature bound replaces the coupling (Formulate)
      problem_.input_rows.resize(0, 2);
      problem_.input_rows_lower.resize(0);
      problem_.input_rows_upper.resize(0);
    } else {
      problem_.input_rows.resize(2, 2);
      problem_.input_rows << -k, 1.0, -k, -1.0;
      problem_.input_rows_lower = Eigen::Vector2d::Constant(-kInf);
      problem_.input_rows_upper = Eigen::Vector2d::Zero();
    }
    const Eigen::Matrix3d Q = Eigen::Vector3d(c.q[0], c.q[1], c.q[2]).asDiagonal();
    for (int i = 0; i < c.horizon; ++i) problem_.Q[i] = Q;
    problem_.Q.back() = c.q_terminal_scale * Q;
    if (c.reference_input == ReferenceInput::kFeasible || c.curvature_input)
      problem_.c.assign(c.horizon, Eigen::VectorXd::Zero(3));
  }
  std::string Name() const override { return "agmpc"; }

 protected:
  void Formulate(const std::vector<ReferenceState>& ref, const Pose2& start,
                 const Eigen::Vector2d& previous, double previous_steer) override {
    const double dt = config().dt_s;
    // Eq. (E = T_ref^-1 T, xi = Log E): Log reduces the heading error to (-pi, pi].
    problem_.x0 = (ToSE2(ref[0]).Inverse() * ToSE2(start)).Log();
    const bool exact = config().discretization == Discretization::kExact;
    const bool curvature = config().curvature_input;
    const double kappa_max = MaxCurvature();
    const bool lateral = config().max_lateral_accel_mps2 > 0.0;
    scale_speed_ = curvature ? CurvatureScaleSpeed(ref) : 1.0;
    for (int k = 0; k < config().horizon; ++k) {
      Eigen::MatrixXd& A = problem_.A[k];
      Eigen::MatrixXd& B = problem_.B[k];  // of (v, omega)
      if (exact) {
        const Eigen::Vector3d tau(ref[k].v_mps * dt, ref[k].vy_mps * dt, ref[k].omega_radps * dt);
        A = opt::SE2::Exp(-tau).Adjoint();
        const Eigen::Matrix3d jr = opt::SE2::Jr(tau);
        B.col(0) = jr.col(0) * dt;
        B.col(1) = jr.col(2) * dt;
      } else {  // A_d = I + A_c dt, B_d = B_c dt
        B.setZero();
        B(0, 0) = dt;
        B(2, 1) = dt;
        A.setIdentity();
        A(0, 1) = ref[k].omega_radps * dt;
        A(1, 0) = -ref[k].omega_radps * dt;
        A(1, 2) = ref[k].v_mps * dt;
        A(0, 2) = -ref[k].vy_mps * dt;  // -ad of the twist (v, v_y, omega)
      }
      // The cost's reference input (see ControllerConfig::reference_input): omega_r
      // clamped to the feasible turn rate, the dynamics kept about the true reference
      // by c_k = B_k (u_ref,c - u_ref).
      const double w_ref = ref[k].omega_radps, v_ref = ref[k].v_mps;
      double w_cost = w_ref;
      if (curvature) {
        // omega = v kappa linearized about (v_lin, kappa_lin): the previous tick's plan
        // at step k (not shifted: a tick is shorter than a step), else the reference;
        // v_lin at least kMinCurvatureSpeed, so that the vehicle can turn when the
        // reference stands. omega ~ kappa_lin v + v_lin (kappa - kappa_lin); in the
        // inputs u~ = (v - v_r, s - s_r), s = V0 kappa, s_r = V0 kappa_r (bounded):
        //   omega - omega_r = kappa_lin dv + (v_lin / V0) ds
        //                     + kappa_lin v_r + v_lin (kappa_r - kappa_lin) - omega_r.
        const double kappa_ref = ReferenceCurvature(ref[k]);
        double v_lin = v_ref, kappa_lin = kappa_ref;
        if (const PlanStep* previous_step = PreviousStep(k)) {
          v_lin = previous_step->acting[0];
          kappa_lin = previous_step->acting[1];
        }
        v_lin = std::max(v_lin, kMinCurvatureSpeed);
        Eigen::Matrix2d M;
        M << 1.0, 0.0, kappa_lin, v_lin / scale_speed_;
        problem_.c[k] = B.col(1) * (kappa_lin * v_ref + v_lin * (kappa_ref - kappa_lin) - w_ref);
        B = B * M;
        problem_.offset[k] << v_ref, scale_speed_ * kappa_ref;
        if (lateral) LateralAccelRows(k, v_ref);
        continue;
      }
      if (!problem_.c.empty()) {
        const double lim = std::min(MaxOmega(), MaxYawRate(config().vehicle, v_ref));
        w_cost = std::clamp(w_ref, -lim, lim);
        problem_.c[k] = B.col(1) * (w_cost - w_ref);
      }
      problem_.offset[k] << v_ref, w_cost;
      if (lateral) LateralAccelRows(k, v_ref);
    }
    if (curvature) {
      const double s_max = scale_speed_ * kappa_max;  // |kappa| <= tan(delta_max) / L
      problem_.input_lower[1] = -s_max;
      problem_.input_upper[1] = s_max;
      problem_.previous_input =
          Eigen::Vector2d(previous[0], TurnInputOfSteering(scale_speed_, previous_steer));
      if (config().steer_rate_limit_radps > 0.0) {
        const double ds = std::min(TurnIncrementBound(), SteerRateCurvatureIncrement(scale_speed_));
        problem_.increment_lower[1] = -ds;
        problem_.increment_upper[1] = ds;
      }
      return;
    }
    problem_.previous_input = previous;
    if (config().steer_rate_limit_radps > 0.0) {
      const double w = std::min(TurnIncrementBound(), SteerRateTurnIncrement(ref, previous));
      problem_.increment_lower[1] = -w;
      problem_.increment_upper[1] = w;
    }
  }
  std::vector<Pose2> Poses(const std::vector<ReferenceState>& ref,
                           const Eigen::VectorXd& x) const override {
    std::vector<Pose2> out;
    for (int k = 1; k <= config().horizon; ++k) {
      const opt::SE2 T = ToSE2(ref[k]) * opt::SE2::Exp(x.segment<3>(3 * (k - 1)));
      out.push_back({T.x(), T.y(), ref[k].yaw_rad + x[3 * (k - 1) + 2]});
    }
    return out;
  }
  Eigen::Vector2d ToVOmega(const Eigen::Vector2d& w) const override {
    if (!config().curvature_input) return w;
    // The turn rate at the speed the steering is converted at gives back kappa.
    return {w[0], SteerSpeed(w[0]) * w[1] / scale_speed_};
  }
  Eigen::Vector2d ToModelInput(const Eigen::Vector2d& a) const override {
    if (config().curvature_input) return {a[0], TurnInputOfSteering(scale_speed_, a[1])};
    return {a[0], YawRateFromSteering(config().vehicle, a[0], a[1])};
  }
  // curvature_input: the next solve linearizes omega = v kappa about this solution's
  // (v, kappa) as the model receives them (PlanStep::acting, the lagged ones with a lag
  // model).
  double TurnInputScale() const override { return scale_speed_; }

 private:
  /// max_lateral_accel_mps2 (a) of the commanded inputs: |omega| <= g(v) = a / v, g' =
  /// -a / v^2; with curvature_input |kappa| <= a / v^2, g' = -2 a / v^3 (w[1] = V0 kappa).
  void LateralAccelRows(int k, double v_ref) {
    const double a = config().max_lateral_accel_mps2, v = LateralLinearizationSpeed(k, v_ref);
    if (config().curvature_input) {
      SetLateralAccelRows(k, v, a / (v * v), -2.0 * a / (v * v * v), scale_speed_);
    } else {
      SetLateralAccelRows(k, v, a / v, -a / (v * v), 1.0);
    }
  }
  double scale_speed_ = 1.0;  ///< V0 of curvature_input (the last Formulate's)
};

// ---- the linear MPC baseline -------------------------------------------------------

class LinearMpc final : public QpTracker {
 public:
  explicit LinearMpc(const ControllerConfig& c) : QpTracker(c) {
    problem_.input_lower = Eigen::Vector2d(0.0, -c.vehicle.max_steer_rad);
    problem_.input_upper = Eigen::Vector2d(c.vehicle.max_speed_mps, c.vehicle.max_steer_rad);
    problem_.c.assign(c.horizon, Eigen::VectorXd::Zero(3));
    if (c.steer_rate_limit_radps > 0.0) {  // |delta_k - delta_{k-1}| <= rate dt
      const double d = std::min(TurnIncrementBound(), c.steer_rate_limit_radps * c.dt_s);
      problem_.increment_lower[1] = -d;
      problem_.increment_upper[1] = d;
    }
  }
  std::string Name() const override { return "mpc"; }

 protected:
  double RefSteer(const ReferenceState& r) const {
    return SteeringFromYawRate(config().vehicle, r.v_mps, r.omega_radps, 0.0);
  }
  void Formulate(const std::vector<ReferenceState>& ref, const Pose2& start,
                 const Eigen::Vector2d& previous, double previous_steer) override {
    const ControllerConfig& c = config();
    const double dt = c.dt_s, L = c.vehicle.wheelbase_m;
    // The paper's baseline weighs the lateral and heading errors only.
    const double q_longitudinal = c.mpc_longitudinal_error ? c.q[0] : 0.0;
    problem_.x0 = Eigen::Vector3d(start.x_m - ref[0].x_m, start.y_m - ref[0].y_m,
                                  std::remainder(start.yaw_rad - ref[0].yaw_rad, 2.0 * M_PI));
    for (int k = 0; k < c.horizon; ++k) {
      const ReferenceState& r = ref[k];
      const double dr = RefSteer(r), cs = std::cos(r.yaw_rad), sn = std::sin(r.yaw_rad);
      // Kinematic bicycle x' = v cos psi, y' = v sin psi, psi' = v tan(delta) / L,
      // linearized about (x_r, u_r) and discretized by Euler.
      Eigen::MatrixXd& A = problem_.A[k];
      A.setIdentity();
      // with the reference's lateral velocity v_y (0 without the slip model)
      A(0, 2) = -(r.v_mps * sn + r.vy_mps * cs) * dt;
      A(1, 2) = (r.v_mps * cs - r.vy_mps * sn) * dt;
      Eigen::MatrixXd& B = problem_.B[k];
      B << cs * dt, 0.0, sn * dt, 0.0, std::tan(dr) / L * dt,
          r.v_mps / (L * std::cos(dr) * std::cos(dr)) * dt;
      // Affine term: the model's step from the reference minus the next reference.
      const ReferenceState& n = ref[k + 1];
      problem_.c[k] << r.x_m + (r.v_mps * cs - r.vy_mps * sn) * dt - n.x_m,
          r.y_m + (r.v_mps * sn + r.vy_mps * cs) * dt - n.y_m,
          r.yaw_rad + r.v_mps * std::tan(dr) / L * dt - n.yaw_rad;
      problem_.offset[k] << r.v_mps, dr;
      // Position error weighted in the reference frame of x_{k+1}: (longitudinal), lateral.
      const double cn = std::cos(n.yaw_rad), snn = std::sin(n.yaw_rad);
      Eigen::Matrix2d rot;
      rot << cn, -snn, snn, cn;
      const double scale = k + 1 == c.horizon ? c.q_terminal_scale : 1.0;
      Eigen::MatrixXd& Q = problem_.Q[k];
      Q.setZero();
      Q.topLeftCorner<2, 2>() =
          scale * rot * Eigen::Vector2d(q_longitudinal, c.q[1]).asDiagonal() * rot.transpose();
      Q(2, 2) = scale * c.q[2];
      if (c.max_lateral_accel_mps2 > 0.0) {
        // |v omega| = v^2 |tan(delta)| / L <= a: |delta| <= g(v) = atan(b / v^2), b = a L,
        // g' = -2 b v / (v^4 + b^2).
        const double b = c.max_lateral_accel_mps2 * L, v = LateralLinearizationSpeed(k, r.v_mps);
        SetLateralAccelRows(k, v, std::atan(b / (v * v)), -2.0 * b * v / (v * v * v * v + b * b),
                            1.0);
      }
    }
    problem_.previous_input = Eigen::Vector2d(previous[0], previous_steer);
  }
  std::vector<Pose2> Poses(const std::vector<ReferenceState>& ref,
                           const Eigen::VectorXd& x) const override {
    std::vector<Pose2> out;
    for (int k = 1; k <= config().horizon; ++k) {
      const Eigen::Vector3d e = x.segment<3>(3 * (k - 1));
      out.push_back({ref[k].x_m + e[0], ref[k].y_m + e[1], ref[k].yaw_rad + e[2]});
    }
    return out;
  }
  Eigen::Vector2d ToVOmega(const Eigen::Vector2d& w) const override {
    return {w[0], YawRateFromSteering(config().vehicle, SteerSpeed(w[0]), w[1])};
  }
  Eigen::Vector2d ToModelInput(const Eigen::Vector2d& a) const override { return a; }
};

}  // namespace

std::unique_ptr<TrackingController> CreateAgmpc(const ControllerConfig& c) {
  return std::make_unique<Agmpc>(c);
}
std::unique_ptr<TrackingController> CreateLinearMpc(const ControllerConfig& c) {
  return std::make_unique<LinearMpc>(c);
}

}  // namespace strnav::vehicle
