#include "strnav/estimation/icp3d.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>

#include <ceres/ceres.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "parallel_for.h"
#include "strnav/optimization/lie_manifolds.h"
#include "text_lines.h"
#include "voxel_key.h"

namespace strnav::estimation {
namespace {

constexpr int kLeafSize = 8;
constexpr double kPi = 3.14159265358979323846;

void CheckFinite(const std::vector<Eigen::Vector3d>& points, const char* what) {
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument(std::string(what) + ": point " + std::to_string(i) +
                                  " is not finite (remove NaN points first, "
                                  "RemoveNonFinitePoints)");
    }
  }
}

// T p and its derivative with respect to the ambient parameters x = [t, qx, qy, qz, qw]
// of SE3Manifold, for a unit quaternion q = (v, w): R p = p + 2 w (v x p) + 2 v x (v x p),
// so d(Rp)/dw = 2 (v x p) and d(Rp)/dv = -2 w [p]x + 2 (v p^T + (v.p) I - 2 p v^T).
// (Ceres multiplies by SE3Manifold::PlusJacobian, whose columns are tangent to the unit
// sphere, so the radial part of this derivative plays no role.)
void TransformWithJacobian(const double* x, const Eigen::Vector3d& p, Eigen::Vector3d* tp,
                           Eigen::Matrix<double, 3, 7>* J) {
  const Eigen::Vector3d v(x[3], x[4], x[5]);
  const double w = x[6];
  const Eigen::Vector3d vxp = v.cross(p);
  *tp = p + 2.0 * w * vxp + 2.0 * v.cross(vxp) + Eigen::Vector3d(x[0], x[1], x[2]);
  if (J == nullptr) return;
  Eigen::Matrix3d px;
  px << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  J->leftCols<3>().setIdentity();
  J->block<3, 3>(0, 3) =
      -2.0 * w * px +
      2.0 * (v * p.transpose() + v.dot(p) * Eigen::Matrix3d::Identity() - 2.0 * p * v.transpose());
  J->col(6) = 2.0 * vxp;
}

// The current correspondence of one source point, updated in place between Ceres solves
// (the problem and its residual blocks are built once per registration).
struct Match {
  bool active = false;  ///< false: residual 0 (no correspondence within the gate)
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  /// r = A (T p - q) uses the first K rows: the target normal n^T (point-to-plane, K = 1)
  /// or W (GICP, K = 3), the square root of (C_q + R C_p R^T)^-1 (scaled, see the header).
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
};

// The residuals of up to kChunk consecutive source points in one Ceres block: each
// point's e = A (T p - q) (first K rows of A: K = 1 point-to-plane, K = 3 GICP) passed
// through the robust loss rho exactly, as f = sqrt(rho(s) / s) e with s = |e|^2, so
// that |f|^2 = rho(s) and Ceres (without a loss of its own on the block) minimizes
// sum_i rho(|e_i|^2), the same objective as one robustified block per point. The
// Jacobian is the exact one of f:
//   df = g J_e + e g'(s) 2 e^T J_e,  g(s) = sqrt(rho(s) / s),
//   g'(s) = (rho'(s) s - rho(s)) / (2 s^2 g(s)).
// One block per point cost a virtual call, a loss call and a Jacobian block of
// bookkeeping per point and per Levenberg-Marquardt iteration, plus Ceres's
// per-solve preprocessing of every block; the chunks take that down by kChunk.
constexpr int kChunk = 64;

