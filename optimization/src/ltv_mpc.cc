#include "strnav/optimization/ltv_mpc.h"

#include <cmath>
#include <string>

namespace strnav::opt {
namespace {

Error Fail(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

std::string Dims(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

Error CheckMatrix(const Eigen::MatrixXd& m, const std::string& name, Eigen::Index rows,
                  Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) {
    return Fail(ErrorCode::kDimensionMismatch, name + " is " + Dims(m) + ", expected " +
                                                   std::to_string(rows) + "x" +
                                                   std::to_string(cols));
  }
  if (!m.allFinite()) return Fail(ErrorCode::kNonFinite, name + " has a non-finite entry");
  return Error::Ok();
}

Error CheckBounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const std::string& lo_name,
                  const std::string& hi_name, Eigen::Index size) {
  if (lo.size() != size || hi.size() != size) {
    return Fail(ErrorCode::kDimensionMismatch,
                lo_name + "/" + hi_name + " need size " + std::to_string(size) + ", got " +
                    std::to_string(lo.size()) + "/" + std::to_string(hi.size()));
  }
  for (Eigen::Index i = 0; i < size; ++i) {
    if (std::isnan(lo[i]) || std::isnan(hi[i])) {
      return Fail(ErrorCode::kNonFinite, lo_name + "[" + std::to_string(i) + "] or " + hi_name +
                                             "[" + std::to_string(i) + "] is NaN");
    }
    if (lo[i] > hi[i]) {
      return Fail(ErrorCode::kInvalidBounds,
                  lo_name + "[" + std::to_string(i) + "] = " + std::to_string(lo[i]) + " > " +
                      hi_name + "[" + std::to_string(i) + "] = " + std::to_string(hi[i]));
    }
  }
  return Error::Ok();
}

bool NeedsPreviousInput(const LtvMpcProblem& p, MpcVariables v) {
  return p.R_delta.size() > 0 || v == MpcVariables::kIncrements || p.increment_lower.size() > 0 ||
         p.increment_upper.size() > 0;
}

const Eigen::MatrixXd& QAt(const LtvMpcProblem& p, int k) {  // Q of x_k, k = 1..N
  return p.Q.size() == 1 ? p.Q[0] : p.Q[static_cast<size_t>(k - 1)];
}

Eigen::VectorXd OffsetAt(const LtvMpcProblem& p, int k) {
  return p.offset.empty() ? Eigen::VectorXd::Zero(p.num_inputs()) : p.offset[k];
}

// The rows of step k: input_rows stacked over step_rows[k], with their bounds.
struct StepRows {
  Eigen::MatrixXd G;
  Eigen::VectorXd lower, upper;
};
int NumRows(const LtvMpcProblem& p) {
  return static_cast<int>(p.input_rows.rows() + (p.step_rows.empty() ? 0 : p.step_rows[0].rows()));
}
void RowsAt(const LtvMpcProblem& p, int k, StepRows* out) {
  const Eigen::Index r = p.input_rows.rows(), rs = NumRows(p) - r;
  out->G.resize(r + rs, p.num_inputs());
  out->lower.resize(r + rs);
  out->upper.resize(r + rs);
  if (r > 0) {
    out->G.topRows(r) = p.input_rows;
    out->lower.head(r) = p.input_rows_lower;
    out->upper.head(r) = p.input_rows_upper;
  }
  if (rs > 0) {
    out->G.bottomRows(rs) = p.step_rows[k];
    out->lower.tail(rs) = p.step_rows_lower[k];
    out->upper.tail(rs) = p.step_rows_upper[k];
  }
}

}  // namespace

Error Validate(const LtvMpcProblem& p, MpcVariables variables) {
  const int n = p.horizon();
  if (n < 1) return Fail(ErrorCode::kDimensionMismatch, "A: the horizon (A.size()) must be >= 1");
  const Eigen::Index nx = p.x0.size();
  if (nx < 1) return Fail(ErrorCode::kDimensionMismatch, "x0 is empty");
  if (!p.x0.allFinite()) return Fail(ErrorCode::kNonFinite, "x0 has a non-finite entry");
  if (p.B.size() != p.A.size()) {
    return Fail(ErrorCode::kDimensionMismatch,
                "B has " + std::to_string(p.B.size()) + " matrices, A has " + std::to_string(n));
  }
  const Eigen::Index nu = p.B[0].cols();
  if (nu < 1) return Fail(ErrorCode::kDimensionMismatch, "B[0] has no columns");
  for (int k = 0; k < n; ++k) {
    const std::string ks = "[" + std::to_string(k) + "]";
    if (Error e = CheckMatrix(p.A[k], "A" + ks, nx, nx); !e.ok()) return e;
    if (Error e = CheckMatrix(p.B[k], "B" + ks, nx, nu); !e.ok()) return e;
    if (!p.c.empty()) {
      if (p.c.size() != p.A.size()) {
        return Fail(ErrorCode::kDimensionMismatch, "c must be empty or have N vectors");
      }
      if (Error e = CheckMatrix(p.c[k], "c" + ks, nx, 1); !e.ok()) return e;
    }
    if (!p.offset.empty()) {
      if (p.offset.size() != p.A.size()) {
        return Fail(ErrorCode::kDimensionMismatch, "offset must be empty or have N vectors");
      }
      if (Error e = CheckMatrix(p.offset[k], "offset" + ks, nu, 1); !e.ok()) return e;
    }
  }
  if (p.Q.size() != 1 && p.Q.size() != p.A.size()) {
    return Fail(ErrorCode::kDimensionMismatch,
                "Q must hold 1 or N matrices, got " + std::to_string(p.Q.size()));
  }
  for (size_t k = 0; k < p.Q.size(); ++k) {
    if (Error e = CheckMatrix(p.Q[k], "Q[" + std::to_string(k) + "]", nx, nx); !e.ok()) return e;
  }
  if (Error e = CheckMatrix(p.R, "R", nu, nu); !e.ok()) return e;
  if (p.R_delta.size() > 0) {
    if (Error e = CheckMatrix(p.R_delta, "R_delta", nu, nu); !e.ok()) return e;
  }
  if (NeedsPreviousInput(p, variables)) {
    if (Error e = CheckMatrix(p.previous_input, "previous_input", nu, 1); !e.ok()) return e;
  }
  if (p.input_lower.size() > 0 || p.input_upper.size() > 0) {
    if (Error e = CheckBounds(p.input_lower, p.input_upper, "input_lower", "input_upper", nu);
        !e.ok()) {
      return e;
    }
  }
  if (!(p.first_increment_scale >= 0.0) || !std::isfinite(p.first_increment_scale)) {
    return Fail(ErrorCode::kNonFinite, "first_increment_scale must be finite and >= 0");
  }
  if (p.increment_lower.size() > 0 || p.increment_upper.size() > 0) {
    if (Error e = CheckBounds(p.increment_lower, p.increment_upper, "increment_lower",
                              "increment_upper", nu);
        !e.ok()) {
      return e;
    }
  }
  if (p.input_rows.rows() > 0) {
    if (Error e = CheckMatrix(p.input_rows, "input_rows", p.input_rows.rows(), nu); !e.ok()) {
      return e;
    }
    if (Error e = CheckBounds(p.input_rows_lower, p.input_rows_upper, "input_rows_lower",
                              "input_rows_upper", p.input_rows.rows());
        !e.ok()) {
      return e;
    }
  }
  if (!p.step_rows.empty()) {
    if (p.step_rows.size() != p.A.size() || p.step_rows_lower.size() != p.A.size() ||
        p.step_rows_upper.size() != p.A.size()) {
      return Fail(ErrorCode::kDimensionMismatch,
                  "step_rows, step_rows_lower and step_rows_upper must be empty or have N entries");
    }
    const Eigen::Index rs = p.step_rows[0].rows();
    for (int k = 0; k < n; ++k) {
      const std::string ks = "[" + std::to_string(k) + "]";
      if (Error e = CheckMatrix(p.step_rows[k], "step_rows" + ks, rs, nu); !e.ok()) return e;
      if (Error e = CheckBounds(p.step_rows_lower[k], p.step_rows_upper[k], "step_rows_lower" + ks,
                                "step_rows_upper" + ks, rs);
          !e.ok()) {
        return e;
      }
    }
  }
  return Error::Ok();
}

Error Condense(const LtvMpcProblem& p, MpcVariables variables, QpProblem* qp) {
  if (Error e = Validate(p, variables); !e.ok()) return e;
  const int N = p.horizon(), nx = p.num_states(), nu = p.num_inputs(), n = N * nu;

  // Free response xf_k (k = 0..N) and the backward recursions
  //   Lambda_m = Q_m + A_m' Lambda_{m+1} A_m,   mu_m = Q_m xf_m + A_m' mu_{m+1},
  // so that S'QS has blocks B_i' Phi(j+1, i+1)' Lambda_{j+1} B_j (i <= j) and
  // S'Q xf has blocks B_j' mu_{j+1}.
  std::vector<Eigen::VectorXd> xf(N + 1);
  xf[0] = p.x0;
  for (int k = 0; k < N; ++k) {
    xf[k + 1] = p.A[k] * xf[k];
    if (!p.c.empty()) xf[k + 1] += p.c[k];
  }
  std::vector<Eigen::MatrixXd> lambda(N + 1);
  std::vector<Eigen::VectorXd> mu(N + 1);
  lambda[N] = QAt(p, N);
  mu[N] = QAt(p, N) * xf[N];
  for (int m = N - 1; m >= 1; --m) {
    lambda[m] = QAt(p, m) + p.A[m].transpose() * lambda[m + 1] * p.A[m];
    mu[m] = QAt(p, m) * xf[m] + p.A[m].transpose() * mu[m + 1];
  }
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g(n);
  Eigen::MatrixXd Z(nx, nu);
  for (int j = 0; j < N; ++j) {
    Z.noalias() = lambda[j + 1] * p.B[j];
    H.block(j * nu, j * nu, nu, nu).noalias() = p.B[j].transpose() * Z + p.R;
    for (int i = j - 1; i >= 0; --i) {
      Z = p.A[i + 1].transpose() * Z;
      H.block(i * nu, j * nu, nu, nu).noalias() = p.B[i].transpose() * Z;
      H.block(j * nu, i * nu, nu, nu) = H.block(i * nu, j * nu, nu, nu).transpose();
    }
    g.segment(j * nu, nu).noalias() = p.B[j].transpose() * mu[j + 1];
  }
  // Increments: Delta_k = u_k - u_{k-1} + e_k,  e_0 = o_0 - w_{-1}, e_k = o_k - o_{k-1}.
  if (p.R_delta.size() > 0) {
    const Eigen::MatrixXd& Rd = p.R_delta;
    Eigen::VectorXd e_next;
    for (int k = 0; k < N; ++k) {
      const Eigen::VectorXd e_k = k == 0 ? Eigen::VectorXd(OffsetAt(p, 0) - p.previous_input)
                                         : Eigen::VectorXd(OffsetAt(p, k) - OffsetAt(p, k - 1));
      H.block(k * nu, k * nu, nu, nu) += Rd;
      g.segment(k * nu, nu) += Rd * e_k;
      if (k > 0) {
        H.block((k - 1) * nu, (k - 1) * nu, nu, nu) += Rd;
        H.block((k - 1) * nu, k * nu, nu, nu) -= Rd;
        H.block(k * nu, (k - 1) * nu, nu, nu) -= Rd;
        g.segment((k - 1) * nu, nu) -= Rd * e_k;
      }
    }
  }
  H *= 2.0;
  g *= 2.0;

  const bool has_bounds = p.input_lower.size() > 0;
  const bool has_increment_bounds = p.increment_lower.size() > 0;
  const int r = NumRows(p);
  StepRows rows_k;
  if (variables == MpcVariables::kInputs) {
    qp->H = std::move(H);
    qp->g = std::move(g);
    if (has_bounds) {
      qp->lower_x.resize(n);
      qp->upper_x.resize(n);
      for (int k = 0; k < N; ++k) {
        const Eigen::VectorXd o = OffsetAt(p, k);
        qp->lower_x.segment(k * nu, nu) = p.input_lower - o;
        qp->upper_x.segment(k * nu, nu) = p.input_upper - o;
      }
    } else {
      qp->lower_x.resize(0);
      qp->upper_x.resize(0);
    }
    const int ni = has_increment_bounds ? nu : 0, rows = r + ni;
    qp->A.setZero(N * rows, n);
    qp->lower_a.resize(N * rows);
    qp->upper_a.resize(N * rows);
    for (int k = 0; k < N; ++k) {
      const int row = k * rows;
      if (r > 0) {
        RowsAt(p, k, &rows_k);
        const Eigen::VectorXd go = rows_k.G * OffsetAt(p, k);
        qp->A.block(row, k * nu, r, nu) = rows_k.G;
        qp->lower_a.segment(row, r) = rows_k.lower - go;
        qp->upper_a.segment(row, r) = rows_k.upper - go;
      }
      if (ni > 0) {  // w_k - w_{k-1} = u_k - u_{k-1} + e_k
        const Eigen::VectorXd e_k = k == 0 ? Eigen::VectorXd(OffsetAt(p, 0) - p.previous_input)
                                           : Eigen::VectorXd(OffsetAt(p, k) - OffsetAt(p, k - 1));
        qp->A.block(row + r, k * nu, nu, nu).setIdentity();
        if (k > 0) qp->A.block(row + r, (k - 1) * nu, nu, nu) = -Eigen::MatrixXd::Identity(nu, nu);
        const double scale = k == 0 ? p.first_increment_scale : 1.0;
        qp->lower_a.segment(row + r, nu) = scale * p.increment_lower - e_k;
        qp->upper_a.segment(row + r, nu) = scale * p.increment_upper - e_k;
      }
    }
    return Error::Ok();
  }

  // kIncrements: u = T z + m, T block lower-triangular identities, m_k = w_{-1} - o_k.
  Eigen::VectorXd m(n);
  for (int k = 0; k < N; ++k) m.segment(k * nu, nu) = p.previous_input - OffsetAt(p, k);
  const Eigen::VectorXd gu = H * m + g;
  // T' X T: suffix sums over block rows, then over block columns.
  for (int i = N - 2; i >= 0; --i) H.middleRows(i * nu, nu) += H.middleRows((i + 1) * nu, nu);
  for (int j = N - 2; j >= 0; --j) H.middleCols(j * nu, nu) += H.middleCols((j + 1) * nu, nu);
  qp->g.resize(n);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(nu);
  for (int k = N - 1; k >= 0; --k) {
    acc += gu.segment(k * nu, nu);
    qp->g.segment(k * nu, nu) = acc;
  }
  qp->H = std::move(H);
  if (has_increment_bounds) {  // z is the increment itself
    qp->lower_x.resize(n);
    qp->upper_x.resize(n);
    for (int k = 0; k < N; ++k) {
      const double scale = k == 0 ? p.first_increment_scale : 1.0;
      qp->lower_x.segment(k * nu, nu) = scale * p.increment_lower;
      qp->upper_x.segment(k * nu, nu) = scale * p.increment_upper;
    }
  } else {
    qp->lower_x.resize(0);
    qp->upper_x.resize(0);
  }
  const int rows_per_step = (has_bounds ? nu : 0) + r;
  qp->A.setZero(N * rows_per_step, n);
  qp->lower_a.resize(N * rows_per_step);
  qp->upper_a.resize(N * rows_per_step);
  for (int k = 0; k < N; ++k) {
    const int row = k * rows_per_step;
    if (r > 0) RowsAt(p, k, &rows_k);
    for (int j = 0; j <= k; ++j) {
      if (has_bounds) qp->A.block(row, j * nu, nu, nu).setIdentity();
      if (r > 0) qp->A.block(row + (has_bounds ? nu : 0), j * nu, r, nu) = rows_k.G;
    }
    if (has_bounds) {
      qp->lower_a.segment(row, nu) = p.input_lower - p.previous_input;
      qp->upper_a.segment(row, nu) = p.input_upper - p.previous_input;
    }
    if (r > 0) {
      const Eigen::VectorXd gw = rows_k.G * p.previous_input;
      qp->lower_a.segment(row + (has_bounds ? nu : 0), r) = rows_k.lower - gw;
      qp->upper_a.segment(row + (has_bounds ? nu : 0), r) = rows_k.upper - gw;
    }
  }
  return Error::Ok();
}

Eigen::VectorXd ActualInputs(const LtvMpcProblem& p, MpcVariables variables,
                             const Eigen::VectorXd& z) {
  const int N = p.horizon(), nu = p.num_inputs();
  Eigen::VectorXd w(N * nu);
  if (variables == MpcVariables::kInputs) {
    for (int k = 0; k < N; ++k) w.segment(k * nu, nu) = z.segment(k * nu, nu) + OffsetAt(p, k);
  } else {
    Eigen::VectorXd acc = p.previous_input;
    for (int k = 0; k < N; ++k) {
      acc += z.segment(k * nu, nu);
      w.segment(k * nu, nu) = acc;
    }
  }
  return w;
}

Eigen::VectorXd PredictStates(const LtvMpcProblem& p, const Eigen::VectorXd& u) {
  const int N = p.horizon(), nx = p.num_states(), nu = p.num_inputs();
  Eigen::VectorXd x(N * nx);
  Eigen::VectorXd xk = p.x0;
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd next = p.A[k] * xk + p.B[k] * u.segment(k * nu, nu);
    if (!p.c.empty()) next += p.c[k];
    x.segment(k * nx, nx) = next;
    xk = next;
  }
  return x;
}

