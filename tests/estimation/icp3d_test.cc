// 3D registration (icp3d.h): the KD-tree against brute force, voxel downsampling, a
// constructed scene of planes moved by a known transform, the real pairs against their
// references, and bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "../planning/data_dir.h"
#include "strnav/estimation/icp3d.h"
#include "strnav/estimation/point_cloud_io.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using opt::SE3;
using strnav::testing::ErrorOf;
using strnav::testing::WriteBytes;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

std::vector<Eigen::Vector3d> RandomPoints(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> p(static_cast<size_t>(n));
  for (auto& x : p) x = Eigen::Vector3d(u(rng), u(rng), 0.2 * u(rng));
  return p;
}

TEST(KdTree3, MatchesBruteForce) {
  const auto pts = RandomPoints(3000, 7);
  const KdTree3 tree(pts);
  const auto queries = RandomPoints(200, 8);
  std::vector<int> idx;
  std::vector<double> d2;
  for (const auto& q : queries) {
    std::vector<std::pair<double, int>> all;
    for (size_t i = 0; i < pts.size(); ++i)
      all.emplace_back((pts[i] - q).squaredNorm(), static_cast<int>(i));
    std::sort(all.begin(), all.end());
    double nd2 = 0.0;
    EXPECT_EQ(tree.Nearest(q, 10.0, &nd2), all[0].second);
    EXPECT_DOUBLE_EQ(nd2, all[0].first);
    // Within a radius smaller than the nearest distance: none.
    EXPECT_EQ(tree.Nearest(q, 0.99 * std::sqrt(all[0].first)), -1);
    tree.KNearest(q, 15, &idx, &d2);
    ASSERT_EQ(idx.size(), 15u);
    for (size_t k = 0; k < 15; ++k) {
      EXPECT_EQ(idx[k], all[k].second);
      EXPECT_DOUBLE_EQ(d2[k], all[k].first);
    }
  }
  tree.KNearest(queries[0], 5000, &idx, &d2);
  EXPECT_EQ(idx.size(), pts.size());
}

TEST(VoxelDownsample, CentroidsInFirstSeenOrder) {
  const std::vector<Eigen::Vector3d> pts = {
      {0.1, 0.1, 0.1}, {1.5, 0.2, 0.2}, {0.3, 0.3, 0.3}, {-0.5, 0.5, 0.5}, {1.7, 0.4, 0.4}};
  const auto v = VoxelDownsample(pts, 1.0);
  ASSERT_EQ(v.size(), 3u);
  EXPECT_LT((v[0] - Eigen::Vector3d(0.2, 0.2, 0.2)).norm(), 1e-12);
  EXPECT_LT((v[1] - Eigen::Vector3d(1.6, 0.3, 0.3)).norm(), 1e-12);
  EXPECT_LT((v[2] - Eigen::Vector3d(-0.5, 0.5, 0.5)).norm(), 1e-12);
  EXPECT_TRUE(Contains(ErrorOf([&] { VoxelDownsample(pts, 0.0); }), "voxel_m"));
  auto bad = pts;
  bad[3].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(Contains(ErrorOf([&] { VoxelDownsample(bad, 0.5); }), "point 3"));
}

// A room corner with a box and a ramp: floor, two walls, a 1 m box, a tilted plane,
// sampled at random (seeded) points; every direction of SE(3) is constrained.
std::vector<Eigen::Vector3d> PlaneScene(int per_plane, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < per_plane; ++i) {
    p.emplace_back(6 * u(rng), 6 * u(rng), 0.0);  // floor
    p.emplace_back(0.0, 6 * u(rng), 3 * u(rng));  // wall x = 0
    p.emplace_back(6 * u(rng), 0.0, 3 * u(rng));  // wall y = 0
    p.emplace_back(3 + u(rng), 3 + u(rng), 1.0);  // box top
    p.emplace_back(3.0, 3 + u(rng), u(rng));      // box side x = 3
    p.emplace_back(3 + u(rng), 3.0, u(rng));      // box side y = 3
    const double a = u(rng), b = u(rng);          // ramp z = 0.4 x - 0.2 y + c
    p.emplace_back(1 + 2 * a, 4 + 1.5 * b, 0.3 + 0.4 * 2 * a - 0.2 * 1.5 * b);
  }
  return p;
}

SE3 KnownMotion() {
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.08, Eigen::Vector3d(0.2, -0.3, 1.0).normalized()));
  return SE3(q, Eigen::Vector3d(0.25, -0.15, 0.05));
}

