// The LIO on short simulated sequences recorded into bags (the scenarios of
// data/scenarios/lio_*.yaml, shortened), its inputs and its errors.
#include "strnav/estimation/lio.h"
#include "strnav/estimation/lio_bag.h"

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "strnav/estimation/cloud_to_grid.h"
#include "strnav/optimization/lie_manifolds.h"
#include "strnav/vehicle/bag_recorder.h"
#include "strnav/vehicle/scenario.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using opt::SE3;
using strnav::testing::ErrorOf;
using strnav::testing::ScratchPath;
using strnav::testing::WriteBytes;

std::string Scenario(const std::string& name) {
  return std::string(STRNAV_SOURCE_DIR) + "/data/scenarios/" + name + ".yaml";
}

// The scenario shortened to duration_s, recorded once per test binary run.
const LioSequence& Recorded(const std::string& name, double duration_s) {
  static std::map<std::string, LioSequence> cache;
  const std::string key = name + std::to_string(duration_s);
  if (!cache.count(key)) {
    vehicle::Scenario sc = vehicle::LoadScenario(Scenario(name));
    sc.duration_s = duration_s;
    const std::string bag = ScratchPath(key + ".bag");
    vehicle::RecordScenarioBag(sc, bag);
    cache[key] = ReadLioBag(bag);
  }
  return cache.at(key);
}

TEST(Lio, ReadsTheSimulatorsBag) {
  const LioSequence& s = Recorded("lio_outdoor", 3.0);
  // 200 Hz IMU, 10 Hz sweeps, 100 Hz ground truth over 3 s.
  EXPECT_NEAR(static_cast<double>(s.imu.size()), 600.0, 2.0);
  EXPECT_NEAR(static_cast<double>(s.scans.size()), 30.0, 1.0);
  EXPECT_NEAR(static_cast<double>(s.ground_truth.size()), 300.0, 2.0);
  ASSERT_FALSE(s.scans.empty());
  EXPECT_GT(s.scans.front().points.size(), 3000u);
  EXPECT_TRUE(s.scans.front().has_time);
  EXPECT_EQ(s.scans.front().header.frame_id, "lidar");
  // The mounts of the scenario: IMU at (0.2, 0, 0.3), LiDAR at (0.3, 0, 0.8) in base_link.
  EXPECT_LT((s.T_base_imu.translation() - Eigen::Vector3d(0.2, 0, 0.3)).norm(), 1e-6);
  EXPECT_LT((s.T_imu_lidar.translation() - Eigen::Vector3d(0.1, 0, 0.5)).norm(), 1e-6);
  // At rest the accelerometer reads +g on z.
  EXPECT_NEAR(s.imu.front().linear_acceleration_mps2.z(), 9.80665, 0.1);
}

TEST(Lio, TracksTheOutdoorDriveAndBeatsLidarOnly) {
  // 1 s still, then 11 s east: 20.9 m (the speed lag of the scenario's profile).
  const LioSequence& s = Recorded("lio_outdoor", 12.0);
  LioOptions o;
  const LioResult r = RunLio(s, o);
  ASSERT_EQ(r.scans, static_cast<int>(s.scans.size()));
  ASSERT_EQ(r.trajectory.size(), s.scans.size());
  EXPECT_EQ(r.degenerate_scans, 0);
  EXPECT_GT(r.mean_correspondences, 200.0);
  const LioMetrics m = EvaluateLio(r.trajectory, s.ground_truth);
  EXPECT_NEAR(m.distance_m, 20.9, 0.2);
  EXPECT_LT(m.ate_rmse_m, 0.05);
  EXPECT_LT(m.drift_percent, 0.5);
  // Gravity along -z of the world, the base level (the plant never rolls or pitches).
  EXPECT_NEAR(r.gravity_w.z(), -o.gravity_mps2, 1e-9);
  const Eigen::Vector3d up = r.trajectory.back().orientation * Eigen::Vector3d::UnitZ();
  EXPECT_GT(up.z(), std::cos(0.5 * M_PI / 180.0));
  EXPECT_GT(r.map.size(), 5000u);

  o.lidar_only = true;
  const LioResult lo = RunLio(s, o);
  const LioMetrics ml = EvaluateLio(lo.trajectory, s.ground_truth);
  EXPECT_LT(ml.ate_rmse_m, 0.5);  // it tracks, less well
  EXPECT_EQ(lo.gravity_w, Eigen::Vector3d::Zero());
}

// The streaming odometry fed as a robot's messages arrive: each IMU sample at its stamp,
// each sweep once complete (its last point). Sweeps before init_static_s of IMU are
// skipped; from then on it tracks like the batch run.
TEST(Lio, StreamingTracksAsTheMessagesArrive) {
  const LioSequence& s = Recorded("lio_outdoor", 12.0);
  const LioOptions o;
  LioOdometry lio(o, s.T_imu_lidar, s.T_base_imu);
  EXPECT_FALSE(lio.initialized());
  size_t i = 0;
  int skipped = 0;
  std::vector<StampedPose> trajectory;
  for (const msg::PointCloud& sweep : s.scans) {
    const double complete_s = SweepEndTime(sweep);
    for (; i < s.imu.size() && s.imu[i].header.stamp_s <= complete_s; ++i) lio.AddImu(s.imu[i]);
    const std::optional<LioEstimate> e = lio.AddScan(sweep);
    if (!e) {
      ++skipped;
      EXPECT_FALSE(lio.initialized()) << "a sweep at " << sweep.header.stamp_s << " s skipped";
      continue;
    }
    EXPECT_NEAR(e->pose.t_s, complete_s, 1e-9);
    EXPECT_EQ(e->first, trajectory.empty());
    if (!e->first) {
      EXPECT_GT(e->correspondences, 200);
    }
    trajectory.push_back(e->pose);
  }
  // The sweeps complete every 0.1 s; the IMU covers the 0.5 s window from the 6th on.
  EXPECT_EQ(skipped, 5);
  EXPECT_TRUE(lio.initialized());
  const LioMetrics m = EvaluateLio(trajectory, s.ground_truth);
  const LioMetrics batch = EvaluateLio(RunLio(s, o).trajectory, s.ground_truth);
  EXPECT_LT(m.ate_rmse_m, 0.05);
  EXPECT_LT(m.drift_percent, 0.5);
  EXPECT_NEAR(m.drift_percent, batch.drift_percent, 0.1);
  EXPECT_NEAR(lio.gravity_w().z(), -o.gravity_mps2, 1e-9);
  EXPECT_GT(lio.Map().size(), 5000u);

  // Inputs out of order or not finite are refused, naming the time.
  msg::Imu late = s.imu.front();
  EXPECT_NE(ErrorOf([&] { lio.AddImu(late); }).find("time goes backwards at"), std::string::npos);
  msg::Imu bad = s.imu.back();
  bad.header.stamp_s += 1.0;
  bad.angular_velocity_radps.x() = std::nan("");
  EXPECT_NE(ErrorOf([&] { lio.AddImu(bad); }).find("non-finite"), std::string::npos);
  // A sweep no later than the last one registered is skipped, and so is one with no
  // finite point.
  EXPECT_FALSE(lio.AddScan(s.scans.back()).has_value());
  msg::PointCloud empty = s.scans.back();
  empty.header.stamp_s += 1.0;
  for (msg::CloudPoint& p : empty.points) p.x_m = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(lio.AddScan(empty).has_value());
}