template <int K>
class ChunkCost final : public ceres::CostFunction {
 public:
  ChunkCost(const Eigen::Vector3d* points, const Match* matches, int count,
            const ceres::LossFunction* loss)
      : p_(points), m_(matches), count_(count), loss_(loss) {
    set_num_residuals(K * count);
    mutable_parameter_block_sizes()->push_back(7);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool want_j = jacobians != nullptr && jacobians[0] != nullptr;
    Eigen::Vector3d tp;
    Eigen::Matrix<double, 3, 7> J;
    for (int i = 0; i < count_; ++i) {
      Eigen::Map<Eigen::Matrix<double, K, 1>> res(residuals + K * i);
      Eigen::Map<Eigen::Matrix<double, K, 7, Eigen::RowMajor>> jac(want_j ? jacobians[0] + 7 * K * i
                                                                          : nullptr);
      const Match& m = m_[i];
      if (!m.active) {
        res.setZero();
        if (want_j) jac.setZero();
        continue;
      }
      TransformWithJacobian(parameters[0], p_[i], &tp, want_j ? &J : nullptr);
      const auto A = m.A.template topRows<K>();
      const Eigen::Matrix<double, K, 1> e = A * (tp - m.q);
      const double s = e.squaredNorm();
      double g = 1.0, dg = 0.0;
      if (loss_ != nullptr && s > 1e-300) {
        double rho[3];
        loss_->Evaluate(s, rho);
        g = std::sqrt(rho[0] / s);
        dg = (rho[1] * s - rho[0]) / (2.0 * s * s * g);
      }
      res = g * e;
      if (want_j) {
        const Eigen::Matrix<double, K, 7> Je = A * J;
        jac = g * Je + (2.0 * dg) * e * (e.transpose() * Je);
      }
    }
    return true;
  }

 private:
  const Eigen::Vector3d* p_;
  const Match* m_;
  int count_;
  const ceres::LossFunction* loss_;
};

void Positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("Icp3dOptions::") + name + " = " + std::to_string(v) +
                                " must be finite and > 0");
  }
}

void AtLeast(int v, int lo, const char* name) {
  if (v < lo) {
    throw std::invalid_argument(std::string("Icp3dOptions::") + name + " = " + std::to_string(v) +
                                " must be >= " + std::to_string(lo));
  }
}

}  // namespace

// ---- downsampling ------------------------------------------------------------------

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_m) {
  if (!(voxel_m > 0.0) || !std::isfinite(voxel_m)) {
    throw std::invalid_argument("VoxelDownsample: voxel_m = " + std::to_string(voxel_m) +
                                " must be finite and > 0");
  }
  CheckFinite(points, "VoxelDownsample");
  const double inv_voxel_m = 1.0 / voxel_m;
  std::unordered_map<uint64_t, size_t> voxel_of;
  voxel_of.reserve(points.size());
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> count;
  for (const Eigen::Vector3d& p : points) {
    const auto [it, inserted] = voxel_of.emplace(detail::VoxelKey(p, inv_voxel_m), sum.size());
    if (inserted) {
      sum.push_back(p);
      count.push_back(1);
    } else {
      sum[it->second] += p;
      ++count[it->second];
    }
  }
  for (size_t k = 0; k < sum.size(); ++k) sum[k] /= count[k];
  return sum;
}

// ---- KD-tree -------------------------------------------------------------------------

KdTree3::KdTree3(std::vector<Eigen::Vector3d> points) {
  const int n = static_cast<int>(points.size());
  order_.resize(points.size());
  std::iota(order_.begin(), order_.end(), 0);
  points_ = std::move(points);
  nodes_.reserve(static_cast<size_t>(2 * n / kLeafSize + 2));
  if (n > 0) Build(0, n);
  // Leaf-ordered copy for the scans in the leaves (cache friendly).
  leaf_points_.resize(points_.size());
  for (int i = 0; i < n; ++i) leaf_points_[i] = points_[order_[i]];
}

int KdTree3::Build(int begin, int end) {
  const int id = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  nodes_[id].begin = begin;
  nodes_[id].end = end;
  if (end - begin <= kLeafSize) return id;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (int i = begin; i < end; ++i) {
    lo = lo.cwiseMin(points_[order_[i]]);
    hi = hi.cwiseMax(points_[order_[i]]);
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  const int mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int a, int b) { return points_[a][axis] < points_[b][axis]; });
  const double split = points_[order_[mid]][axis];
  const int left = Build(begin, mid);
  const int right = Build(mid, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  return id;
}

template <typename Visit>
void KdTree3::Search(int node, const Eigen::Vector3d& q, double* bound, Visit&& visit) const {
  const Node& nd = nodes_[node];
  if (nd.left < 0) {
    for (int i = nd.begin; i < nd.end; ++i) {
      const double d2 = (leaf_points_[i] - q).squaredNorm();
      if (d2 < *bound) visit(i, d2);
    }
    return;
  }
  // Left holds values <= split, right values >= split.
  const double diff = q[nd.axis] - nd.split;
  Search(diff < 0.0 ? nd.left : nd.right, q, bound, visit);
  if (diff * diff < *bound) Search(diff < 0.0 ? nd.right : nd.left, q, bound, visit);
}

