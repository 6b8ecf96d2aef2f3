#include "strnav/estimation/icp3d.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>

#include <ceres/ceres.h>
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "k_nearest.h"
#include "point_residuals.h"
#include "strnav/common/parallel_for.h"
#include "strnav/common/params.h"
#include "strnav/common/text_lines.h"
#include "strnav/optimization/lie_manifolds.h"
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

}  // namespace

// ---- downsampling ------------------------------------------------------------------

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points,
                                             double voxel_m) {
  if (!(voxel_m > 0.0) || !std::isfinite(voxel_m)) {
    throw std::invalid_argument("VoxelDownsample: voxel_m = " + params::Shortest(voxel_m) +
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
  Search(0, q, &bound, [&](int i, double dist2) {
    if (detail::InsertNearest(k, dist2, i, d2, indices)) bound = d2->back();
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
  ParallelFor(
      n, num_threads,
      [&](size_t i, int) {
        thread_local std::vector<int> idx;
        thread_local std::vector<double> d2;
        thread_local std::vector<Eigen::Vector3d> nbrs;
        tree_.KNearest(pts[i], num_neighbors, &idx, &d2);
        nbrs.clear();
        for (int j : idx) nbrs.push_back(pts[static_cast<size_t>(j)]);
        detail::NeighbourPlane plane;
        if (!detail::FitNeighbourPlane(nbrs, {}, &plane)) return;  // e.g. coincident points
        const Eigen::Vector3d& normal = plane.normal;
        normals_[i] = normal;
        // Segal et al. 2009, Sec. III-B: eigenvalues (1, 1, eps), eps along the normal.
        covariances_[i] =
            Eigen::Matrix3d::Identity() - (1.0 - gicp_epsilon) * normal * normal.transpose();
      },
      detail::kPointGrain);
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

const params::Schema<Icp3dOptions>& Icp3dOptionsSchema() {
  using O = Icp3dOptions;
  using params::AboveUpTo;
  using params::Between;
  static const params::Schema<O> s =
      params::Schema<O>("icp3d",
                        "3D registration (point-to-plane ICP or GICP on SE(3), Ceres), "
                        "coarse to fine.")
          .Enum("method", &O::method,
                {{Icp3dMethod::kPointToPlane, "point_to_plane"}, {Icp3dMethod::kGicp, "gicp"}},
                "the residual")
          .Integer("max_iterations", &O::max_iterations, 1, 10000,
                   "the fine stage's re-associations")
          .Integer("ceres_iterations", &O::ceres_iterations, 1, 1000,
                   "Levenberg-Marquardt iterations per solve")
          .Number("initial_max_distance_m", &O::initial_max_distance_m, "m", AboveUpTo(0.0, 1000.0),
                  "the correspondence gate at the first association")
          .Number("min_max_distance_m", &O::min_max_distance_m, "m", AboveUpTo(0.0, 1000.0),
                  "the adaptive gate never goes below this")
          .Number("adaptive_factor", &O::adaptive_factor, "", AboveUpTo(0.0, 1000.0),
                  "gate = factor x the inliers' RMS distance")
          .Enum("loss", &O::loss,
                {{RobustLoss::kHuber, "huber"},
                 {RobustLoss::kCauchy, "cauchy"},
                 {RobustLoss::kNone, "none"}},
                "the robust loss")
          .Number("loss_scale_m", &O::loss_scale_m, "m", AboveUpTo(0.0, 100.0),
                  "the robust loss's scale")
          .Number("convergence_m", &O::convergence_m, "m", AboveUpTo(0.0, 10.0),
                  "done below this translation change (and the rotation's)")
          .Number("convergence_rad", &O::convergence_rad, "rad", AboveUpTo(0.0, 3.2),
                  "and this rotation change")
          .Integer("min_correspondences", &O::min_correspondences, 6, 100000000,
                   "fewer: too few correspondences, the guess is returned")
          .Integer("coarse_points", &O::coarse_points, 0, 100000000,
                   "source points of the coarse stage (0: none)")
          .Integer("coarse_seed", &O::coarse_seed, 0, 4294967295.0, "the coarse sample's seed")
          .Integer("coarse_max_iterations", &O::coarse_max_iterations, 1, 10000,
                   "the coarse stage's re-associations")
          .Integer("num_threads", &O::num_threads, 1, 256, "association and Ceres threads")
          .Rule([](const O& o) -> std::string {
            return o.min_max_distance_m <= o.initial_max_distance_m
                       ? ""
                       : "min_max_distance_m: must be <= initial_max_distance_m";
          });
  return s;
}

void ValidateIcp3dOptions(const Icp3dOptions& o) { Icp3dOptionsSchema().Validate(o); }

namespace {

// One stage of RegisterIcp3d: a subset of the source points (a sample in the coarse
// stage, all of them in the fine one) and its residual blocks (kChunk points each, see
// ChunkCost), built once; the correspondences change in place between the Ceres solves.
struct Stage {
  std::vector<size_t> index;  ///< the source point of each residual
  std::vector<Eigen::Vector3d> points;
  std::vector<detail::PointMatch> matches;
  std::vector<std::unique_ptr<ceres::CostFunction>> chunks;
  std::unique_ptr<ceres::Problem> problem;
};

// m of the indices 0 .. n-1 drawn without replacement (a partial Fisher-Yates shuffle on
// std::mt19937, whose output the standard fixes), ascending.
std::vector<size_t> SampleIndices(size_t n, size_t m, uint32_t seed) {
  std::vector<size_t> index(n);
  std::iota(index.begin(), index.end(), size_t{0});
  std::mt19937 rng(seed);
  for (size_t k = 0; k < m; ++k) std::swap(index[k], index[k + rng() % (n - k)]);
  index.resize(m);
  std::sort(index.begin(), index.end());
  return index;
}

Stage MakeStage(const std::vector<Eigen::Vector3d>& src, std::vector<size_t> index, bool gicp,
                const ceres::LossFunction* loss, double* x) {
  Stage st;
  st.index = std::move(index);
  for (size_t i : st.index) st.points.push_back(src[i]);
  st.matches.resize(st.points.size());
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.disable_all_safety_checks = true;
  st.problem = std::make_unique<ceres::Problem>(problem_options);
  st.problem->AddParameterBlock(x, 7, new opt::SE3Manifold);
  if (gicp) {
    detail::AddChunkedResiduals<3>(st.points, st.matches, loss, x, st.problem.get(), &st.chunks);
  } else {
    detail::AddChunkedResiduals<1>(st.points, st.matches, loss, x, st.problem.get(), &st.chunks);
  }
  return st;
}

// The coarse stage stops at this multiple of convergence_m / convergence_rad.
constexpr double kCoarseConvergenceFactor = 10.0;

enum class StageEnd { kConverged, kBudget, kTooFew };

}  // namespace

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
  // The current match of every source point (also the hint of its next search).
  std::vector<int> match(n, -1);
  std::vector<double> match_d2(n, 0.0);
  // The gated nearest neighbours of the transformed source points of `index` (parallel,
  // per slot); the count of matches.
  auto associate = [&](const std::vector<size_t>& index, const opt::SE3& T, double gate) {
    ParallelFor(
        index.size(), o.num_threads,
        [&](size_t k, int) {
          const size_t i = index[k];
          double d2 = 0.0;
          const int j = target.tree().Nearest(T * src[i], gate, &d2, match[i]);
          match[i] = (j >= 0 && !target.normals()[j].isZero()) ? j : -1;
          match_d2[i] = d2;
        },
        detail::kPointGrain);
    int count = 0;
    for (size_t i : index) count += match[i] >= 0 ? 1 : 0;
    return count;
  };

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  solver_options.max_num_iterations = o.ceres_iterations;
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.num_threads = o.num_threads;
  const std::unique_ptr<ceres::LossFunction> loss = detail::MakeRobustLoss(o.loss, o.loss_scale_m);
  // See the header: W scaled so that r is in metres along the normal.
  const double w_scale = std::sqrt(target.gicp_epsilon() + source.gicp_epsilon());

  double gate = o.initial_max_distance_m;
  int last_count = 0;
  // The adaptive gate after an association of RMS inlier distance `rms` within gate g: a
  // multiple of it, never growing; *settled when it shrank by less than 1 %.
  auto next_gate = [&](double rms, double g, bool* settled) {
    const double next = std::clamp(o.adaptive_factor * rms, o.min_max_distance_m, g);
    *settled = next >= 0.99 * g;
    return next;
  };
  // Re-associations and solves on one stage until the pose changes by less than
  // factor * (convergence_m, convergence_rad) with the gate settled, or `budget`
  // re-associations.
  auto run = [&](Stage& st, double factor, int budget) {
    for (int iter = 0; iter < budget; ++iter) {
      ++result.iterations;
      const opt::SE3 T = opt::SE3ParametersToPose(x);
      const int count = associate(st.index, T, gate);
      last_count = count;
      if (count < o.min_correspondences) return StageEnd::kTooFew;
      const Eigen::Matrix3d R = T.rotation().Matrix();
      double sum_d2 = 0.0;
      for (size_t k = 0; k < st.index.size(); ++k) {
        const size_t i = st.index[k];
        const int j = match[i];
        detail::PointMatch& m = st.matches[k];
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
      ceres::Solve(solver_options, st.problem.get(), &summary);
      result.ceres_iterations += static_cast<int>(summary.iterations.size());
      const opt::SE3 step = T.Inverse() * opt::SE3ParametersToPose(x);
      const double dt = step.translation().norm();
      const double dr = step.rotation().Log().norm();
      bool settled = false;
      gate = next_gate(std::sqrt(sum_d2 / count), gate, &settled);
      if (dt < factor * o.convergence_m && dr < factor * o.convergence_rad && settled)
        return StageEnd::kConverged;
    }
    return StageEnd::kBudget;
  };

  // The gate run to its fixed point on the points of `index` at the current pose, as
  // the re-associations would without moving: from initial_max_distance_m, next_gate of
  // the RMS of the distances below g until it settles.
  auto settle_gate = [&](const std::vector<size_t>& index) {
    associate(index, opt::SE3ParametersToPose(x), o.initial_max_distance_m);
    std::vector<double> d2;
    for (size_t i : index) {
      if (match[i] >= 0) d2.push_back(match_d2[i]);
    }
    std::sort(d2.begin(), d2.end());
    std::vector<double> prefix(d2.size() + 1, 0.0);
    std::partial_sum(d2.begin(), d2.end(), prefix.begin() + 1);
    double g = o.initial_max_distance_m;
    for (;;) {
      // The searches keep the distances strictly below the gate.
      const auto k =
          static_cast<size_t>(std::lower_bound(d2.begin(), d2.end(), g * g) - d2.begin());
      if (k == 0) return g;
      bool settled = false;
      g = next_gate(std::sqrt(prefix[k] / static_cast<double>(k)), g, &settled);
      if (settled) return g;
    }
  };

  // The coarse stage (header: Icp3dOptions::coarse_points). Too few matches there: the
  // fine stage starts over from the guess, as without the stage (its matches, the hints
  // of the next searches, cleared too). Otherwise the fine stage starts from its pose
  // with the gate settled on all the points: the sample's own gate, which never grows,
  // would set the final inliers and make the result depend on the sample.
  std::vector<size_t> all(n);
  std::iota(all.begin(), all.end(), size_t{0});
  const size_t coarse_points = static_cast<size_t>(o.coarse_points);
  if (coarse_points > 0 && n >= 2 * coarse_points &&
      coarse_points >= static_cast<size_t>(o.min_correspondences)) {
    Stage coarse =
        MakeStage(src, SampleIndices(n, coarse_points, o.coarse_seed), gicp, loss.get(), x);
    if (run(coarse, kCoarseConvergenceFactor, o.coarse_max_iterations) == StageEnd::kTooFew) {
      opt::SE3PoseToParameters(guess, x);
      gate = o.initial_max_distance_m;
      std::fill(match.begin(), match.end(), -1);
    } else {
      gate = settle_gate(all);
    }
    result.coarse_iterations = result.iterations;
  }
  Stage fine = MakeStage(src, std::move(all), gicp, loss.get(), x);
  const StageEnd end = run(fine, 1.0, o.max_iterations);
  if (end == StageEnd::kTooFew) {
    result.status = Icp3dStatus::kTooFewCorrespondences;
    result.correspondences = last_count;
    result.T_target_source = guess;
    result.final_max_distance_m = gate;
    return result;
  }
  result.status =
      end == StageEnd::kConverged ? Icp3dStatus::kConverged : Icp3dStatus::kMaxIterations;
  result.T_target_source = opt::SE3ParametersToPose(x);
  result.final_max_distance_m = gate;
  // Final association: correspondences, fitness, RMS residual along the target normal.
  const int count = associate(fine.index, result.T_target_source, gate);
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

Eigen::Matrix<double, 6, 6> RegistrationCovariance(const RegistrationCloud& target,
                                                   const RegistrationCloud& source,
                                                   const opt::SE3& T, double max_distance_m) {
  if (!target.has_surface())
    throw std::invalid_argument("RegistrationCovariance: the target has no normals");
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  double sum_r2 = 0.0;
  int n = 0;
  for (const Eigen::Vector3d& p : source.points()) {
    const Eigen::Vector3d q = T * p;
    const int k = target.tree().Nearest(q, max_distance_m);
    if (k < 0) continue;
    const Eigen::Vector3d& normal = target.normals()[static_cast<size_t>(k)];
    if (normal.squaredNorm() == 0.0) continue;
    const double r = normal.dot(q - target.points()[static_cast<size_t>(k)]);
    Eigen::Matrix<double, 6, 1> J;
    J << normal, q.cross(normal);
    H.noalias() += J * J.transpose();
    sum_r2 += r * r;
    ++n;
  }
  if (n < 7) return Eigen::Matrix<double, 6, 6>::Zero();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(H);
  if (eig.eigenvalues()(0) <= 1e-12 * std::max(1.0, eig.eigenvalues()(5)))
    return Eigen::Matrix<double, 6, 6>::Zero();
  const double sigma2 = sum_r2 / (n - 6);
  return sigma2 * eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() *
         eig.eigenvectors().transpose();
}

std::array<double, 2> PoseError(const opt::SE3& estimate, const opt::SE3& reference) {
  const opt::SE3 e = reference.Inverse() * estimate;
  return {e.translation().norm(), e.rotation().Log().norm() * 180.0 / kPi};
}

opt::SE3 ReadTransform4x4(const std::string& path) {
  text::LineReader r(path, text::ReadFileText(path));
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