// A robot that does not stand still: the streaming odometry waits (the initialization
// window slides on) instead of failing, and starts once the IMU has been still for
// init_static_s; the batch run, given the whole recording, refuses it.
TEST(Lio, StreamingWaitsForTheRobotToStandStill) {
  LioSequence s = Recorded("lio_outdoor", 3.0);
  // Shaken for the first 0.4 s, still afterwards up to 1 s (the recording's stand).
  const double t0 = s.imu.front().header.stamp_s;
  for (msg::Imu& i : s.imu) {
    const double t = i.header.stamp_s - t0;
    if (t < 0.4) i.linear_acceleration_mps2.x() += 2.0 * std::sin(40.0 * t);
  }
  LioOdometry lio(LioOptions{}, s.T_imu_lidar, s.T_base_imu);
  size_t i = 0;
  int registered = 0;
  double first_s = -1.0;
  for (const msg::PointCloud& sweep : s.scans) {
    for (; i < s.imu.size() && s.imu[i].header.stamp_s <= SweepEndTime(sweep); ++i)
      lio.AddImu(s.imu[i]);
    std::optional<LioEstimate> e;
    ASSERT_NO_THROW(e = lio.AddScan(sweep));
    if (e && first_s < 0.0) first_s = e->pose.t_s - t0;
    registered += e.has_value();
  }
  // Still from 0.4 s: after each failed try the window slides to the last 0.5 s of IMU
  // (up to a sample), so the first still one is tried by the sweep ending at 1.0 or 1.1 s.
  EXPECT_TRUE(lio.initialized());
  EXPECT_GT(first_s, 0.95);
  EXPECT_LT(first_s, 1.15);
  EXPECT_GE(registered, 8);
  EXPECT_NE(ErrorOf([&] { RunLio(s, LioOptions{}); }).find("not static"), std::string::npos);
}

TEST(Lio, GridFromTheMapMatchesTheObservableFootprints) {
  // The LIO map of 12 s of the outdoor drive (11 s east, 20.9 m) -> the Eq. 21 grid (the
  // path of `strnav map from-cloud`), against the scene's true footprints where they are
  // observable. The map holds only the faces of the solids the LiDAR saw, not their
  // interiors, so the reference is: the cells holding a hit of a dense ray cast
  // (Scene::Cast; the static solids, not the ground) from the true LiDAR poses (ground
  // truth at 10 Hz), at the LiDAR's ring elevations, every 0.1 deg of azimuth (4x its
  // columns), whose hit height is inside the Eq. 21 band. Both sides are restricted to
  // within kNear of the true path: farther, the LiDAR's columns (0.4 deg: 0.21 m apart at
  // 30 m, more on a face seen at a grazing angle) sample a face more sparsely than the
  // cell, and the map leaves holes the dense cast does not. The cell is the map's voxel
  // (map_voxel_m = 0.3 m: one map point per voxel; a finer grid has holes between the
  // points of a face). z_min 0.3 m rather than the default 0.1 m: a 0.15 deg tilt of the
  // map puts the ground 45 m away 0.12 m up.
  constexpr double kNear = 30.0;
  vehicle::Scenario sc = vehicle::LoadScenario(Scenario("lio_outdoor"));
  const LioSequence& s = Recorded("lio_outdoor", 12.0);
  LioOptions o;
  const LioResult r = RunLio(s, o);
  ASSERT_FALSE(r.trajectory.empty());
  ASSERT_FALSE(s.ground_truth.empty());
  const auto iso = [](const StampedPose& p) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = p.orientation.toRotationMatrix();
    t.translation() = p.position;
    return t;
  };
  std::vector<StampedPose> path;  // the ground truth at 10 Hz
  for (size_t k = 0; k < s.ground_truth.size(); k += 10) path.push_back(s.ground_truth[k]);
  const auto near_path = [&](const Eigen::Vector3d& q) {
    for (const StampedPose& g : path) {
      if ((q - g.position).head<2>().norm() < kNear) return true;
    }
    return false;
  };

  // The map is in W (the IMU frame at the start, z up): into the world through the first
  // pose, T_world_W = T_world_base(t0) T_W_base(t0)^-1 (the true pose at the first scan).
  const StampedPose& e0 = r.trajectory.front();
  const StampedPose* g0 = &s.ground_truth.front();
  for (const StampedPose& g : s.ground_truth) {
    if (std::abs(g.t_s - e0.t_s) < std::abs(g0->t_s - e0.t_s)) g0 = &g;
  }
  ASSERT_LT(std::abs(g0->t_s - e0.t_s), 0.02);
  const Eigen::Isometry3d T_world_W = iso(*g0) * iso(e0).inverse();
  // W's origin is the IMU at the start: (0.2, 0, 0.3) in base_link, the base at the origin.
  EXPECT_LT((T_world_W.translation() - Eigen::Vector3d(0.2, 0, 0.3)).norm(), 0.02);
  std::vector<Eigen::Vector3d> map_world;
  for (const Eigen::Vector3d& p : r.map) {
    const Eigen::Vector3d q = T_world_W * p;
    if (near_path(q)) map_world.push_back(q);
  }
  CloudToGridOptions go;
  go.resolution_m = o.map_voxel_m;
  go.z_min_m = 0.3;
  const planning::OccupancyGrid grid = CloudToOccupancyGrid(map_world, go);

  const vehicle::LidarParams& lidar = sc.sim.sensors.lidar_3d;
  ASSERT_TRUE(lidar.enabled);
  ASSERT_GT(lidar.rings, 1);
  std::set<std::pair<int, int>> truth;     // (col, row) of the grid
  std::set<std::pair<int, int>> off_grid;  // cells outside it (misses), by world index
  constexpr int kAzimuths = 3600;
  for (const StampedPose& g : path) {
    const Eigen::Vector3d origin = (iso(g) * lidar.mount.T_base_sensor()).translation();
    for (int ring = 0; ring < lidar.rings; ++ring) {
      const double el =
          lidar.min_elevation_rad +
          (lidar.max_elevation_rad - lidar.min_elevation_rad) * ring / (lidar.rings - 1);
      for (int a = 0; a < kAzimuths; ++a) {
        const double az = 2.0 * M_PI * a / kAzimuths;
        const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
        const vehicle::RayHit h = sc.scene.Cast(origin, d, lidar.max_range_m, g.t_s);
        if (h.kind != vehicle::HitKind::kObject || h.range_m < lidar.min_range_m) continue;
        const Eigen::Vector3d p = origin + h.range_m * d;
        if (p.z() < go.z_min_m || p.z() > go.z_max_m || !near_path(p)) continue;
        if (const auto c = grid.WorldToCell(p.x(), p.y())) {
          truth.insert({c->col, c->row});
        } else {
          off_grid.insert({static_cast<int>(std::floor(p.x() / go.resolution_m)),
                           static_cast<int>(std::floor(p.y() / go.resolution_m))});
        }
      }
    }
  }
  ASSERT_GT(truth.size(), 300u);

  size_t occupied = 0, both = 0;
  for (int row = 0; row < grid.height(); ++row) {
    for (int col = 0; col < grid.width(); ++col) {
      if (grid.at({col, row}) != planning::Cell::kOccupied) continue;
      ++occupied;
      both += truth.count({col, row});
    }
  }
  const size_t observable = truth.size() + off_grid.size();
  const double iou = static_cast<double>(both) / static_cast<double>(occupied + observable - both);
  std::printf("grid from the LIO map: %zu occupied cells, %zu observable, %zu both: IoU %.3f\n",
              occupied, observable, both, iou);
  EXPECT_GE(iou, 0.9);
}

