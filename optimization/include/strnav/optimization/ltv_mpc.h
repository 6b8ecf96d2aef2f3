// Condensing of a linear time-varying MPC problem into a dense QpProblem.
//
// The prediction model, for k = 0 .. N-1,
//   x_{k+1} = A_k x_k + B_k u_k + c_k,
// where x is the (error) state and u the input in the model's coordinates (for the
// A-GMPC of the STR Robot paper, Sec. III-C: xi and u~ = u - u_ref). The controller's
// actual input is w_k = u_k + o_k with a known per-step offset o_k (u_ref), so that
// bounds and input-rate costs apply to what the actuators receive. Cost:
//   J = sum_{k=1..N} x_k' Q_k x_k  +  sum_{k=0..N-1} u_k' R u_k
//     + sum_{k=0..N-1} (w_k - w_{k-1})' R_delta (w_k - w_{k-1}),   w_{-1} = previous input
// subject to  input_lower <= w_k <= input_upper  and
//             input_rows_lower <= G w_k <= input_rows_upper     (every k)
//             step_rows_lower[k] <= G_k w_k <= step_rows_upper[k] (optional, per step,
//             e.g. a nonlinear bound linearized about a previous plan)
//             increment_lower <= w_k - w_{k-1} <= increment_upper (every k, k = 0 scaled
//             by first_increment_scale; optional,
//             e.g. an acceleration limit: with w_{-1} outside what one step can
//             leave, the problem is infeasible).
// The R_delta term is the input-increment augmentation of the paper (its Eqs. for the
// augmented state [xi_k; u~_{k-1}] and the increments Delta u_k); with R_delta empty
// the problem is the plain MPC.
//
// Two choices of decision variables give the same optimum (a test checks it):
//  - kInputs (default): z = [u_0; ...; u_{N-1}]; the input bounds are variable bounds
//    and only the G rows are rows of A. Fastest for the active-set solver.
//  - kIncrements: z = [Delta w_0; ...; Delta w_{N-1}], the paper's augmented form;
//    w_k = w_{-1} + sum_{j<=k} Delta w_j, so the input bounds become rows of A.
// The QP is  min 0.5 z'Hz + g'z  with  H = 2 (S'QS + R + D'R_delta D), so that
// 0.5 z'Hz + g'z = J - J(z = 0 part that does not depend on z).
//
// Cost of condensing in kInputs: O(N^2 (nx^2 nu + nx nu^2)) through the backward
// recursion Lambda_m = Q_m + A_m' Lambda_{m+1} A_m (no dense S'QS product).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "strnav/optimization/qp_problem.h"
#include "strnav/optimization/status.h"

namespace strnav::opt {

struct LtvMpcProblem {
  Eigen::VectorXd x0;                   ///< nx, the current (error) state
  std::vector<Eigen::MatrixXd> A;       ///< N matrices nx x nx
  std::vector<Eigen::MatrixXd> B;       ///< N matrices nx x nu
  std::vector<Eigen::VectorXd> c;       ///< N vectors nx, or empty (no affine term)
  std::vector<Eigen::MatrixXd> Q;       ///< N matrices (for x_1..x_N) or 1 (all steps)
  Eigen::MatrixXd R;                    ///< nu x nu
  Eigen::MatrixXd R_delta;              ///< nu x nu, or empty (no increment cost)
  std::vector<Eigen::VectorXd> offset;  ///< N vectors nu (w = u + o), or empty (o = 0)
  Eigen::VectorXd previous_input;       ///< nu: w_{-1}; needed with R_delta or kIncrements
  Eigen::VectorXd input_lower;          ///< nu, may be -inf; empty: none
  Eigen::VectorXd input_upper;          ///< nu, may be +inf; empty: none
  Eigen::MatrixXd input_rows;           ///< G, r x nu (r may be 0)
  Eigen::VectorXd input_rows_lower;     ///< r
  Eigen::VectorXd input_rows_upper;     ///< r
  /// Per-step rows G_k (N matrices r_s x nu, the same r_s at every step), or empty (none);
  /// each step's QP rows are G's then G_k's.
  std::vector<Eigen::MatrixXd> step_rows;
  std::vector<Eigen::VectorXd> step_rows_lower;  ///< N vectors r_s (with step_rows)
  std::vector<Eigen::VectorXd> step_rows_upper;  ///< N vectors r_s
  Eigen::VectorXd increment_lower;               ///< nu, may be -inf; empty: none
  Eigen::VectorXd increment_upper;               ///< nu, may be +inf; empty: none
  /// The first increment w_0 - w_{-1} is bounded by first_increment_scale times the
  /// increment bounds: a receding-horizon controller called every T < dt scales a
  /// rate bound given per step dt by T / dt (w_{-1} was sent T ago).
  double first_increment_scale = 1.0;