TEST(Icp3d, RecoversKnownTransformOnPlanes) {
  const auto target = PlaneScene(1500, 1);
  const SE3 T = KnownMotion();  // T_target_source
  std::vector<Eigen::Vector3d> source;
  for (const auto& p : PlaneScene(1500, 2)) source.push_back(T.Inverse() * p);
  for (const auto method : {Icp3dMethod::kPointToPlane, Icp3dMethod::kGicp}) {
    Icp3dOptions o;
    o.method = method;
    o.initial_max_distance_m = 1.0;
    o.min_max_distance_m = 0.1;
    o.max_iterations = 50;
    const RegistrationCloud t(target, 20);
    const RegistrationCloud s(source, method == Icp3dMethod::kGicp ? 20 : 0);
    const Icp3dResult r = RegisterIcp3d(t, s, SE3(), o);
    const auto err = PoseError(r.T_target_source, T);
    SCOPED_TRACE(Icp3dMethodName(method));
    EXPECT_EQ(r.status, Icp3dStatus::kConverged) << Icp3dStatusName(r.status);
    EXPECT_LT(err[0], 2e-3);
    EXPECT_LT(err[1], 0.02);
    EXPECT_GT(r.fitness, 0.95);
    EXPECT_LT(r.rmse_m, 0.01);
    EXPECT_GT(r.iterations, 1);
  }
}

// The coarse stage (Icp3dOptions::coarse_points): it runs on a large enough source, the
// fine stage then needs fewer re-associations, and the pose is the one without it.
TEST(Icp3d, CoarseStageShortensTheFineStageAndKeepsThePose) {
  const auto target = PlaneScene(1500, 1);
  const SE3 T = KnownMotion();
  std::vector<Eigen::Vector3d> source;
  for (const auto& p : PlaneScene(1500, 2)) source.push_back(T.Inverse() * p);  // 10500
  const RegistrationCloud t(target, 20);
  const RegistrationCloud s(source, 20);
  for (const auto method : {Icp3dMethod::kPointToPlane, Icp3dMethod::kGicp}) {
    SCOPED_TRACE(Icp3dMethodName(method));
    Icp3dOptions o;
    o.method = method;
    o.min_max_distance_m = 0.1;
    o.coarse_points = 0;
    const Icp3dResult fine_only = RegisterIcp3d(t, s, SE3(), o);
    ASSERT_EQ(fine_only.status, Icp3dStatus::kConverged) << Icp3dStatusName(fine_only.status);
    EXPECT_EQ(fine_only.coarse_iterations, 0);
    o.coarse_points = 1000;  // a random tenth of the points
    const Icp3dResult staged = RegisterIcp3d(t, s, SE3(), o);
    ASSERT_EQ(staged.status, Icp3dStatus::kConverged) << Icp3dStatusName(staged.status);
    EXPECT_GT(staged.coarse_iterations, 1);
    EXPECT_LT(staged.iterations - staged.coarse_iterations, fine_only.iterations);
    const auto diff = PoseError(staged.T_target_source, fine_only.T_target_source);
    EXPECT_LT(diff[0], 1e-4);
    EXPECT_LT(diff[1], 1e-3);
    const auto err = PoseError(staged.T_target_source, T);
    EXPECT_LT(err[0], 2e-3);
    EXPECT_LT(err[1], 0.02);
    EXPECT_NEAR(staged.fitness, fine_only.fitness, 0.01);
  }
  // The stage's conditions: a source of at least 2 * coarse_points (10500 points here),
  // and coarse_points >= min_correspondences.
  Icp3dOptions o;
  o.coarse_points = 5250;
  EXPECT_GT(RegisterIcp3d(t, s, SE3(), o).coarse_iterations, 0);
  o.coarse_points = 5251;
  EXPECT_EQ(RegisterIcp3d(t, s, SE3(), o).coarse_iterations, 0);
  o.coarse_points = 1000;
  o.min_correspondences = 1001;
  EXPECT_EQ(RegisterIcp3d(t, s, SE3(), o).coarse_iterations, 0);
  // The coarse stage's own budget; the fine stage still gets all of max_iterations: the
  // fine re-associations it needed, m, converge with max_iterations = m (not m - 2).
  o = {};
  o.coarse_points = 1000;
  o.coarse_max_iterations = 2;
  const Icp3dResult short_coarse = RegisterIcp3d(t, s, SE3(), o);
  EXPECT_EQ(short_coarse.coarse_iterations, 2);
  EXPECT_EQ(short_coarse.status, Icp3dStatus::kConverged);
  EXPECT_LT(PoseError(short_coarse.T_target_source, T)[0], 2e-3);
  o.max_iterations = short_coarse.iterations - 2;
  const Icp3dResult exact_budget = RegisterIcp3d(t, s, SE3(), o);
  EXPECT_EQ(exact_budget.status, Icp3dStatus::kConverged);
  EXPECT_EQ(exact_budget.iterations, short_coarse.iterations);
  o.max_iterations -= 1;
  EXPECT_EQ(RegisterIcp3d(t, s, SE3(), o).status, Icp3dStatus::kMaxIterations);
  // The sample follows the seed: another one gives another (equally good) pose.
  o = {};
  o.coarse_points = 1000;
  const Icp3dResult seed1 = RegisterIcp3d(t, s, SE3(), o);
  EXPECT_TRUE(seed1.T_target_source.IsApprox(RegisterIcp3d(t, s, SE3(), o).T_target_source, 0.0));
  o.coarse_seed = 2;
  const Icp3dResult seed2 = RegisterIcp3d(t, s, SE3(), o);
  EXPECT_FALSE(seed2.T_target_source.IsApprox(seed1.T_target_source, 1e-12));
  EXPECT_LT(PoseError(seed2.T_target_source, seed1.T_target_source)[0], 1e-4);
  // Validation.
  o = {};
  o.coarse_points = -1;
  std::string e = ErrorOf([&] { ValidateIcp3dOptions(o); });
  EXPECT_EQ(e, "icp3d: coarse_points: -1 is not >= 0");
  o = {};
  o.coarse_max_iterations = 0;
  e = ErrorOf([&] { ValidateIcp3dOptions(o); });
  EXPECT_EQ(e, "icp3d: coarse_max_iterations: 0 is not >= 1");
}

