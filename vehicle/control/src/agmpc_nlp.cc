// A-GMPC as a full nonlinear program: the exact SE(2) motion and the exact Log error
// (no linearization of the paper's error dynamics), solved by an NLP backend.
//
// Single shooting over z = [v_0, omega_0, ..., v_{N-1}, omega_{N-1}]:
//   T_0 = T (measured),  T_{k+1} = T_k Exp(tau_k),  tau_k = dt [v_k, 0, omega_k]
//   (constant inputs over a step: the exact unicycle/bicycle arc),
//   e_k = Log(T_ref,k^-1 T_k),
//   f(z) = sum_k e_k' Q_k e_k + sum_k ||u_k - u_ref,k||_R^2 + sum_k ||u_k - u_{k-1}||_Rd^2,
// subject to 0 <= v_k <= v_max, |omega_k| <= omega_max, |omega_k| <= v_k tan(delta_max)/L
// (and the optional increment bounds). Derivatives: right-perturbation sensitivities
//   S_{k+1} = Ad(Exp(tau_k))^-1 S_k + Jr(tau_k) dtau_k/dz,   de_k/dz = Jr^-1(e_k) S_k,
// giving the exact gradient and the Gauss-Newton Hessian (the constraints are linear,
// so the Lagrangian's Hessian is that of f, except for the optional lateral rows below). Warm
// start: the shifted previous plan, and with nlp_warm_start primal_dual its multipliers, shifted
// alike. With ControllerConfig::curvature_input the second input is s = V0 kappa (kappa =
// tan(delta) / L) and omega = v s / V0 of the inputs acting (exact); |s| <= V0
// tan(delta_max) / L is a variable bound and the coupling rows go.
// ControllerConfig::max_lateral_accel_mps2 adds per step the row -a <= v_k omega_k <= a
// (nonlinear: its Jacobian at z and its Hessian, times the multiplier, join the
// Lagrangian's).
#include <algorithm>
#include <chrono>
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