  int horizon() const { return static_cast<int>(A.size()); }
  int num_states() const { return static_cast<int>(x0.size()); }
  int num_inputs() const { return B.empty() ? 0 : static_cast<int>(B[0].cols()); }
};

enum class MpcVariables { kInputs, kIncrements };

/// Checks sizes, finiteness and bounds; the message names the field (e.g. "B[3]").
Error Validate(const LtvMpcProblem& problem, MpcVariables variables = MpcVariables::kInputs);

/// Builds the dense QP (fills every field of *qp, reusing its storage).
Error Condense(const LtvMpcProblem& problem, MpcVariables variables, QpProblem* qp);

/// The actual inputs w_0..w_{N-1} (stacked, N*nu) of a QP solution z.
Eigen::VectorXd ActualInputs(const LtvMpcProblem& problem, MpcVariables variables,
                             const Eigen::VectorXd& z);

/// The predicted states x_1..x_N (stacked, N*nx) for model inputs u (stacked, N*nu).
Eigen::VectorXd PredictStates(const LtvMpcProblem& problem, const Eigen::VectorXd& u);

/// J of the header for model inputs u (stacked), by simulation (for tests and checks).
double MpcCost(const LtvMpcProblem& problem, const Eigen::VectorXd& u);

/// First-order input lag (beyond the paper): the actual inputs w reach the model
/// through actuators p' = (w - p) / tau_i (tau_i = 0: no lag on input i). With w held
/// over a step of dt, the lag integrates exactly to
///   p_{k+1} = a p_k + (1 - a) w_k,            a = exp(-dt / tau),
/// and the input acting on the model, averaged over the step, is
///   p_bar_k = b p_k + (1 - b) w_k,            b = tau (1 - a) / dt
/// (both diagonal over the inputs; a = b = 0 without lag). Substituting p_bar_k for
/// w_k in x_{k+1} = A_k x_k + B_k (w_k - o_k) + c_k gives the augmented model on the
/// state [x; p] (nx + nu) with the same decision variables u_k = w_k - o_k:
///   x_{k+1} = A_k x_k + B_k b p_k + B_k (1 - b) u_k + c_k - B_k b o_k,
///   p_{k+1} = a p_k + (1 - a) u_k + (1 - a) o_k.
/// The cost does not weight p (Q padded with zeros); bounds, R and R_delta stay on
/// the actual inputs w. `achieved0` is p_0 (the actuators' state at x_0). The
/// coefficients of one input:
struct LagCoefficients {
  double a = 0.0, b = 0.0;
};
LagCoefficients InputLagCoefficients(double tau_s, double dt_s);

/// Writes the augmented problem of `problem` (see above) into *out (reusing its
/// storage). tau_s and achieved0 have num_inputs() entries, tau_s >= 0; the message
/// names what is wrong.
Error AugmentWithInputLag(const LtvMpcProblem& problem, const Eigen::VectorXd& tau_s, double dt_s,
                          const Eigen::VectorXd& achieved0, LtvMpcProblem* out);

}  // namespace strnav::opt