// Over coarse seeds 1-4, the coarse stage (coarse_points) leaves the final gate (which
// sets the inliers) within 1 % and the pose within 1 mm / 0.01 deg of the fine stage alone.
void ExpectSeedsKeepTheFineStage(const RegistrationCloud& t, const RegistrationCloud& s,
                                 Icp3dOptions o, int coarse_points) {
  o.coarse_points = 0;
  const Icp3dResult fine_only = RegisterIcp3d(t, s, SE3(), o);
  ASSERT_EQ(fine_only.status, Icp3dStatus::kConverged);
  o.coarse_points = coarse_points;
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE(seed);
    o.coarse_seed = seed;
    const Icp3dResult r = RegisterIcp3d(t, s, SE3(), o);
    EXPECT_GT(r.coarse_iterations, 0);
    EXPECT_NEAR(r.final_max_distance_m, fine_only.final_max_distance_m,
                0.01 * fine_only.final_max_distance_m);
    const auto diff = PoseError(r.T_target_source, fine_only.T_target_source);
    EXPECT_LT(diff[0], 1e-3);
    EXPECT_LT(diff[1], 0.01);
  }
}

// The gate after the coarse stage is settled on all the points: on a noisy scene (2 cm)
// with the gate free to shrink (floor 1 cm), the final gate and pose over four seeds
// stay those of the fine stage alone.
TEST(Icp3d, CoarseStageLeavesTheGateOfTheFineStage) {
  const auto target = PlaneScene(1500, 1);
  const SE3 T = KnownMotion();
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Eigen::Vector3d> source;
  for (const auto& p : PlaneScene(1500, 2)) {
    source.push_back(T.Inverse() * (p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))));
  }
  const RegistrationCloud t(target, 20);
  const RegistrationCloud s(source, 0);
  Icp3dOptions o;
  o.min_max_distance_m = 0.01;
  ExpectSeedsKeepTheFineStage(t, s, o, 1000);
}