TEST(Lio, IsDeterministic) {
  // The same on one run and the next, on one thread and two.
  const LioSequence& s = Recorded("lio_outdoor", 3.0);
  LioOptions two;
  two.num_threads = 2;
  const LioResult a = RunLio(s, LioOptions{}), b = RunLio(s, two);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_EQ(a.trajectory[k].position, b.trajectory[k].position);
  }
}

TEST(Lio, ImuHoldsTheDegenerateCorridor) {
  // 15 s into the corridor (the first 5 s at 1 m/s, then 2.5 m/s): along x only the far
  // ends constrain the LiDAR.
  const LioSequence& s = Recorded("lio_corridor", 15.0);
  const LioMetrics m = EvaluateLio(RunLio(s, LioOptions{}).trajectory, s.ground_truth);
  EXPECT_LT(m.ate_rmse_m, 0.1);
}

TEST(Lio, WheelFactorHoldsTheCorridorWhereTheImuDrifts) {
  // 40 s into the corridor (the LiDAR sees no end of it from ~10 s on): the IMU alone
  // dead-reckons along it; the wheel speed (the scenario's encoders, /odom) observes it.
  const LioSequence& s = Recorded("lio_corridor", 40.0);
  ASSERT_GT(s.wheel.size(), 1900u);  // 50 Hz
  const LioMetrics pure = EvaluateLio(RunLio(s, LioOptions{}).trajectory, s.ground_truth);
  LioOptions o;
  o.wheel_speed_sigma_mps = 0.05;
  const LioResult r = RunLio(s, o);
  EXPECT_EQ(r.degenerate_scans, 0);
  const LioMetrics wheel = EvaluateLio(r.trajectory, s.ground_truth);
  // About 0.06 m and 0.07 % (pure: 0.42 m, 2.3 %) with the default window (the marginal
  // prior); about 0.02 m and 0.33 % with the fixed sigmas.
  EXPECT_LT(wheel.ate_rmse_m, 0.1);
  EXPECT_LT(wheel.drift_percent, 0.45);
  EXPECT_LT(wheel.ate_rmse_m, 0.5 * pure.ate_rmse_m);
  // Without wheel samples the factor is refused; LiDAR-only ignores it (IMU mode only).
  LioSequence none = s;
  none.wheel.clear();
  EXPECT_NE(ErrorOf([&] { RunLio(none, o); }).find("no wheel odometry"), std::string::npos);
  o.wheel_speed_sigma_mps = -1.0;
  EXPECT_NE(ErrorOf([&] { ValidateLioOptions(o); }).find("wheel_speed_sigma_mps"),
            std::string::npos);
}

// The largest tilt (angle between the base's z axis and the world's, mrad) of a trajectory
// in the LIO's gravity-aligned world: the corridor's ground is level, so it is the error.
double MaxTiltMrad(const std::vector<StampedPose>& trajectory) {
  double worst = 0.0;
  for (const StampedPose& p : trajectory) {
    const Eigen::Vector3d z = p.orientation.normalized() * Eigen::Vector3d::UnitZ();
    worst = std::max(worst, 1e3 * std::acos(std::clamp(z.z(), -1.0, 1.0)));
  }
  return worst;
}

TEST(Lio, ImuTiltKeepsTheCorridorLevelWithTheWheel) {
  // The shipped wheel configuration (marginal_prior + imu_tilt) on 40 s of the corridor:
  // the LiDAR's roll and pitch follow a map whose ground bends; the IMU's, with the wheel
  // giving the acceleration along the corridor, stay near gravity's. (With the angular
  // term of step 4 the LiDAR's stay nearer too.)
  const LioSequence& s = Recorded("lio_corridor", 40.0);
  const LioOptions o =
      LoadLioOptions(std::string(STRNAV_SOURCE_DIR) + "/data/configs/lio_wheel.yaml");
  ASSERT_TRUE(o.imu_tilt && o.marginal_prior && o.wheel_speed_sigma_mps > 0.0);
  const LioResult r = RunLio(s, o);
  // The LiDAR's tilt, with planes of 5 neighbours within 1 m and no angular term (the far
  // ground, laid with the tilt of the pose that first saw it, holds the tilt to the
  // map's).
  LioOptions lidar_tilt = o;
  lidar_tilt.imu_tilt = false;
  lidar_tilt.plane_neighbors = 5;
  lidar_tilt.max_plane_distance_m = 1.0;
  lidar_tilt.point_angular_sigma_rad = 0.0;
  const LioResult l = RunLio(s, lidar_tilt);
  // imu_tilt alone, with those planes: the IMU holds the tilt the LiDAR's follows.
  LioOptions imu_old = lidar_tilt;
  imu_old.imu_tilt = true;
  const double tilt_imu_old = MaxTiltMrad(RunLio(s, imu_old).trajectory);
  RecordProperty("max_tilt_imu_old_planes_mrad", std::to_string(tilt_imu_old));
  // The LiDAR's tilt with today's planes: the angular term keeps it near gravity's too.
  LioOptions today = o;
  today.imu_tilt = false;
  const double tilt_today = MaxTiltMrad(RunLio(s, today).trajectory);
  RecordProperty("max_tilt_lidar_today_mrad", std::to_string(tilt_today));  // 5.0 (IMU's 4.7)
  const double tilt = MaxTiltMrad(r.trajectory), tilt_l = MaxTiltMrad(l.trajectory);
  const LioMetrics m = EvaluateLio(r.trajectory, s.ground_truth);
  const LioMetrics ml = EvaluateLio(l.trajectory, s.ground_truth);
  RecordProperty("max_tilt_mrad", std::to_string(tilt));
  RecordProperty("max_tilt_lidar_mrad", std::to_string(tilt_l));
  EXPECT_LT(tilt, 6.0);                   // 4.7 mrad
  EXPECT_LT(tilt_imu_old, 0.5 * tilt_l);  // imu_tilt's part (3.7 against 11.1 mrad)
  EXPECT_LT(tilt_today, 0.7 * tilt_l);    // the planes' part (5.0 against 11.1 mrad)
  EXPECT_LT(m.drift_percent, 0.3);
  EXPECT_LT(m.drift_percent, ml.drift_percent);
  // The scans' own degeneracy is still counted (not the two tilt directions left out).
  EXPECT_LT(r.remapped_scans, r.scans / 2);
}