int KdTree3::Nearest(const Eigen::Vector3d& q, double max_distance_m, double* d2, int hint) const {
  if (nodes_.empty()) return -1;
  double bound = max_distance_m * max_distance_m;
  int best = -1;
  // A hint (e.g. the previous match) within the radius starts the search with a tight
  // bound; the result is the same (ties aside: the first point found at the least
  // distance wins, so the hint wins ties).
  if (hint >= 0 && hint < static_cast<int>(points_.size())) {
    const double h2 = (points_[hint] - q).squaredNorm();
    if (h2 < bound) {
      bound = h2;
      best = -2 - hint;  // marks the hint (an index in points_, not in leaf order)
    }
  }
  Search(0, q, &bound, [&](int i, double dist2) {
    bound = dist2;
    best = i;
  });
  if (best == -1) return -1;
  if (d2 != nullptr) *d2 = bound;
  return best <= -2 ? -2 - best : order_[best];
}

void KdTree3::KNearest(const Eigen::Vector3d& q, int k, std::vector<int>* indices,
                       std::vector<double>* d2) const {
  indices->clear();
  d2->clear();
  k = std::min<int>(k, static_cast<int>(points_.size()));
  if (k <= 0) return;
  double bound = std::numeric_limits<double>::infinity();
  // Sorted insertion into (d2, index) of at most k entries.
  Search(0, q, &bound, [&](int i, double dist2) {
    size_t pos = d2->size();
    if (static_cast<int>(pos) == k) {
      d2->pop_back();
      indices->pop_back();
      --pos;
    }
    while (pos > 0 && (*d2)[pos - 1] > dist2) --pos;
    d2->insert(d2->begin() + static_cast<long>(pos), dist2);
    indices->insert(indices->begin() + static_cast<long>(pos), i);
    if (static_cast<int>(d2->size()) == k) bound = d2->back();
  });
  for (int& i : *indices) i = order_[i];
}

// ---- surfaces ------------------------------------------------------------------------

RegistrationCloud::RegistrationCloud(std::vector<Eigen::Vector3d> points, int num_neighbors,
                                     double gicp_epsilon, int num_threads)
    : tree_((CheckFinite(points, "RegistrationCloud"), std::move(points))),
      gicp_epsilon_(gicp_epsilon) {
  if (tree_.size() == 0) throw std::invalid_argument("RegistrationCloud: the cloud is empty");
  if (num_neighbors < 0 || num_neighbors == 1 || num_neighbors == 2) {
    throw std::invalid_argument("RegistrationCloud: num_neighbors = " +
                                std::to_string(num_neighbors) + " must be 0 or >= 3");
  }
  if (!(gicp_epsilon > 0.0 && gicp_epsilon <= 1.0)) {
    throw std::invalid_argument(
        "RegistrationCloud: gicp_epsilon = " + std::to_string(gicp_epsilon) + " must be in (0, 1]");
  }
  if (num_threads < 1) {
    throw std::invalid_argument("RegistrationCloud: num_threads = " + std::to_string(num_threads) +
                                " must be >= 1");
  }
  if (num_neighbors == 0) return;
  const size_t n = tree_.size();
  normals_.assign(n, Eigen::Vector3d::Zero());
  covariances_.assign(n, Eigen::Matrix3d::Identity());
  const std::vector<Eigen::Vector3d>& pts = tree_.points();
  ParallelFor(n, num_threads, [&](size_t i, int) {
    thread_local std::vector<int> idx;
    thread_local std::vector<double> d2;
    tree_.KNearest(pts[i], num_neighbors, &idx, &d2);
    if (idx.size() < 3) return;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j : idx) mean += pts[j];
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j : idx) cov += (pts[j] - mean) * (pts[j] - mean).transpose();
    cov /= static_cast<double>(idx.size());
    if (!(cov.trace() > 1e-12)) return;  // coincident points: no surface
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
    eig.computeDirect(cov);
    const Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
    if (!normal.allFinite()) return;
    normals_[i] = normal;
    // Segal et al. 2009, Sec. III-B: eigenvalues (1, 1, eps), eps along the normal.
    covariances_[i] =
        Eigen::Matrix3d::Identity() - (1.0 - gicp_epsilon) * normal * normal.transpose();
  });
}

// ---- registration -------------------------------------------------------------------