double MpcCost(const LtvMpcProblem& p, const Eigen::VectorXd& u) {
  const int N = p.horizon(), nx = p.num_states(), nu = p.num_inputs();
  const Eigen::VectorXd x = PredictStates(p, u);
  double j = 0.0;
  for (int k = 0; k < N; ++k) {
    const Eigen::VectorXd xk = x.segment(k * nx, nx), uk = u.segment(k * nu, nu);
    j += xk.dot(QAt(p, k + 1) * xk) + uk.dot(p.R * uk);
    if (p.R_delta.size() > 0) {
      const Eigen::VectorXd w = uk + OffsetAt(p, k);
      const Eigen::VectorXd w_prev =
          k == 0 ? p.previous_input
                 : Eigen::VectorXd(u.segment((k - 1) * nu, nu) + OffsetAt(p, k - 1));
      j += (w - w_prev).dot(p.R_delta * (w - w_prev));
    }
  }
  return j;
}

LagCoefficients InputLagCoefficients(double tau, double dt) {
  if (!(tau > 0.0)) return {};
  const double a = std::exp(-dt / tau);
  return {a, tau * (1.0 - a) / dt};
}

Error AugmentWithInputLag(const LtvMpcProblem& p, const Eigen::VectorXd& tau, double dt,
                          const Eigen::VectorXd& achieved0, LtvMpcProblem* out) {
  if (Error e = Validate(p); !e.ok()) return e;
  const int N = p.horizon(), nx = p.num_states(), nu = p.num_inputs(), na = nx + nu;
  if (tau.size() != nu || achieved0.size() != nu) {
    return Fail(ErrorCode::kDimensionMismatch,
                "input lag: tau_s and achieved0 need " + std::to_string(nu) + " entries");
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) {
    return Fail(ErrorCode::kInvalidOption, "input lag: dt_s must be > 0");
  }
  for (int i = 0; i < nu; ++i) {
    if (!(tau[i] >= 0.0) || !std::isfinite(tau[i]) || !std::isfinite(achieved0[i])) {
      return Fail(ErrorCode::kNonFinite,
                  "input lag: tau_s[" + std::to_string(i) + "] must be finite and >= 0");
    }
  }
  Eigen::VectorXd a(nu), b(nu);
  for (int i = 0; i < nu; ++i) {
    const LagCoefficients l = InputLagCoefficients(tau[i], dt);
    a[i] = l.a;
    b[i] = l.b;
  }
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(nu);
  // Bounds, R, R_delta, offsets and the previous input are unchanged; the matrices
  // are written in place (no reallocation from one call to the next).
  out->R = p.R;
  out->R_delta = p.R_delta;
  out->offset = p.offset;
  out->previous_input = p.previous_input;
  out->input_lower = p.input_lower;
  out->input_upper = p.input_upper;
  out->input_rows = p.input_rows;
  out->input_rows_lower = p.input_rows_lower;
  out->input_rows_upper = p.input_rows_upper;
  out->step_rows = p.step_rows;
  out->step_rows_lower = p.step_rows_lower;
  out->step_rows_upper = p.step_rows_upper;
  out->increment_lower = p.increment_lower;
  out->increment_upper = p.increment_upper;
  out->first_increment_scale = p.first_increment_scale;
  out->x0.resize(na);
  out->x0 << p.x0, achieved0;
  out->A.resize(N);
  out->B.resize(N);
  out->c.resize(N);
  out->Q.resize(p.Q.size());
  for (int k = 0; k < N; ++k) {
    const Eigen::VectorXd o = OffsetAt(p, k);
    Eigen::MatrixXd& A = out->A[k];
    A.setZero(na, na);
    A.topLeftCorner(nx, nx) = p.A[k];
    A.topRightCorner(nx, nu) = p.B[k] * b.asDiagonal();
    A.bottomRightCorner(nu, nu) = a.asDiagonal();
    Eigen::MatrixXd& B = out->B[k];
    B.resize(na, nu);
    B.topRows(nx) = p.B[k] * (one - b).asDiagonal();
    B.bottomRows(nu) = (one - a).asDiagonal();
    Eigen::VectorXd& c = out->c[k];
    c.resize(na);
    c.head(nx) = -p.B[k] * b.cwiseProduct(o);
    if (!p.c.empty()) c.head(nx) += p.c[k];
    c.tail(nu) = (one - a).cwiseProduct(o);
  }
  for (size_t k = 0; k < p.Q.size(); ++k) {
    out->Q[k].setZero(na, na);
    out->Q[k].topLeftCorner(nx, nx) = p.Q[k];
  }
  return Error::Ok();
}

}  // namespace strnav::opt