TEST(Lio, GravityHeldAttitudeBoundsTheCorridorOnAnotherNoiseSeed) {
  // The whole corridor re-recorded with noise seed 2 (the scenario's is 13): from ~23 s on
  // the LiDAR sees no end of it. A window with the previous pose held, a loose velocity
  // prior and no degeneracy-aware update lets the gravity of a drifting pitch into the
  // velocity (about 25 % drift). The default window keeps it at the IMU's dead reckoning
  // (under 1 %).
  vehicle::Scenario sc = vehicle::LoadScenario(Scenario("lio_corridor"));
  sc.seed = 2;
  const std::string bag = ScratchPath("lio_corridor_seed2.bag");
  vehicle::RecordScenarioBag(sc, bag);
  const LioSequence s = ReadLioBag(bag);
  const LioResult r = RunLio(s, LioOptions{});
  const LioMetrics now = EvaluateLio(r.trajectory, s.ground_truth);
  EXPECT_NEAR(now.distance_m, 86.3, 0.5);
  EXPECT_LT(now.drift_percent, 2.0);
  EXPECT_LT(now.ate_rmse_m, 1.5);
  EXPECT_LE(r.remapped_directions, 6 * r.remapped_scans);
  EXPECT_GE(r.remapped_directions, r.remapped_scans);
  LioOptions former;
  former.prior_rotation_sigma_rad = 0.0;
  former.prior_velocity_sigma_mps = 0.05;
  former.degeneracy_threshold = 0.0;
  former.marginal_prior = false;  // and planes of 5 neighbours within 1 m
  former.plane_neighbors = 5;
  former.max_plane_distance_m = 1.0;
  former.point_angular_sigma_rad = 0.0;
  const LioResult f = RunLio(s, former);
  EXPECT_EQ(f.remapped_scans, 0);
  EXPECT_GT(EvaluateLio(f.trajectory, s.ground_truth).drift_percent, 3.0 * now.drift_percent);
}

TEST(Lio, PointPlaneSigmaWeighsFarGrazingPlanesLess) {
  LioOptions o;
  o.point_sigma_m = 0.05;
  o.point_angular_sigma_rad = 0.003;
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // A wall 45 m ahead, facing the sensor: an angular error moves its points along it.
  EXPECT_NEAR(PointPlaneSigma(Eigen::Vector3d(45, 0, 0), -Eigen::Vector3d::UnitX(), o), 0.05,
              1e-12);
  // The ground 45 m ahead (a ring 1 deg down): |ray x n| is the horizontal range.
  const Eigen::Vector3d ground(45.0, 0.0, -45.0 * std::tan(M_PI / 180.0));
  EXPECT_NEAR(PointPlaneSigma(ground, up, o), std::hypot(0.05, 0.003 * 45.0), 1e-12);
  // 3 m away the same ground weighs nearly as the point noise alone; at 45 degrees the
  // angular term's variance is half that across the ray.
  EXPECT_NEAR(PointPlaneSigma(ground / 15.0, up, o), std::hypot(0.05, 0.009), 1e-12);
  const Eigen::Vector3d n45 = Eigen::Vector3d(1, 0, 1).normalized();
  EXPECT_NEAR(PointPlaneSigma(Eigen::Vector3d(-20, 0, 0), n45, o),
              std::hypot(0.05, 0.003 * 20.0 * std::sqrt(0.5)), 1e-12);
  // Off: the point noise alone, whatever the geometry.
  o.point_angular_sigma_rad = 0.0;
  EXPECT_EQ(PointPlaneSigma(ground, up, o), 0.05);
  o.point_angular_sigma_rad = -1e-3;
  EXPECT_NE(ErrorOf([&] { ValidateLioOptions(o); }).find("point_angular_sigma_rad"),
            std::string::npos);
}

TEST(Lio, OpenFieldHoldsThroughItsFeaturelessStretch) {
  // data/scenarios/lio_open_field.yaml whole (46 s, the shipped seed): about 6 s with only
  // the ground within the LiDAR's range, and long stretches before and after it where the
  // only walls are 30-50 m away. The fixed-sigma window with planes of 5 neighbours
  // within 1 m and no angular term drifts about 3 % here; the defaults about 0.3 %.
  const LioSequence& s = Recorded("lio_open_field", 46.0);
  const LioResult r = RunLio(s, LioOptions{});
  const LioMetrics m = EvaluateLio(r.trajectory, s.ground_truth);
  RecordProperty("drift_percent", std::to_string(m.drift_percent));
  EXPECT_NEAR(m.distance_m, 82.3, 0.5);
  EXPECT_LT(m.drift_percent, 0.5);
  EXPECT_LT(m.ate_rmse_m, 0.2);
  EXPECT_GT(r.remapped_scans, 20);  // the stretch is seen as degenerate
  LioOptions before;
  before.marginal_prior = false;
  before.plane_neighbors = 5;
  before.max_plane_distance_m = 1.0;
  before.point_angular_sigma_rad = 0.0;
  const LioMetrics b = EvaluateLio(RunLio(s, before).trajectory, s.ground_truth);
  RecordProperty("drift_percent_session11", std::to_string(b.drift_percent));
  EXPECT_GT(b.drift_percent, 4.0 * m.drift_percent);
}