class AgmpcNlp final : public MpcTrackerBase {
 public:
  explicit AgmpcNlp(const ControllerConfig& c) : MpcTrackerBase(c) {
    const std::string name = c.solver == "active_set" ? "ipopt" : c.solver;
    opt::Error e;
    solver_ = opt::CreateNlpSolver(name, &e);
    if (!solver_) throw std::invalid_argument("controller config: solver: " + e.message);
    const int N = c.horizon, n = 2 * N;
    curvature_ = c.curvature_input;
    Q_ = Eigen::Vector3d(c.q[0], c.q[1], c.q[2]).asDiagonal();
    lag_[0] = opt::InputLagCoefficients(c.speed_tau_s, c.dt_s);
    lag_[1] = opt::InputLagCoefficients(c.steer_tau_s, c.dt_s);
    R_ = Eigen::Vector2d(c.r[0], c.r[1]);
    Rd_ = Eigen::Vector2d(c.r_delta[0], c.r_delta[1]);
    const double wmax = MaxOmega(), k = MaxCurvature();
    nlp_.x_lower.resize(n);
    nlp_.x_upper.resize(n);
    for (int i = 0; i < N; ++i) {  // (curvature_input: the bound on s is set per solve)
      nlp_.x_lower.segment<2>(2 * i) << 0.0, -wmax;
      nlp_.x_upper.segment<2>(2 * i) << c.vehicle.max_speed_mps, wmax;
    }
    // Rows: per step  omega - k v <= 0,  -omega - k v <= 0  (not with curvature_input,
    // whose bound on kappa is a variable bound) and optionally the increments
    // v_k - v_{k-1},  omega_k - omega_{k-1}  (v_{-1} = previous: constant).
    const bool inc =
        c.max_accel_mps2 > 0.0 || c.max_turn_rate_rate > 0.0 || c.steer_rate_limit_radps > 0.0;
    coupling_rows_ = c.curvature_input ? 0 : 2;
    // ControllerConfig::max_lateral_accel_mps2: one row per step, -a <= v omega <= a
    // (omega = v s / V0 with curvature_input), exact.
    lateral_rows_ = c.max_lateral_accel_mps2 > 0.0 ? 1 : 0;
    const int rows_per = coupling_rows_ + lateral_rows_ + (inc ? 2 : 0);
    nlp_.c_lower.setConstant(N * rows_per, -kInf);
    nlp_.c_upper.setZero(N * rows_per);
    const double da = c.max_accel_mps2 > 0.0 ? c.max_accel_mps2 * c.dt_s : kInf;
    const double dw = c.max_turn_rate_rate > 0.0 ? c.max_turn_rate_rate * c.dt_s : kInf;
    for (int i = 0; i < N; ++i) {
      const int r = rows_per * i, rl = r + coupling_rows_, ri = rl + lateral_rows_;
      for (int j = 0; j < coupling_rows_; ++j) {
        jac_rows_.insert(jac_rows_.end(), {r + j, r + j});
        jac_cols_.insert(jac_cols_.end(), {2 * i, 2 * i + 1});
        jac_vals_.insert(jac_vals_.end(), {-k, j == 0 ? 1.0 : -1.0});
      }
      if (lateral_rows_ > 0) {  // its two entries are evaluated at z (the jacobian callback)
        nlp_.c_lower[rl] = -c.max_lateral_accel_mps2;
        nlp_.c_upper[rl] = c.max_lateral_accel_mps2;
        lateral_jac_.push_back(static_cast<int>(jac_vals_.size()));
        jac_rows_.insert(jac_rows_.end(), {rl, rl});
        jac_cols_.insert(jac_cols_.end(), {2 * i, 2 * i + 1});
        jac_vals_.insert(jac_vals_.end(), {0.0, 0.0});
      }
      if (inc) {
        for (int j : {0, 1}) {
          nlp_.c_lower[ri + j] = -(j == 0 ? da : dw);
          nlp_.c_upper[ri + j] = j == 0 ? da : dw;
          jac_rows_.push_back(ri + j);
          jac_cols_.push_back(2 * i + j);
          jac_vals_.push_back(1.0);
          if (i > 0) {
            jac_rows_.push_back(ri + j);
            jac_cols_.push_back(2 * (i - 1) + j);
            jac_vals_.push_back(-1.0);
          }
        }
      }
    }
    rows_per_ = rows_per;
    nlp_.jacobian_rows = jac_rows_;
    nlp_.jacobian_cols = jac_cols_;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        nlp_.hessian_rows.push_back(i);
        nlp_.hessian_cols.push_back(j);
      }
    }
    nlp_.objective = [this](const opt::ConstVectorRef& z, double* f) {
      return Evaluate(z, f, nullptr, nullptr);
    };
    nlp_.gradient = [this](const opt::ConstVectorRef& z, opt::VectorRef g) {
      double f;
      Eigen::VectorXd grad(z.size());
      if (!Evaluate(z, &f, &grad, nullptr)) return false;
      g = grad;
      return true;
    };
    nlp_.constraints = [this](const opt::ConstVectorRef& z, opt::VectorRef cv) {
      const int N = config().horizon;
      const double kk = MaxCurvature();
      for (int i = 0; i < N; ++i) {
        const double v = z[2 * i], w = z[2 * i + 1];
        const int r = rows_per_ * i, ri = r + coupling_rows_ + lateral_rows_;
        if (coupling_rows_ > 0) {
          cv[r] = w - kk * v;
          cv[r + 1] = -w - kk * v;
        }
        if (lateral_rows_ > 0) cv[r + coupling_rows_] = LateralAccel(v, w);
        if (rows_per_ > ri - r) {
          const double pv = i > 0 ? z[2 * i - 2] : previous_[0];
          const double pw = i > 0 ? z[2 * i - 1] : previous_[1];
          cv[ri] = v - pv;
          cv[ri + 1] = w - pw;
        }
      }
      return true;
    };
    nlp_.jacobian = [this](const opt::ConstVectorRef& z, opt::VectorRef vals) {
      for (size_t i = 0; i < jac_vals_.size(); ++i) vals[i] = jac_vals_[i];
      for (size_t i = 0; i < lateral_jac_.size(); ++i) {  // d(v omega)/d(v, w)
        const double v = z[2 * i], w = z[2 * i + 1];
        vals[lateral_jac_[i]] = curvature_ ? 2.0 * v * w / scale_speed_ : w;
        vals[lateral_jac_[i] + 1] = curvature_ ? v * v / scale_speed_ : v;
      }
      return true;
    };
    nlp_.hessian = [this](const opt::ConstVectorRef& z, double sigma,
                          const opt::ConstVectorRef& lambda, opt::VectorRef vals) {
      double f;
      Eigen::MatrixXd H(z.size(), z.size());
      if (!Evaluate(z, &f, nullptr, &H)) return false;
      H *= sigma;
      // + lambda_i Hess c_i of the lateral rows: d2(v omega) / dv domega = 1; with
      // curvature_input d2(v^2 s / V0) / dv^2 = 2 s / V0, / dv ds = 2 v / V0.
      for (int i = 0; lateral_rows_ > 0 && i < config().horizon; ++i) {
        const double l = lambda[rows_per_ * i + coupling_rows_];
        const double v = z[2 * i], w = z[2 * i + 1];
        if (curvature_) {
          H(2 * i, 2 * i) += l * 2.0 * w / scale_speed_;
          H(2 * i + 1, 2 * i) += l * 2.0 * v / scale_speed_;
        } else {
          H(2 * i + 1, 2 * i) += l;
        }
      }
      int idx = 0;
      for (int i = 0; i < z.size(); ++i)
        for (int j = 0; j <= i; ++j) vals[idx++] = H(i, j);
      return true;
    };
    options_.max_iterations = 200;
    options_.tolerance = 1e-7;
    options_.constraint_tolerance = 1e-9;
    options_.time_limit_s =
        c.wall_clock_budget ? c.time_budget_s : std::numeric_limits<double>::infinity();
    options_.algorithm = "slsqp";
    if (name == "ipopt") options_.backend_options.push_back({"mumps_mem_percent", 5});
  }
  std::string Name() const override { return "agmpc_nlp"; }

  /// The objective of the NLP at z for the current problem (tests compare optima).
  bool Evaluate(const opt::ConstVectorRef& z, double* f, Eigen::VectorXd* grad,
                Eigen::MatrixXd* hess) const {
    const ControllerConfig& c = config();
    const int N = c.horizon, n = 2 * N;
    const double dt = c.dt_s;
    if (!z.allFinite()) return false;
    double cost = 0.0;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
    if (hess) hess->setZero(n, n);
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(3, n);  // d(right perturbation of T_k)/dz
    opt::SE2 T = start_;
    const std::vector<Eigen::Vector2d>& ue = EffectiveInputs(z);
    for (int k = 0; k < N; ++k) {
      // Twist (v, v_y, omega) with the slip model's v_y = -k v^2 omega (0 by default),
      // of the inputs acting over the step (the commands, or through the lags).
      // curvature_input: ue = (v, s), omega = v s / V0 (exact, no linearization).
      const double vk = ue[k][0], ks = config().slip_coefficient_s2pm;
      const double wk = TurnRate(vk, ue[k][1]);
      const Eigen::Vector3d tau(dt * vk, -dt * ks * vk * vk * wk, dt * wk);
      const opt::SE2 step = opt::SE2::Exp(tau);
      if (grad || hess) {
        const Eigen::Matrix3d jr = opt::SE2::Jr(tau);
        S = step.Inverse().Adjoint() * S;
        Eigen::Vector3d dv = dt * (jr.col(0) - 2.0 * ks * vk * wk * jr.col(1));
        Eigen::Vector3d dw = dt * (jr.col(2) - ks * vk * vk * jr.col(1));
        if (curvature_) {  // d omega / dv = s / V0, d omega / ds = v / V0
          dv += (ue[k][1] / scale_speed_) * dw;
          dw *= vk / scale_speed_;
        }
        // d ue_k / d z_i: 1 - b (i = k), b (1 - a) a^(k-1-i) (i < k); see
        // opt::AugmentWithInputLag. Without a lag only z_k acts.
        S.col(2 * k) += (1.0 - lag_[0].b) * dv;
        S.col(2 * k + 1) += (1.0 - lag_[1].b) * dw;
        for (int j = 0; j < 2; ++j) {
          const opt::LagCoefficients& l = lag_[j];
          if (l.b == 0.0) continue;
          double f = l.b * (1.0 - l.a);
          for (int i = k - 1; i >= 0; --i, f *= l.a) S.col(2 * i + j) += f * (j == 0 ? dv : dw);
        }
      }
      T = T * step;
      const Eigen::Vector3d e = (ref_T_[k + 1].Inverse() * T).Log();
      const Eigen::Matrix3d& Qk = k + 1 == N ? Qn_ : Q_;
      cost += e.dot(Qk * e);
      if (grad || hess) {
        const Eigen::MatrixXd J = opt::SE2::JrInv(e) * S;
        if (grad) g += 2.0 * J.transpose() * (Qk * e);
        if (hess) hess->noalias() += 2.0 * J.transpose() * Qk * J;
      }
      for (int j = 0; j < 2; ++j) {
        const double du = z[2 * k + j] - uref_[k][j];
        const double prev = k > 0 ? z[2 * (k - 1) + j] : previous_[j];
        const double dd = z[2 * k + j] - prev;
        cost += R_[j] * du * du + Rd_[j] * dd * dd;
        g[2 * k + j] += 2.0 * R_[j] * du + 2.0 * Rd_[j] * dd;
        if (k > 0) g[2 * (k - 1) + j] -= 2.0 * Rd_[j] * dd;
        if (hess) {
          (*hess)(2 * k + j, 2 * k + j) += 2.0 * (R_[j] + Rd_[j]);
          if (k > 0) {
            (*hess)(2 * (k - 1) + j, 2 * (k - 1) + j) += 2.0 * Rd_[j];
            (*hess)(2 * k + j, 2 * (k - 1) + j) -= 2.0 * Rd_[j];
            (*hess)(2 * (k - 1) + j, 2 * k + j) -= 2.0 * Rd_[j];
          }
        }
      }
    }
    *f = cost;
    if (grad) *grad = g;
    return std::isfinite(cost);
  }

  /// The turn rate of an input (v, w): omega = w, with curvature_input v s / V0 (w = s).
  double TurnRate(double v, double w) const { return curvature_ ? v * w / scale_speed_ : w; }
  /// max_lateral_accel_mps2: v omega of the commanded step (v, w) (w = s with curvature_input).
  double LateralAccel(double v, double w) const {
    return curvature_ ? v * v * w / scale_speed_ : v * w;
  }

  /// The inputs acting over each step for the commands z: z itself, or through the
  /// known actuator lags from achieved0_ (opt::AugmentWithInputLag's discretization).
  const std::vector<Eigen::Vector2d>& EffectiveInputs(const opt::ConstVectorRef& z) const {
    const int N = config().horizon;
    effective_.resize(N);
    Eigen::Vector2d p = achieved0_;
    for (int k = 0; k < N; ++k) {
      const Eigen::Vector2d w = z.segment<2>(2 * k);
      for (int j = 0; j < 2; ++j) {
        effective_[k][j] = lag_[j].b * p[j] + (1.0 - lag_[j].b) * w[j];
        p[j] = lag_[j].a * p[j] + (1.0 - lag_[j].a) * w[j];
      }
    }
    return effective_;
  }

 protected:
  Solution Solve(const std::vector<ReferenceState>& ref, const Pose2& start,
                 const Eigen::Vector2d& previous, double previous_steer) override {
    const ControllerConfig& c = config();
    const int N = c.horizon;
    const double kappa_max = MaxCurvature();
    // curvature_input (as agmpc's): s = V0 kappa, V0 the first reference speed.
    scale_speed_ = curvature_ ? CurvatureScaleSpeed(ref) : 1.0;
    start_ = opt::SE2(start.x_m, start.y_m, start.yaw_rad);
    ref_T_.resize(N + 1);
    uref_.resize(N);
    for (int k = 0; k <= N; ++k) ref_T_[k] = opt::SE2(ref[k].x_m, ref[k].y_m, ref[k].yaw_rad);
    for (int k = 0; k < N; ++k) {
      uref_[k] = {ref[k].v_mps, ref[k].omega_radps};
      if (curvature_) {  // the reference curvature, bounded
        uref_[k][1] = scale_speed_ * ReferenceCurvature(ref[k]);
        nlp_.x_lower[2 * k + 1] = -scale_speed_ * kappa_max;
        nlp_.x_upper[2 * k + 1] = scale_speed_ * kappa_max;
      } else if (c.reference_input ==
                 ReferenceInput::kFeasible) {  // see ControllerConfig::reference_input
        const double lim = std::min(MaxOmega(), MaxYawRate(c.vehicle, ref[k].v_mps));
        uref_[k][1] = std::clamp(uref_[k][1], -lim, lim);
      }
    }
    const int increment_row = coupling_rows_ + lateral_rows_;  // of each step's block
    if (rows_per_ > increment_row) {  // the increment rows; the first from the previous command
      const double da = c.max_accel_mps2 > 0.0 ? c.max_accel_mps2 * c.dt_s : kInf;
      const double dw0 = c.max_turn_rate_rate > 0.0 ? c.max_turn_rate_rate * c.dt_s : kInf;
      const double dw = std::min(dw0, curvature_ ? SteerRateCurvatureIncrement(scale_speed_)
                                                 : SteerRateTurnIncrement(ref, previous));
      for (int k = 0; k < N; ++k) {
        const double scale = k == 0 ? FirstStepFraction() : 1.0;
        const int ri = rows_per_ * k + increment_row;
        nlp_.c_lower.segment<2>(ri) << -scale * da, -scale * dw;
        nlp_.c_upper.segment<2>(ri) << scale * da, scale * dw;
      }
    }
    Qn_ = c.q_terminal_scale * Q_;
    const Eigen::Vector2d& a = AchievedAtStart();  // (v, delta) -> (v, omega) or (v, s)
    if (curvature_) {
      previous_ = {previous[0], TurnInputOfSteering(scale_speed_, previous_steer)};
      achieved0_ = {a[0], TurnInputOfSteering(scale_speed_, a[1])};
    } else {
      previous_ = previous;
      achieved0_ = {a[0], YawRateFromSteering(c.vehicle, a[0], a[1])};
    }
    // Start: the previous plan shifted by one step, else the reference inputs; projected
    // into the bounds and the coupling.
    nlp_.x0.resize(2 * N);
    for (int k = 0; k < N; ++k) {
      Eigen::Vector2d u = uref_[k];
      if (static_cast<int>(warm_.size()) == N) {
        u = warm_[std::min(k + 1, N - 1)];
        if (curvature_) u[1] *= scale_speed_ / warm_scale_;  // the same kappa
      }
      u[0] = std::clamp(u[0], nlp_.x_lower[2 * k], nlp_.x_upper[2 * k]);
      double wk = std::min(nlp_.x_upper[2 * k + 1], curvature_ ? kInf : u[0] * kappa_max);
      if (lateral_rows_ > 0 && u[0] > 0.0) {  // |LateralAccel| <= a
        wk = std::min(wk, c.max_lateral_accel_mps2 / LateralAccel(u[0], 1.0));
      }
      u[1] = std::clamp(u[1], -wk, wk);
      nlp_.x0.segment<2>(2 * k) = u;
    }
    // Dual warm start (config nlp_warm_start "primal_dual"): the previous solution's
    // multipliers shifted by one step like its inputs, Ipopt's warm_start_init_point.
    const bool dual = c.nlp_warm_start == NlpWarmStart::kPrimalDual &&
                      static_cast<int>(warm_.size()) == N &&
                      warm_lambda_.size() == nlp_.c_lower.size() && warm_bounds_.size() == 2 * N;
    options_.warm_start = dual;
    if (dual) {
      const int r = rows_per_;
      nlp_.lambda0.resize(warm_lambda_.size());
      nlp_.bound_multipliers0.resize(2 * N);
      for (int k = 0; k < N; ++k) {
        const int from = std::min(k + 1, N - 1);
        nlp_.lambda0.segment(r * k, r) = warm_lambda_.segment(r * from, r);
        nlp_.bound_multipliers0.segment<2>(2 * k) = warm_bounds_.segment<2>(2 * from);
      }
    } else {
      nlp_.lambda0.resize(0);
      nlp_.bound_multipliers0.resize(0);
    }
    Solution s;
    const opt::Error e = solver_->Solve(nlp_, options_, &sol_);
    if (!e.ok()) {
      s.Fail("NLP", e.message);
      return s;
    }
    if (!s.Take(sol_.summary, "NLP", sol_.summary.backend_message)) return s;
    s.plan.resize(N);
    opt::SE2 T = start_;
    double yaw = start.yaw_rad;
    const std::vector<Eigen::Vector2d>& ue = EffectiveInputs(sol_.x);
    warm_.resize(N);
    warm_scale_ = scale_speed_;
    for (int k = 0; k < N; ++k) {
      warm_[k] = sol_.x.segment<2>(2 * k);
      s.plan[k] = warm_[k];
      // curvature_input: the turn rate at the speed the steering is converted at.
      s.plan[k][1] = TurnRate(SteerSpeed(warm_[k][0]), warm_[k][1]);
      const double w = TurnRate(ue[k][0], ue[k][1]);
      const double vy = -c.slip_coefficient_s2pm * ue[k][0] * ue[k][0] * w;
      T = T * opt::SE2::Exp(Eigen::Vector3d(c.dt_s * ue[k][0], c.dt_s * vy, c.dt_s * w));
      yaw += c.dt_s * w;
      s.predicted.push_back({T.x(), T.y(), yaw});
    }
    warm_lambda_ = sol_.lambda;
    warm_bounds_ = sol_.bound_multipliers;
    return s;
  }
  void ResetSolver() override {
    solver_->Reset();
    warm_.clear();
    warm_lambda_.resize(0);
    warm_bounds_.resize(0);
  }

 private:
  std::unique_ptr<opt::NlpSolver> solver_;
  opt::NlpProblem nlp_;
  opt::NlpOptions options_;
  opt::NlpSolution sol_;
  std::vector<int> jac_rows_, jac_cols_;
  std::vector<double> jac_vals_;
  int rows_per_ = 2;
  int coupling_rows_ = 2;  ///< the Ackermann coupling rows per step (0 with curvature_input)
  int lateral_rows_ = 0;   ///< the lateral-acceleration row per step (max_lateral_accel_mps2)
  std::vector<int> lateral_jac_;  ///< per step: where its two Jacobian entries are
  /// ControllerConfig::curvature_input: the second input is s = V0 kappa.
  bool curvature_ = false;
  double scale_speed_ = 1.0;  ///< V0 (1 without curvature_input)
  Eigen::Matrix3d Q_, Qn_;
  Eigen::Vector2d R_, Rd_, previous_;
  /// The known lags of (v, omega) or (v, s) (ControllerConfig::speed_tau_s, steer_tau_s)
  /// and the achieved inputs at the start.
  opt::LagCoefficients lag_[2];
  Eigen::Vector2d achieved0_{0.0, 0.0};
  mutable std::vector<Eigen::Vector2d> effective_;
  opt::SE2 start_;
  std::vector<opt::SE2> ref_T_;
  std::vector<Eigen::Vector2d> uref_;
  std::vector<Eigen::Vector2d> warm_;
  /// The V0 warm_'s second inputs are scaled by (the last solved problem's, not the
  /// last formulated one's: a failed solve keeps warm_).
  double warm_scale_ = 1.0;
  Eigen::VectorXd warm_lambda_, warm_bounds_;  ///< the last solution's multipliers
};

}  // namespace

std::unique_ptr<TrackingController> CreateAgmpcNlp(const ControllerConfig& c) {
  return std::make_unique<AgmpcNlp>(c);
}

}  // namespace strnav::vehicle