// Too few matches in the coarse stage after it has moved: the fine stage starts over from
// the guess, exactly as without the stage. 5 % of the source floats 0.7 m above the
// floor: they match within the first 1 m gate and drop out once it tightens, so a sample
// that needs 97.5 % of its points matched passes its first association and fails later.
TEST(Icp3d, CoarseStageWithTooFewMatchesFallsBackToTheGuess) {
  const auto target = PlaneScene(1500, 1);
  const SE3 T = KnownMotion();
  std::vector<Eigen::Vector3d> source;
  for (const auto& p : PlaneScene(1500, 2)) source.push_back(T.Inverse() * p);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(1.0, 2.5);  // >= 0.7 m from walls and box
  for (int i = 0; i < 550; ++i)
    source.push_back(T.Inverse() * Eigen::Vector3d(u(rng), u(rng), 0.7));
  const RegistrationCloud t(target, 20);
  const RegistrationCloud s(source, 0);
  Icp3dOptions o;
  o.coarse_points = 2000;
  o.min_correspondences = 1950;
  const Icp3dResult fallback = RegisterIcp3d(t, s, SE3(), o);
  o.coarse_points = 0;
  const Icp3dResult plain = RegisterIcp3d(t, s, SE3(), o);
  ASSERT_EQ(plain.status, Icp3dStatus::kConverged) << Icp3dStatusName(plain.status);
  EXPECT_LT(PoseError(plain.T_target_source, T)[0], 2e-3);
  EXPECT_GE(fallback.coarse_iterations, 2);  // it moved before it failed
  EXPECT_EQ(fallback.status, Icp3dStatus::kConverged);
  EXPECT_EQ(fallback.iterations, plain.iterations + fallback.coarse_iterations);
  EXPECT_EQ(fallback.correspondences, plain.correspondences);
  EXPECT_TRUE(fallback.T_target_source.IsApprox(plain.T_target_source, 1e-12));
}

TEST(Icp3d, ThreadCountDoesNotChangeTheResult) {
  const auto target = PlaneScene(800, 3);
  std::vector<Eigen::Vector3d> source;
  for (const auto& p : PlaneScene(800, 4)) source.push_back(KnownMotion().Inverse() * p);
  Icp3dOptions o;
  o.method = Icp3dMethod::kGicp;
  Icp3dResult r[2];
  for (int k = 0; k < 2; ++k) {
    o.num_threads = k + 1;
    const RegistrationCloud t(target, 20, 1e-3, k + 1);
    const RegistrationCloud s(source, 20, 1e-3, k + 1);
    r[k] = RegisterIcp3d(t, s, SE3(), o);
  }
  EXPECT_GT(r[0].coarse_iterations, 0);  // 5600 points: the default coarse stage runs
  EXPECT_EQ(r[0].coarse_iterations, r[1].coarse_iterations);
  EXPECT_EQ(r[0].iterations, r[1].iterations);
  EXPECT_EQ(r[0].correspondences, r[1].correspondences);
  EXPECT_TRUE(r[0].T_target_source.IsApprox(r[1].T_target_source, 1e-9));
}

struct RealPair {
  std::string target, source, reference;
  double voxel_m, gate_m, min_gate_m;
};

// A real cloud as the benchmark prepares it: its finite points, voxel-downsampled.
std::vector<Eigen::Vector3d> Downsampled(const std::string& path, double voxel_m) {
  return VoxelDownsample(RemoveNonFinitePoints(ReadPointCloud(path)).points, voxel_m);
}

void ExpectPairWithinGoal(const RealPair& pair) {
  const SE3 ref = ReadTransform4x4(pair.reference);
  const auto target = Downsampled(pair.target, pair.voxel_m);
  const auto source = Downsampled(pair.source, pair.voxel_m);
  for (const auto method : {Icp3dMethod::kPointToPlane, Icp3dMethod::kGicp}) {
    SCOPED_TRACE(Icp3dMethodName(method));
    Icp3dOptions o;
    o.method = method;
    o.initial_max_distance_m = pair.gate_m;
    o.min_max_distance_m = pair.min_gate_m;
    const RegistrationCloud t(target, 20);
    const RegistrationCloud s(source, method == Icp3dMethod::kGicp ? 20 : 0);
    const Icp3dResult r = RegisterIcp3d(t, s, SE3(), o);
    const auto err = PoseError(r.T_target_source, ref);
    EXPECT_TRUE(r.ok());
    EXPECT_GT(r.coarse_iterations, 0);  // the default coarse stage ran
    // The accuracy goal (docs/benchmarks.md, B5 icp3d): within 2 cm and 0.2 deg.
    EXPECT_LT(err[0], 0.02);
    EXPECT_LT(err[1], 0.2);
  }
}

TEST(Icp3d, FastGicpPairWithinGoal) {
  STRNAV_REQUIRE_DATA(target, "pointclouds/fast_gicp/251370668.pcd");
  STRNAV_REQUIRE_DATA(source, "pointclouds/fast_gicp/251371071.pcd");
  STRNAV_REQUIRE_DATA(reference, "pointclouds/fast_gicp/relative.txt");
  ExpectPairWithinGoal({target, source, reference, 0.1, 1.0, 0.1});
}