TEST(Lio, VerticalVelocityFactorSeesAPitchError) {
  // The scenarios' mount: the IMU level, 0.2 m ahead of and 0.3 m above the base, so the
  // base origin is at p_IB = (-0.2, 0, -0.3) in the IMU frame. Driving at 2 m/s along world
  // x (level) with the attitude pitched by theta about y: the body-frame velocity
  // R_y(theta)^T (2, 0, 0) has z = 2 sin(theta); a pitch rate w_y adds (w x p_IB)_z =
  // -w_y p_IB.x = 0.2 w_y; a yaw rate adds nothing vertical.
  const double theta = 0.005, sigma = 0.02, wy = 0.1;
  const SE3 T_imu_base(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-0.2, 0.0, -0.3));
  const Eigen::Vector3d omega(0.0, wy, 0.7);
  std::unique_ptr<ceres::CostFunction> f(MakeVerticalVelocityFactor(omega, T_imu_base, sigma));
  ASSERT_EQ(f->num_residuals(), 1);
  const auto residual = [&](double pitch, double* jac_v) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
    double pose[7] = {5.0, -1.0, 0.3, q.x(), q.y(), q.z(), q.w()};
    double v[3] = {2.0, 0.0, 0.0};
    const double* params[2] = {pose, v};
    double r = 0.0;
    double* jacobians[2] = {nullptr, jac_v};
    EXPECT_TRUE(f->Evaluate(params, &r, jac_v ? jacobians : nullptr));
    return r;
  };
  double jac_v[3];
  EXPECT_NEAR(residual(theta, jac_v), (2.0 * std::sin(theta) + 0.2 * wy) / sigma, 1e-12);
  // dr/dv_W = (R e_z)^T / sigma = (sin theta, 0, cos theta) / sigma.
  EXPECT_NEAR(jac_v[0], std::sin(theta) / sigma, 1e-12);
  EXPECT_NEAR(jac_v[1], 0.0, 1e-12);
  EXPECT_NEAR(jac_v[2], std::cos(theta) / sigma, 1e-12);
  // dr/dtheta = 2 cos(theta) / sigma: 1 mrad of pitch at 2 m/s is 0.1 sigma.
  const double h = 1e-6;
  EXPECT_NEAR((residual(theta + h, nullptr) - residual(theta - h, nullptr)) / (2.0 * h),
              2.0 * std::cos(theta) / sigma, 1e-5);
  // Level and without pitch rate: no residual.
  std::unique_ptr<ceres::CostFunction> yaw_only(
      MakeVerticalVelocityFactor(Eigen::Vector3d(0.0, 0.0, 0.7), T_imu_base, sigma));
  {
    double pose[7] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0};
    double v[3] = {2.0, 0.3, 0.0};
    const double* params[2] = {pose, v};
    double r = 1.0;
    EXPECT_TRUE(yaw_only->Evaluate(params, &r, nullptr));
    EXPECT_NEAR(r, 0.0, 1e-12);
  }
  EXPECT_NE(
      ErrorOf([&] { delete MakeVerticalVelocityFactor(omega, T_imu_base, 0.0); }).find("sigma_mps"),
      std::string::npos);
  LioOptions o;
  o.nhc_vertical_sigma_mps = -1.0;
  EXPECT_NE(ErrorOf([&] { ValidateLioOptions(o); }).find("nhc_vertical_sigma_mps"),
            std::string::npos);
  // In the window (IMU mode): it moves the estimate, within the drive's accuracy; the
  // LiDAR-only mode has no velocity state and ignores it.
  const LioSequence& s = Recorded("lio_outdoor", 12.0);
  o.nhc_vertical_sigma_mps = 0.01;
  const LioResult plain = RunLio(s, LioOptions{}), nhc = RunLio(s, o);
  ASSERT_EQ(plain.trajectory.size(), nhc.trajectory.size());
  EXPECT_GT((plain.trajectory.back().position - nhc.trajectory.back().position).norm(), 1e-7);
  EXPECT_LT(EvaluateLio(nhc.trajectory, s.ground_truth).ate_rmse_m, 0.02);
  LioOptions lo;
  lo.lidar_only = true;
  const LioSequence& short_drive = Recorded("lio_outdoor", 3.0);
  const LioResult lidar = RunLio(short_drive, lo);
  lo.nhc_vertical_sigma_mps = 0.01;
  EXPECT_EQ(RunLio(short_drive, lo).trajectory.back().position, lidar.trajectory.back().position);
}

TEST(Lio, StartThatIsNotStaticIsRejected) {
  LioSequence s = Recorded("lio_outdoor", 3.0);
  for (msg::Imu& i : s.imu)
    i.linear_acceleration_mps2.x() += 2.0 * std::sin(40.0 * i.header.stamp_s);
  EXPECT_NE(ErrorOf([&] { RunLio(s, LioOptions{}); }).find("not static"), std::string::npos);
  LioSequence none = s;
  none.imu.clear();
  EXPECT_NE(ErrorOf([&] { RunLio(none, LioOptions{}); }).find("no IMU sample"), std::string::npos);
  LioOptions lo;
  lo.lidar_only = true;
  EXPECT_NO_THROW(RunLio(none, lo));  // lidar_only needs no IMU
  LioSequence empty;
  EXPECT_NE(ErrorOf([&] { RunLio(empty, lo); }).find("no scan"), std::string::npos);
}

TEST(Lio, BagsWithoutTheTopicsAreRejected) {
  // box_room records a 3D LiDAR but no IMU and no ground truth topic with motion.
  vehicle::Scenario sc = vehicle::LoadScenario(Scenario("box_room"));
  sc.duration_s = 0.5;
  const std::string bag = ScratchPath("box_room.bag");
  vehicle::RecordScenarioBag(sc, bag);
  EXPECT_NE(ErrorOf([&] { ReadLioBag(bag); }).find("/imu/data"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadLioBag(bag, false, "/imu/data", "/nope"); }).find("/nope"),
            std::string::npos);
  const LioSequence s = ReadLioBag(bag, false);
  ASSERT_FALSE(s.scans.empty());
  LioOptions o;
  o.lidar_only = true;
  const LioResult r = RunLio(s, o);
  // Standing still in the room: the estimate does not move.
  for (const StampedPose& p : r.trajectory) {
    EXPECT_LT((p.position - r.trajectory.front().position).norm(), 0.01);
  }
  EXPECT_NE(ErrorOf([&] { ReadLioBag(WriteBytes("not_a.bag", "garbage")); }).find("not_a.bag"),
            std::string::npos);
}