const char* Icp3dMethodName(Icp3dMethod m) {
  return m == Icp3dMethod::kGicp ? "gicp" : "point_to_plane";
}

const char* Icp3dStatusName(Icp3dStatus s) {
  switch (s) {
    case Icp3dStatus::kConverged:
      return "converged";
    case Icp3dStatus::kMaxIterations:
      return "max_iterations";
    case Icp3dStatus::kTooFewCorrespondences:
      return "too_few_correspondences";
  }
  return "unknown";
}

void ValidateIcp3dOptions(const Icp3dOptions& o) {
  AtLeast(o.max_iterations, 1, "max_iterations");
  AtLeast(o.ceres_iterations, 1, "ceres_iterations");
  AtLeast(o.min_correspondences, 6, "min_correspondences");
  AtLeast(o.num_threads, 1, "num_threads");
  Positive(o.initial_max_distance_m, "initial_max_distance_m");
  Positive(o.min_max_distance_m, "min_max_distance_m");
  Positive(o.adaptive_factor, "adaptive_factor");
  Positive(o.loss_scale_m, "loss_scale_m");
  Positive(o.convergence_m, "convergence_m");
  Positive(o.convergence_rad, "convergence_rad");
  if (o.min_max_distance_m > o.initial_max_distance_m) {
    throw std::invalid_argument(
        "Icp3dOptions::min_max_distance_m = " + std::to_string(o.min_max_distance_m) +
        " exceeds initial_max_distance_m = " + std::to_string(o.initial_max_distance_m));
  }
}