TEST(Icp3d, LibpointmatcherPairWithinGoal) {
  STRNAV_REQUIRE_DATA(target, "pointclouds/libpointmatcher/cloud.00000.vtk");
  STRNAV_REQUIRE_DATA(source, "pointclouds/libpointmatcher/cloud.00001.vtk");
  STRNAV_REQUIRE_DATA(reference,
                      "pointclouds/libpointmatcher/defaultIdentityDataPointsFilter.ref_trans");
  ExpectPairWithinGoal({target, source, reference, 0.1, 1.0, 0.1});
}

// The coarse stage's sample must not set the result: over four seeds the final gate
// (which sets the inliers) and the pose stay those of the fine stage alone. Without the
// gate settled on all the points after the coarse stage, seed 2 ended at a 0.412 m gate
// instead of 0.462 m, 2.5 mm and 0.02 deg away.
TEST(Icp3d, CoarseStageSeedsAgreeOnTheLibpointmatcherPair) {
  STRNAV_REQUIRE_DATA(target, "pointclouds/libpointmatcher/cloud.00000.vtk");
  STRNAV_REQUIRE_DATA(source, "pointclouds/libpointmatcher/cloud.00001.vtk");
  const RegistrationCloud t(Downsampled(target, 0.1), 20);
  const RegistrationCloud s(Downsampled(source, 0.1), 0);
  Icp3dOptions o;
  o.min_max_distance_m = 0.1;
  ExpectSeedsKeepTheFineStage(t, s, o, 2000);
}

TEST(Icp3d, BadInputsGiveClearErrors) {
  EXPECT_TRUE(Contains(ErrorOf([] { RegistrationCloud({}, 20); }), "empty"));
  std::vector<Eigen::Vector3d> nan_cloud = PlaneScene(10, 5);
  nan_cloud[17].z() = std::numeric_limits<double>::quiet_NaN();
  const std::string e = ErrorOf([&] { RegistrationCloud(nan_cloud, 20); });
  EXPECT_TRUE(Contains(e, "point 17 is not finite")) << e;
  EXPECT_TRUE(Contains(ErrorOf([] { RegistrationCloud(PlaneScene(10, 5), 2); }), "num_neighbors"));
  const RegistrationCloud t(PlaneScene(300, 6), 20);
  const RegistrationCloud bare(PlaneScene(300, 7), 0);
  Icp3dOptions o;
  o.method = Icp3dMethod::kGicp;
  EXPECT_TRUE(Contains(ErrorOf([&] { RegisterIcp3d(t, bare, SE3(), o); }), "covariances"));
  EXPECT_TRUE(Contains(ErrorOf([&] { RegisterIcp3d(bare, t, SE3(), {}); }), "no normals"));
  o = {};
  o.loss_scale_m = -1.0;
  EXPECT_TRUE(Contains(ErrorOf([&] { RegisterIcp3d(t, t, SE3(), o); }), "loss_scale_m"));
  o = {};
  o.max_iterations = 0;
  EXPECT_TRUE(Contains(ErrorOf([&] { RegisterIcp3d(t, t, SE3(), o); }), "max_iterations"));
  // Clouds 100 m apart: no correspondence within the gate, the guess is returned.
  const SE3 far(Eigen::Quaterniond::Identity(), Eigen::Vector3d(100, 0, 0));
  const Icp3dResult r = RegisterIcp3d(t, bare, far, {});
  EXPECT_EQ(r.status, Icp3dStatus::kTooFewCorrespondences);
  EXPECT_TRUE(r.T_target_source.IsApprox(far, 0.0));
}

TEST(ReadTransform4x4, RealAndBroken) {
  STRNAV_REQUIRE_DATA(path, "pointclouds/fast_gicp/relative.txt");
  const SE3 T = ReadTransform4x4(path);
  EXPECT_NEAR(T.translation().x(), 0.485657, 1e-9);
  std::string e = ErrorOf([] { ReadTransform4x4(WriteBytes("t3.txt", "1 0 0 0\n0 1 0 0\n")); });
  EXPECT_TRUE(Contains(e, "got 2 rows")) << e;
  e = ErrorOf(
      [] { ReadTransform4x4(WriteBytes("t_bad.txt", "1 0 0 0\n0 1 0 x\n0 0 1 0\n0 0 0 1\n")); });
  EXPECT_TRUE(Contains(e, "t_bad.txt:2:")) << e;
  e = ErrorOf(
      [] { ReadTransform4x4(WriteBytes("t_rot.txt", "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n")); });
  EXPECT_TRUE(Contains(e, "orthonormal")) << e;
}

}  // namespace
}  // namespace strnav::estimation