TEST(Lio, OptionsFileIsReadStrictly) {
  const LioOptions o = LoadLioOptions(
      WriteBytes("lio_ok.yaml",
                 "scan_voxel_m: 0.4\nloss: huber\nimu_noise: {accel_random_walk: 1e-3}\n"
                 "lidar_only: true\nmax_iterations: 7\nnum_threads: 2\n"
                 "wheel_speed_sigma_mps: 0.1\nmap_update_every: 2\n"
                 "degeneracy_threshold: 0\nprior_rotation_sigma_rad: 0.02\n"
                 "marginal_prior: false\nmap_drift_rotation_sigma: 0.002\n"
                 "nhc_vertical_sigma_mps: 0.02\npoint_angular_sigma_rad: 0.001\n"));
  EXPECT_EQ(o.scan_voxel_m, 0.4);
  EXPECT_EQ(o.loss, RobustLoss::kHuber);
  EXPECT_EQ(o.imu_noise.accel_random_walk, 1e-3);
  EXPECT_TRUE(o.lidar_only);
  EXPECT_EQ(o.max_iterations, 7);
  EXPECT_EQ(o.num_threads, 2);
  EXPECT_EQ(o.wheel_speed_sigma_mps, 0.1);
  EXPECT_EQ(o.map_update_every, 2);
  EXPECT_EQ(o.degeneracy_threshold, 0.0);
  EXPECT_EQ(o.prior_rotation_sigma_rad, 0.02);
  EXPECT_FALSE(o.marginal_prior);  // true by default
  EXPECT_EQ(o.map_drift_rotation_sigma, 0.002);
  EXPECT_EQ(o.nhc_vertical_sigma_mps, 0.02);
  EXPECT_EQ(o.point_angular_sigma_rad, 0.001);
  const auto error = [](const std::string& text) {
    return ErrorOf([&] { LoadLioOptions(WriteBytes("lio_bad.yaml", text)); });
  };
  EXPECT_NE(error("scan_voxel: 0.4\n").find("lio_bad.yaml:1: scan_voxel: unknown key"),
            std::string::npos);
  EXPECT_NE(error("loss: l2\n").find("'l2' is not one of"), std::string::npos);
  EXPECT_NE(error("scan_voxel_m: -1\n").find("scan_voxel_m"), std::string::npos);
  EXPECT_NE(error("num_threads: 0\n").find("num_threads"), std::string::npos);
  EXPECT_NE(error("degeneracy_threshold: -1\n").find("degeneracy_threshold"), std::string::npos);
  EXPECT_NE(error("prior_rotation_sigma_rad: .nan\n").find("prior_rotation_sigma_rad"),
            std::string::npos);
  EXPECT_NE(error("map_drift_rotation_sigma: -1\n").find("map_drift_rotation_sigma"),
            std::string::npos);
  EXPECT_NE(error("nhc_vertical_sigma_mps: -0.01\n").find("nhc_vertical_sigma_mps"),
            std::string::npos);
  EXPECT_NE(error("nhc_vertical_sigma_mps: .inf\n").find("nhc_vertical_sigma_mps"),
            std::string::npos);
  EXPECT_NE(error("marginal_prior: maybe\n").find("marginal_prior"), std::string::npos);
  EXPECT_TRUE(LoadLioOptions(WriteBytes("lio_tilt.yaml", "marginal_prior: true\nimu_tilt: true\n"))
                  .imu_tilt);
  EXPECT_NE(error("point_angular_sigma_rad: -0.001\n").find("point_angular_sigma_rad"),
            std::string::npos);
  EXPECT_NE(error("point_angular_sigma_rad: .nan\n").find("point_angular_sigma_rad"),
            std::string::npos);
  EXPECT_NE(
      error("imu_tilt: true\nmarginal_prior: false\n").find("imu_tilt: true needs marginal_prior"),
      std::string::npos);
  EXPECT_NE(error("imu_tilt: true\nmarginal_prior: true\ndegeneracy_threshold: 0\n")
                .find("imu_tilt: true needs degeneracy_threshold > 0"),
            std::string::npos);
  EXPECT_NE(error("imu_tilt: true\nmarginal_prior: true\nlidar_only: true\n")
                .find("imu_tilt: true needs the IMU"),
            std::string::npos);
  EXPECT_NE(error("imu_tilt: 2\n").find("imu_tilt"), std::string::npos);
  EXPECT_NE(error("max_iterations: many\n").find("max_iterations: 'many' is not a number"),
            std::string::npos);
  EXPECT_NE(error("imu_noise: {gyro: 1}\n").find("imu_noise.gyro: unknown key"), std::string::npos);
  EXPECT_NE(error("scan_voxel_m: [1\n").find("lio_bad.yaml:"), std::string::npos);
  EXPECT_NE(ErrorOf([] { LoadLioOptions("/nonexistent/lio.yaml"); }).find("cannot open"),
            std::string::npos);
}

TEST(Lio, MetricsOfKnownTrajectories) {
  // A straight 10 m reference; the estimate is shifted by 1 m (ATE 0 after alignment,
  // no drift) or stretched by 2 % (drift 2 %).
  std::vector<StampedPose> ref, shifted, stretched;
  for (int k = 0; k <= 100; ++k) {
    StampedPose p;
    p.t_s = 0.1 * k;
    p.position = Eigen::Vector3d(0.1 * k, 0, 0);
    ref.push_back(p);
    p.position.y() += 1.0;
    shifted.push_back(p);
    p.position = Eigen::Vector3d(0.102 * k, 0, 0);
    stretched.push_back(p);
  }
  const LioMetrics a = EvaluateLio(shifted, ref);
  EXPECT_NEAR(a.ate_rmse_m, 0.0, 1e-9);
  EXPECT_NEAR(a.drift_percent, 0.0, 1e-9);
  EXPECT_NEAR(a.distance_m, 10.0, 1e-9);
  EXPECT_NEAR(EvaluateLio(stretched, ref).drift_percent, 2.0, 1e-9);
  EXPECT_THROW(EvaluateLio({}, ref), std::invalid_argument);
}

// ---- degeneracy-aware update ----------------------------------------------------------

// A corridor along world x: two walls (y = +-2.75) and the floor (z = 0), seen from a body
// pose T_true. Each plane point's target offset gets 2 cm of seeded noise and its normal a
// tilt of up to 0.02 rad, as noisy plane fits have: the spurious along-corridor
// information a real scan has.
struct Corridor {
  SE3 T_true;
  std::vector<Eigen::Vector3d> points, normals, targets;  // body; world; world
};