Icp3dResult RegisterIcp3d(const RegistrationCloud& target, const RegistrationCloud& source,
                          const opt::SE3& guess, const Icp3dOptions& o) {
  ValidateIcp3dOptions(o);
  const bool gicp = o.method == Icp3dMethod::kGicp;
  if (!target.has_surface())
    throw std::invalid_argument("RegisterIcp3d: the target has no normals (num_neighbors = 0)");
  if (gicp && !source.has_surface())
    throw std::invalid_argument("RegisterIcp3d: GICP needs the source's covariances too");
  if (!guess.Matrix().allFinite())
    throw std::invalid_argument("RegisterIcp3d: the initial guess is not finite");

  Icp3dResult result;
  result.T_target_source = guess;
  double x[7];
  opt::SE3PoseToParameters(guess, x);
  const std::vector<Eigen::Vector3d>& src = source.points();
  const std::vector<Eigen::Vector3d>& tgt = target.points();
  const size_t n = src.size();
  std::vector<int> match(n, -1);
  std::vector<double> match_d2(n, 0.0);
  // The gated nearest neighbours of the transformed source points (parallel, per slot).
  auto associate = [&](const opt::SE3& T, double gate) {
    ParallelFor(n, o.num_threads, [&](size_t i, int) {
      double d2 = 0.0;
      const int j = target.tree().Nearest(T * src[i], gate, &d2, match[i]);
      match[i] = (j >= 0 && !target.normals()[j].isZero()) ? j : -1;
      match_d2[i] = d2;
    });
    int count = 0;
    for (int j : match) count += j >= 0 ? 1 : 0;
    return count;
  };

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = o.ceres_iterations;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = o.num_threads;
  std::unique_ptr<ceres::LossFunction> loss;
  if (o.loss == RobustLoss::kHuber) loss = std::make_unique<ceres::HuberLoss>(o.loss_scale_m);
  if (o.loss == RobustLoss::kCauchy) loss = std::make_unique<ceres::CauchyLoss>(o.loss_scale_m);
  // See the header: W scaled so that r is in metres along the normal.
  const double w_scale = std::sqrt(target.gicp_epsilon() + source.gicp_epsilon());

  // The residual blocks (kChunk source points each, see ChunkCost) are built once; the
  // correspondences change in place between the solves.
  std::vector<Match> matches(n);
  std::vector<std::unique_ptr<ceres::CostFunction>> chunks;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.disable_all_safety_checks = true;
  ceres::Problem problem(problem_options);
  problem.AddParameterBlock(x, 7, new opt::SE3Manifold);
  for (size_t b = 0; b < n; b += kChunk) {
    const int count = static_cast<int>(std::min<size_t>(kChunk, n - b));
    if (gicp) {
      chunks.push_back(std::make_unique<ChunkCost<3>>(&src[b], &matches[b], count, loss.get()));
    } else {
      chunks.push_back(std::make_unique<ChunkCost<1>>(&src[b], &matches[b], count, loss.get()));
    }
    problem.AddResidualBlock(chunks.back().get(), nullptr, x);
  }
  double gate = o.initial_max_distance_m;
  bool converged = false;
  for (int iter = 0; iter < o.max_iterations && !converged; ++iter) {
    result.iterations = iter + 1;
    const opt::SE3 T = opt::SE3ParametersToPose(x);
    const int count = associate(T, gate);
    if (count < o.min_correspondences) {
      result.status = Icp3dStatus::kTooFewCorrespondences;
      result.correspondences = count;
      result.T_target_source = guess;
      result.final_max_distance_m = gate;
      return result;
    }
    const Eigen::Matrix3d R = T.rotation().Matrix();
    double sum_d2 = 0.0;
    for (size_t i = 0; i < n; ++i) {
      const int j = match[i];
      Match& m = matches[i];
      m.active = j >= 0;
      if (j < 0) continue;
      sum_d2 += match_d2[i];
      m.q = tgt[j];
      if (gicp) {
        const Eigen::Matrix3d C =
            target.covariances()[j] + R * source.covariances()[i] * R.transpose();
        // W^T W = C^-1: W = L^-1 with C = L L^T.
        const Eigen::Matrix3d L = C.llt().matrixL();
        m.A = w_scale * L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
      } else {
        m.A.row(0) = target.normals()[j].transpose();
      }
    }
    ceres::Solver::Summary summary;
    ceres::Solve(solver_options, &problem, &summary);
    result.ceres_iterations += static_cast<int>(summary.iterations.size());
    const opt::SE3 after = opt::SE3ParametersToPose(x);
    const opt::SE3 step = T.Inverse() * after;
    const double dt = step.translation().norm();
    const double dr = step.rotation().Log().norm();
    // Adaptive gate: a multiple of the RMS inlier distance, never growing.
    const double rms = std::sqrt(sum_d2 / count);
    const double next_gate = std::clamp(o.adaptive_factor * rms, o.min_max_distance_m, gate);
    converged = dt < o.convergence_m && dr < o.convergence_rad && next_gate >= 0.99 * gate;
    gate = next_gate;
  }
  result.status = converged ? Icp3dStatus::kConverged : Icp3dStatus::kMaxIterations;
  result.T_target_source = opt::SE3ParametersToPose(x);
  result.final_max_distance_m = gate;
  // Final association: correspondences, fitness, RMS residual along the target normal.
  const int count = associate(result.T_target_source, gate);
  double sum_r2 = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (match[i] < 0) continue;
    const double r =
        target.normals()[match[i]].dot(result.T_target_source * src[i] - tgt[match[i]]);
    sum_r2 += r * r;
  }
  result.correspondences = count;
  result.fitness = static_cast<double>(count) / static_cast<double>(n);
  result.rmse_m = count > 0 ? std::sqrt(sum_r2 / count) : 0.0;
  if (count < o.min_correspondences) {
    result.status = Icp3dStatus::kTooFewCorrespondences;
    result.T_target_source = guess;
  }
  return result;
}

std::array<double, 2> PoseError(const opt::SE3& estimate, const opt::SE3& reference) {
  const opt::SE3 e = reference.Inverse() * estimate;
  return {e.translation().norm(), e.rotation().Log().norm() * 180.0 / kPi};
}

opt::SE3 ReadTransform4x4(const std::string& path) {
  detail::LineReader r(path, detail::ReadFileText(path));
  Eigen::Matrix4d T;
  static const char* kNames[4] = {"m0", "m1", "m2", "m3"};
  for (int row = 0; row < 4; ++row) {
    if (!r.Next()) r.Fail("expected 4 rows of 4 numbers, got " + std::to_string(row) + " rows");
    r.ExpectTokens(4, "one row of the 4x4 matrix");
    for (int c = 0; c < 4; ++c) T(row, c) = r.Number(static_cast<size_t>(c), kNames[c]);
  }
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
    r.Fail("the last row is not 0 0 0 1");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-4)
    r.Fail("the rotation block is not orthonormal (|R^T R - I| > 1e-4)");
  return opt::SE3::FromMatrix(T);
}

}  // namespace strnav::estimation