Corridor MakeCorridor(bool noisy) {
  Corridor c;
  c.T_true = SE3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ())),
                 Eigen::Vector3d(3.0, 0.2, 0.8));
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto add = [&](const Eigen::Vector3d& w, const Eigen::Vector3d& n) {
    c.points.push_back(c.T_true.Inverse() * w);
    Eigen::Vector3d tilted = n, q = w;
    if (noisy) {
      tilted = (n + 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng))).normalized();
      q += 0.02 * noise(rng) * n;
    }
    c.normals.push_back(tilted);
    c.targets.push_back(q);
  };
  for (double x = -15.0; x <= 20.0; x += 0.5) {
    for (double z = 0.25; z < 3.0; z += 0.5) {
      add({x, 2.75, z}, {0, -1, 0});
      add({x, -2.75, z}, {0, 1, 0});
    }
    for (double y = -2.5; y <= 2.5; y += 0.5) add({x, y, 0.0}, {0, 0, 1});
  }
  return c;
}

// r = n^T (T p - q) / sigma on an SE3Manifold block.
struct PlaneResidual {
  Eigen::Vector3d p, n, q;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const Eigen::Quaternion<T> rot(x[6], x[3], x[4], x[5]);
    const Eigen::Matrix<T, 3, 1> w = rot * p.cast<T>() + Eigen::Matrix<T, 3, 1>(x[0], x[1], x[2]);
    r[0] = n.cast<T>().dot(w - q.cast<T>()) / T(0.05);
    return true;
  }
};

// The pose registered to the corridor from `start`, on SE3Manifold or restricted to the
// well-observed directions of the information at `start`.
SE3 Register(const Corridor& c, const SE3& start, bool degeneracy_aware, PoseDegeneracy* d) {
  double x[7];
  opt::SE3PoseToParameters(start, x);
  ceres::Problem problem;
  *d = AnalyzePoseDegeneracy(PointToPlaneInformation(start, c.points, c.normals, 0.05), 1e3);
  problem.AddParameterBlock(x, 7,
                            degeneracy_aware ? NewSubspaceSE3Manifold(d->Observed())
                                             : static_cast<ceres::Manifold*>(new opt::SE3Manifold));
  for (size_t k = 0; k < c.points.size(); ++k) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PlaneResidual, 1, 7>(
                                 new PlaneResidual{c.points[k], c.normals[k], c.targets[k]}),
                             nullptr, x);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 50;
  so.function_tolerance = so.gradient_tolerance = so.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  return opt::SE3ParametersToPose(x);
}

TEST(LioDegeneracy, CorridorInformationHasOneNullDirectionAlongIt) {
  const Corridor c = MakeCorridor(false);
  const Eigen::Matrix<double, 6, 6> H =
      PointToPlaneInformation(c.T_true, c.points, c.normals, 0.05);
  const PoseDegeneracy d = AnalyzePoseDegeneracy(H, 1e3);
  // Exact planes: sliding along the corridor changes no residual.
  EXPECT_LT(d.eigenvalues[0], 1e-6 * d.eigenvalues[5]);
  EXPECT_GT(d.eigenvalues[1], 1e4);
  EXPECT_EQ(d.degenerate, 1);
  // The null direction is a translation along world x: rho = R^T e_x, phi = 0.
  Eigen::Matrix<double, 6, 1> along;
  along << c.T_true.rotation().Matrix().transpose() * Eigen::Vector3d::UnitX(),
      Eigen::Vector3d::Zero();
  EXPECT_GT(std::abs(d.eigenvectors.col(0).dot(along)), 1.0 - 1e-9);
  // Remapping drops exactly that part of an update and keeps the rest.
  Eigen::Matrix<double, 6, 1> other;
  other << 0, 0.3, -0.1, 0.01, 0.02, -0.03;
  other -= other.dot(along) * along;
  const Eigen::Matrix<double, 6, 1> remapped = d.Remap(0.5 * along + other);
  EXPECT_LT((remapped - other).norm(), 1e-9);
  EXPECT_EQ(d.Observed().cols(), 5);
  // Threshold 0 is off; bad input is refused.
  EXPECT_EQ(AnalyzePoseDegeneracy(H, 0.0).degenerate, 0);
  Eigen::Matrix<double, 6, 6> bad = H;
  bad(0, 1) += 1.0;
  EXPECT_THROW(AnalyzePoseDegeneracy(bad, 1.0), std::invalid_argument);
  EXPECT_THROW(AnalyzePoseDegeneracy(H, -1.0), std::invalid_argument);
  EXPECT_THROW(PointToPlaneInformation(c.T_true, c.points, {}, 0.05), std::invalid_argument);
  EXPECT_THROW(delete NewSubspaceSE3Manifold(2.0 * d.Observed()), std::invalid_argument);
}

TEST(LioDegeneracy, RemappedSolutionKeepsThePredictionAlongTheCorridor) {
  // The prediction is off by 0.4 m along the corridor, 0.15 m across it, 0.05 m up and
  // 0.03 rad of yaw. The scan can correct all but the first.
  const Corridor c = MakeCorridor(true);
  const SE3 start(Eigen::Quaterniond(Eigen::AngleAxisd(0.13, Eigen::Vector3d::UnitZ())),
                  c.T_true.translation() + Eigen::Vector3d(0.4, 0.15, 0.05));
  PoseDegeneracy d;
  const SE3 aware = Register(c, start, true, &d);
  EXPECT_EQ(d.degenerate, 1);
  // The update has no part along the degenerate direction, which is the corridor's axis
  // (the tilted normals turn it by a few mrad)...
  const SE3::Tangent xi = (start.Inverse() * aware).Log();
  EXPECT_LT(std::abs(xi.dot(d.eigenvectors.col(0))), 1e-4);
  // ... so along the corridor the pose stays at the prediction (to SE3's coupling of
  // rotation and translation: the 0.15 m lateral correction turned by half the 0.03 rad
  // yaw correction is 2 mm along x).
  EXPECT_NEAR(aware.translation().x(), start.translation().x(), 3e-3);
  const SE3 plain = Register(c, start, false, &d);
  EXPECT_GT(std::abs(plain.translation().x() - start.translation().x()), 0.05);
  EXPECT_NEAR(plain.translation().y(), c.T_true.translation().y(), 5e-3);
}

// ---- the marginal prior (marginal_prior, lio.h) ------------------------------------------

// 0.1 s of a 200 Hz IMU at rest, level (gyro 0, specific force +g on z), from state i at
// the origin at rest with zero biases; state j its prediction.
struct RestInterval {
  ImuNoise noise;
  ImuPreintegration pre{ImuBias{}, noise};
  Eigen::Vector3d g{0.0, 0.0, -9.80665};
  NavState i, j;
  RestInterval() {
    for (int k = 0; k < 20; ++k) pre.Integrate(Eigen::Vector3d::Zero(), -g, 0.005);
    j = pre.Predict(i, g);
  }
};

using Matrix15 = Eigen::Matrix<double, 15, 15>;

Matrix15 DiagonalInformation(double sp, double sth, double sv, double sbg, double sba) {
  Eigen::Matrix<double, 15, 1> sigma;
  sigma << Eigen::Vector3d::Constant(sp), Eigen::Vector3d::Constant(sth),
      Eigen::Vector3d::Constant(sv), Eigen::Vector3d::Constant(sbg), Eigen::Vector3d::Constant(sba);
  return sigma.cwiseAbs2().cwiseInverse().asDiagonal();
}

TEST(LioMarginal, CarriedCovarianceOfOneImuIntervalIsTheAnalyticOne) {
  // A prior on state i and one IMU factor (with the bias walk), no LiDAR: the marginal of
  // state j is the EKF's propagation. Level and at rest (R = I, specific force (0, 0, g)):
  // dp_j = dp_i + T dv_i + (g T^2 / 2) dtheta_y,i - (T^2 / 2) dba_x,i + noise, and so on.
  const RestInterval r;
  const double sp = 0.01, sth = 0.002, sv = 0.05, sbg = 1e-4, sba = 0.02;
  const Matrix15 cov = MarginalizeImuWindow(DiagonalInformation(sp, sth, sv, sbg, sba), r.i, r.j,
                                            r.pre, r.g, Eigen::Matrix<double, 6, 6>::Zero())
                           .inverse();
  const double T = r.pre.dt(), g = 9.80665;
  ASSERT_NEAR(T, 0.1, 1e-12);
  const auto& S = r.pre.covariance();  // (dphi, dv, dp)
  const double gyro_p = (r.pre.dp_dbg().row(0) * sbg).squaredNorm();
  const double gyro_v = (r.pre.dv_dbg().row(0) * sbg).squaredNorm();
  const double var_px = sp * sp + T * T * sv * sv + std::pow(g * T * T / 2, 2) * sth * sth +
                        std::pow(T * T / 2, 2) * sba * sba + gyro_p + S(6, 6);
  const double var_vx =
      sv * sv + std::pow(g * T, 2) * sth * sth + T * T * sba * sba + gyro_v + S(3, 3);
  EXPECT_NEAR(cov(0, 0), var_px, 1e-6 * var_px);
  EXPECT_NEAR(cov(6, 6), var_vx, 1e-6 * var_vx);
  // The cross-covariance of p_x and v_x (the terms' products), the attitude (gyro bias
  // over T: dR/dbg = -T I at rest) and the accelerometer bias (its random walk over T).
  const double cov_pv = T * sv * sv + (g * T * T / 2) * (g * T) * sth * sth +
                        (T * T / 2) * T * sba * sba + S(6, 3) +
                        (r.pre.dp_dbg().row(0) * sbg).dot(r.pre.dv_dbg().row(0) * sbg);
  EXPECT_NEAR(cov(0, 6), cov_pv, 1e-6 * cov_pv);
  EXPECT_NEAR(cov(3, 3), sth * sth + T * T * sbg * sbg + S(0, 0), 1e-6 * sth * sth);
  const double sa_rw = r.noise.accel_random_walk;
  EXPECT_NEAR(cov(12, 12), sba * sba + sa_rw * sa_rw * T, 1e-6 * sba * sba);
  // A prior that is not finite, or not positive definite with the factors, is refused.
  Matrix15 bad = DiagonalInformation(sp, sth, sv, sbg, sba);
  bad(0, 0) = NAN;
  const Eigen::Matrix<double, 6, 6> none = Eigen::Matrix<double, 6, 6>::Zero();
  EXPECT_NE(
      ErrorOf([&] { MarginalizeImuWindow(bad, r.i, r.j, r.pre, r.g, none); }).find("not finite"),
      std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              MarginalizeImuWindow(-1e12 * Matrix15::Identity(), r.i, r.j, r.pre, r.g, none);
            }).find("not positive definite"),
            std::string::npos);
}

TEST(LioMarginal, DegenerateDirectionsVarianceGrowsScanOverScan) {
  // Windows chained at rest, the LiDAR observing the pose in every direction but body x
  // (a corridor along x, its degenerate direction dropped as RunLio does): the variance
  // along x grows at every scan, the others stay at the LiDAR's level.
  const RestInterval r;
  Eigen::Matrix<double, 6, 1> lidar;
  lidar << 0.0, 1e4, 1e4, 1e6, 1e6, 1e6;
  Matrix15 info = DiagonalInformation(1e-3, 1e-3, 0.01, 1e-4, 0.01);
  double previous = info.inverse()(0, 0);
  for (int scan = 0; scan < 30; ++scan) {
    info = MarginalizeImuWindow(info, r.j, r.j, r.pre, r.g, lidar.asDiagonal());
    const Matrix15 cov = info.inverse();
    EXPECT_GT(cov(0, 0), previous) << "scan " << scan;
    previous = cov(0, 0);
    EXPECT_LT(cov(1, 1), 1.0 / 1e4) << "scan " << scan;
  }
  EXPECT_GT(previous, 10.0 / 1e4);  // sigma_x > 3 cm, sigma_y < 1 cm
  // Observed along x too, it stays bounded.
  lidar[0] = 1e4;
  info = DiagonalInformation(1e-3, 1e-3, 0.01, 1e-4, 0.01);
  for (int scan = 0; scan < 30; ++scan) {
    info = MarginalizeImuWindow(info, r.j, r.j, r.pre, r.g, lidar.asDiagonal());
  }
  EXPECT_LT(info.inverse()(0, 0), 1.0 / 1e4);
}

TEST(LioMarginal, RunCarriesAGrowingCovarianceAlongTheCorridor) {
  // 40 s into the corridor with the marginal prior: in its featureless part (from ~25 s)
  // the carried covariance is far larger along the corridor (body x) than across it.
  const LioSequence& s = Recorded("lio_corridor", 40.0);
  LioOptions o;
  o.marginal_prior = true;
  const LioResult r = RunLio(s, o);
  ASSERT_EQ(r.state_sigma.size(), static_cast<size_t>(r.scans));
  const auto& last = r.state_sigma.back();
  EXPECT_GT(last[0], 5.0 * last[1]);
  EXPECT_LT(last[1], 0.01);
  EXPECT_GT(r.state_sigma[300][0], 3.0 * r.state_sigma[150][0]);  // 30 s against 15 s
  EXPECT_LT(EvaluateLio(r.trajectory, s.ground_truth).ate_rmse_m, 2.0);
  // Off (the fixed sigmas), nothing is carried.
  LioOptions fixed;
  fixed.marginal_prior = false;
  EXPECT_TRUE(RunLio(Recorded("lio_outdoor", 3.0), fixed).state_sigma.empty());
}
}  // namespace
}  // namespace strnav::estimation
