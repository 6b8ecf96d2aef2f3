#include "strnav/estimation/scan_to_map.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "../planning/data_dir.h"
#include "scan_sim.h"
#include "strnav/estimation/grid_mapping.h"
#include "strnav/estimation/metrics.h"
#include "strnav/estimation/scan_matching.h"
#include "strnav/estimation/scan_to_map_slam.h"
#include "strnav/planning/map_io.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using opt::SE2;
using planning::Cell;
using planning::OccupancyGrid;
using testing::kDeg;
using testing::RayCast;
using testing::Room;
using testing::Segment;

// The segments rasterised at 5 cm; the origin puts the room's walls (integer metres)
// on cell centres, so the map has no half-cell bias.
OccupancyGrid Rasterize(const std::vector<Segment>& walls, double x0, double y0, int w, int h) {
  OccupancyGrid grid(w, h, 0.05, x0 - 0.025, y0 - 0.025, Cell::kFree);
  for (const Segment& s : walls) {
    const int steps = static_cast<int>((s.b - s.a).norm() / 0.01) + 1;
    for (int i = 0; i <= steps; ++i) {
      const Eigen::Vector2d p = s.a + (s.b - s.a) * (static_cast<double>(i) / steps);
      if (const auto c = grid.WorldToCell(p.x(), p.y())) grid.set(*c, Cell::kOccupied);
    }
  }
  return grid;
}

OccupancyGrid RoomMap() { return Rasterize(Room(), -5.0, -4.0, 200, 160); }

std::vector<Eigen::Vector2d> Points(const std::vector<Segment>& walls, const SE2& T_world_laser) {
  return ScanToPoints(RayCast(walls, T_world_laser), 80.0);
}

std::vector<Segment> Corridor() { return {{{-500, -1.0}, {500, -1.0}}, {{-500, 1.0}, {500, 1.0}}}; }

TEST(ScanToMapOptions, InvalidOptionsNameTheField) {
  auto message = [](const ScanToMapOptions& o) {
    try {
      ValidateScanToMapOptions(o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ScanToMapOptions o;
  EXPECT_EQ(message(o), "");
  o.max_iterations = 0;
  EXPECT_EQ(message(o), "scan_to_map: max_iterations: 0 is not >= 1");
  o = {};
  o.loss_scale_m = -1.0;
  EXPECT_NE(message(o).find("loss_scale_m"), std::string::npos);
  o = {};
  o.prior_sigma_rad = std::nan("");
  EXPECT_NE(message(o).find("prior_sigma_rad"), std::string::npos);
  o = {};
  o.min_inlier_fraction = 1.5;
  EXPECT_EQ(message(o), "scan_to_map: min_inlier_fraction: 1.5 is not <= 1");
  o = {};
  o.coarse_loss_factor = 0.5;
  EXPECT_NE(message(o).find("coarse_loss_factor"), std::string::npos);
  o = {};
  o.min_points = 0;
  EXPECT_NE(message(o).find("min_points"), std::string::npos);

  GridMapOptions g;
  EXPECT_NO_THROW(ValidateGridMapOptions(g));
  g.log_odds_miss = 0.1;
  EXPECT_THROW(ValidateGridMapOptions(g), std::invalid_argument);
  g = {};
  g.truncation_m = 0.01;  // below the resolution
  EXPECT_THROW(ValidateGridMapOptions(g), std::invalid_argument);
  g = {};
  g.obstacle_off_log_odds = 1.0;  // above obstacle_on_log_odds
  EXPECT_THROW(OccupancyMapper{g}, std::invalid_argument);
}

TEST(DistanceGrid, FromOccupancyGridTruncatesAndInterpolates) {
  const OccupancyGrid map = RoomMap();
  const DistanceGrid field = DistanceGrid::FromOccupancyGrid(map, 0.5);
  EXPECT_EQ(field.width(), 200);
  // On the wall x = 4, 0.2 m inside, at the centre (truncated).
  EXPECT_NEAR(field.Evaluate({4.0, -1.0}), 0.0, 1e-6);
  Eigen::Vector2d g;
  EXPECT_NEAR(field.Evaluate({3.8, -1.0}, &g), 0.2, 1e-3);
  EXPECT_NEAR(g.x(), -1.0, 0.02);  // the distance grows away from the wall (-x)
  EXPECT_NEAR(g.y(), 0.0, 0.02);
  EXPECT_NEAR(field.Evaluate({-2.0, -0.5}), 0.5, 1e-6);
  EXPECT_NEAR(field.Evaluate({100.0, 0.0}), 0.5, 1e-6);  // outside the grid
  OccupancyGrid rotated(10, 10, 0.1, 0, 0, Cell::kFree, 0.3);
  EXPECT_THROW(DistanceGrid::FromOccupancyGrid(rotated, 0.5), std::invalid_argument);
  EXPECT_THROW(DistanceGrid(0, 5, 0.05, 0, 0, 0.5), std::invalid_argument);
  EXPECT_THROW(DistanceGrid(5, 5, 0.05, 0, 0, 0.0), std::invalid_argument);
}

TEST(MatchScanToMap, RecoversKnownOffsetInRoom) {
  const DistanceGrid field = DistanceGrid::FromOccupancyGrid(RoomMap(), 0.5);
  const SE2 truth(-1.2, 0.4, 20.0 * kDeg);
  const auto points = Points(Room(), truth);
  const SE2 guess = truth * SE2(0.2, -0.15, 5.0 * kDeg);
  const ScanToMapResult r = MatchScanToMap(field, points, guess);
  ASSERT_EQ(r.status, ScanToMapStatus::kAccepted) << ScanToMapStatusName(r.status);
  EXPECT_NEAR(r.T_map_laser.x(), truth.x(), 0.01);
  EXPECT_NEAR(r.T_map_laser.y(), truth.y(), 0.01);
  EXPECT_NEAR(r.T_map_laser.angle(), truth.angle(), 0.2 * kDeg);
  EXPECT_GT(r.inlier_fraction, 0.95);
  EXPECT_LT(r.mean_distance_m, 0.02);
  EXPECT_GT(r.constraint, 0.2);  // a room constrains both directions
  // The covariance is positive definite and small (many points within a few cm).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(r.covariance);
  EXPECT_GT(eig.eigenvalues()(0), 0.0);
  EXPECT_LT(std::sqrt(r.covariance(0, 0)), 0.01);
  EXPECT_LT(std::sqrt(r.covariance(1, 1)), 0.01);
}

TEST(MatchScanToMap, WrongMapIsRejected) {
  // The scan of the room against a corridor map: few points near a wall.
  const OccupancyGrid corridor = Rasterize(Corridor(), -10.0, -5.0, 400, 200);
  const DistanceGrid field = DistanceGrid::FromOccupancyGrid(corridor, 0.5);
  const SE2 pose(-1.2, 0.4, 20.0 * kDeg);
  const ScanToMapResult r = MatchScanToMap(field, Points(Room(), pose), pose);
  EXPECT_FALSE(r.usable()) << ScanToMapStatusName(r.status);
  EXPECT_LT(r.inlier_fraction, 0.3);
  EXPECT_EQ(r.T_map_laser.x(), pose.x());  // the prediction is returned
  // And too few points.
  const std::vector<Eigen::Vector2d> few = {{1, 0}, {0, 1}};
  EXPECT_EQ(MatchScanToMap(field, few, pose).status, ScanToMapStatus::kTooFewPoints);
}

TEST(MatchScanToMap, CorridorIsDegenerateAndItsAxisUncertain) {
  const OccupancyGrid map = Rasterize(Corridor(), -10.0, -5.0, 400, 200);
  const DistanceGrid field = DistanceGrid::FromOccupancyGrid(map, 0.5);
  const SE2 truth(0.3, 0.2, 10.0 * kDeg);
  // Only the returns within 8 m: the corridor's ends are never seen.
  std::vector<Eigen::Vector2d> points;
  for (const auto& p : Points(Corridor(), truth))
    if (p.norm() < 8.0) points.push_back(p);
  const SE2 guess = truth * SE2(0.3, 0.1, 2.0 * kDeg);
  const ScanToMapResult r = MatchScanToMap(field, points, guess);
  EXPECT_EQ(r.status, ScanToMapStatus::kDegenerate) << ScanToMapStatusName(r.status);
  EXPECT_TRUE(r.usable());
  EXPECT_LT(r.constraint, 0.01);
  EXPECT_GT(std::abs(r.weak_direction.x()), 0.99);  // along the corridor
  // Across the corridor and in heading the scan fixes the pose...
  EXPECT_NEAR(r.T_map_laser.y(), truth.y(), 0.01);
  EXPECT_NEAR(r.T_map_laser.angle(), truth.angle(), 0.2 * kDeg);
  // ... along it the prior keeps the prediction, and the covariance says so.
  EXPECT_NEAR(r.T_map_laser.x(), guess.x(), 0.05);
  EXPECT_GT(r.covariance(0, 0), 100.0 * r.covariance(1, 1));
  EXPECT_NEAR(std::sqrt(r.covariance(0, 0)), ScanToMapOptions{}.prior_sigma_m, 0.05);
}

// An occupied cell at the world point or one of its 8 neighbours (a wall on a cell
// boundary may land in either cell).
bool OccupiedNear(const OccupancyGrid& map, double x, double y) {
  const auto c = map.WorldToCell(x, y);
  if (!c) return false;
  for (int dc = -1; dc <= 1; ++dc) {
    for (int dr = -1; dr <= 1; ++dr) {
      const planning::CellIndex n{c->col + dc, c->row + dr};
      if (map.Contains(n) && map.at(n) == Cell::kOccupied) return true;
    }
  }
  return false;
}

TEST(OccupancyMapper, WallsBecomeOccupiedAndFieldMatchesARecomputation) {
  GridMapOptions o;
  o.truncation_m = 0.3;
  OccupancyMapper mapper(o);
  // A walk through the room turning a full circle, scans inserted at the true poses.
  for (int k = 0; k < 24; ++k) {
    const SE2 pose(-3.0 + 0.2 * k, -1.5 + 0.05 * k, 0.3 * k);
    mapper.Insert(pose, Points(Room(), pose));
  }
  // A person standing at (0, -2) for some scans, then gone: removed again.
  std::vector<Segment> with_person = Room();
  with_person.push_back({{-0.2, -2.0}, {0.2, -2.0}});
  const SE2 looking_down(0, 0, -90 * kDeg);
  for (int k = 0; k < 3; ++k) mapper.Insert(looking_down, Points(with_person, looking_down));
  EXPECT_TRUE(OccupiedNear(mapper.ToOccupancyGrid(), 0.0, -2.0));
  for (int k = 0; k < 10; ++k) mapper.Insert(looking_down, Points(Room(), looking_down));
  const OccupancyGrid map = mapper.ToOccupancyGrid();
  EXPECT_FALSE(OccupiedNear(map, 0.0, -2.0));
  EXPECT_EQ(map.at(*map.WorldToCell(0.0, -2.0)), Cell::kFree);
  // Cells on the walls and the pillar's faces seen from the walk (not its back, x = 2
  // and y = 2) are occupied, the inside free.
  int walls = 0, walls_occupied = 0;
  const std::vector<Segment> room = Room();
  for (const int i : {0, 1, 2, 3, 4, 7}) {
    const Segment& s = room[static_cast<size_t>(i)];
    for (double u = 0.05; u <= 0.95; u += 0.05) {
      const Eigen::Vector2d p = s.a + u * (s.b - s.a);
      ++walls;
      walls_occupied += OccupiedNear(map, p.x(), p.y()) ? 1 : 0;
    }
  }
  EXPECT_GE(walls_occupied, walls * 95 / 100);
  EXPECT_EQ(map.at(*map.WorldToCell(-2.0, 0.0)), Cell::kFree);
  EXPECT_EQ(map.at(*map.WorldToCell(0.5, -1.0)), Cell::kFree);
  EXPECT_GT(mapper.obstacles(), 500);
  // The incremental field equals the field recomputed from the final obstacles.
  const DistanceGrid recomputed = DistanceGrid::FromOccupancyGrid(map, o.truncation_m);
  double max_diff = 0.0;
  for (int r = 0; r < map.height(); ++r) {
    for (int c = 0; c < map.width(); ++c) {
      double x = 0.0, y = 0.0;
      map.CellToWorld({c, r}, &x, &y);
      const DistanceGrid& f = mapper.field();
      const int fc = static_cast<int>(std::floor((x - f.origin_x_m()) / f.resolution_m()));
      const int fr = static_cast<int>(std::floor((y - f.origin_y_m()) / f.resolution_m()));
      max_diff =
          std::max(max_diff, std::abs(static_cast<double>(f.at(fc, fr)) - recomputed.at(c, r)));
    }
  }
  EXPECT_LT(max_diff, 1e-4);
}

// A synthetic log: a walk in the room with odometry that drifts (scale and heading).
CarmenLog RoomLog() {
  CarmenLog log;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  SE2 truth(-3.2, -2.4, 0.2), odom = truth;
  for (int k = 0; k < 60; ++k) {
    const SE2 step(0.08, 0.0, (k / 15) % 2 == 0 ? 0.05 : -0.04);
    truth = truth * step;
    odom =
        odom * SE2(0.08 * 1.05 + 0.005 * noise(rng), 0.0, step.angle() + 0.01 + 0.005 * noise(rng));
    CarmenLaserScan scan = RayCast(Room(), truth);
    scan.odom_pose = {odom.x(), odom.y(), odom.angle()};
    scan.laser_pose = scan.odom_pose;
    scan.ipc_timestamp_s = 0.2 * k;
    log.scans.push_back(scan);
  }
  return log;
}

SE2 TruthOfRoomLog(int k) {
  SE2 truth(-3.2, -2.4, 0.2);
  for (int i = 0; i <= k; ++i) truth = truth * SE2(0.08, 0.0, (i / 15) % 2 == 0 ? 0.05 : -0.04);
  return truth;
}

TEST(LocalizeInMap, TracksAPrebuiltMapLoadedFromYaml) {
  const std::string yaml = strnav::testing::ScratchPath("room_map.yaml");
  planning::SaveRosMap(yaml, RoomMap());
  const OccupancyGrid map = planning::LoadRosMap(yaml);
  const CarmenLog log = RoomLog();
  // Start 10 cm and 2 degrees off the true first pose.
  const SE2 start = TruthOfRoomLog(0) * SE2(0.1, -0.05, 2.0 * kDeg);
  const ScanToMapSlamResult r = LocalizeInMap(log, map, start);
  ASSERT_EQ(r.trajectory.size(), log.scans.size());
  EXPECT_EQ(r.rejected, 0);
  double max_err = 0.0;
  for (size_t k = 0; k < log.scans.size(); ++k) {
    const SE2 t = TruthOfRoomLog(static_cast<int>(k));
    max_err = std::max(max_err, (r.trajectory[k].position.head<2>() - t.translation()).norm());
  }
  EXPECT_LT(max_err, 0.02);
  // The raw odometry ends far away.
  const auto& last = log.scans.back().odom_pose;
  EXPECT_GT(std::hypot(last.x_m - TruthOfRoomLog(59).x(), last.y_m - TruthOfRoomLog(59).y()), 0.3);
}

// The largest distance of the estimate from the truth of RoomLog, in the map frame
// (the first scan's odometry pose).
double MaxRoomLogError(const CarmenLog& log, const ScanToMapSlamResult& r) {
  const SE2 first = TruthOfRoomLog(0);
  const SE2 o(log.scans[0].odom_pose.x_m, log.scans[0].odom_pose.y_m,
              log.scans[0].odom_pose.theta_rad);
  double max_err = 0.0;
  for (size_t k = 0; k < log.scans.size(); ++k) {
    const SE2 expected = o * first.Inverse() * TruthOfRoomLog(static_cast<int>(k));
    max_err =
        std::max(max_err, (r.trajectory[k].position.head<2>() - expected.translation()).norm());
  }
  return max_err;
}

TEST(RunScanToMapSlam, MapsTheRoomAndCorrectsOdometry) {
  const CarmenLog log = RoomLog();
  const ScanToMapSlamResult r = RunScanToMapSlam(log);
  ASSERT_EQ(r.trajectory.size(), log.scans.size());
  EXPECT_GT(r.accepted, 50);
  // The estimate stays within a few cm of the truth, while odometry drifts by
  // decimetres (LocalizeInMap.TracksAPrebuiltMapLoadedFromYaml).
  EXPECT_LT(MaxRoomLogError(log, r), 0.05);
  EXPECT_GT(r.map.width(), 100);
}

TEST(RunEkfScanToMapSlam, FusesOdometryAndMatchesInTheRoom) {
  const CarmenLog log = RoomLog();
  const ScanToMapSlamResult r = RunEkfScanToMapSlam(log);
  ASSERT_EQ(r.trajectory.size(), log.scans.size());
  EXPECT_GT(r.accepted, 50);
  EXPECT_LT(MaxRoomLogError(log, r), 0.05);
  // The filter's covariance: positive, and a few cm at most after a match.
  const Eigen::Matrix3d& P = r.covariances.back();
  EXPECT_GT(P(0, 0), 0.0);
  EXPECT_LT(std::sqrt(P(0, 0)), 0.05);
  EkfSlamOptions bad;
  bad.odom_sigma_mps = 0.0;
  try {
    RunEkfScanToMapSlam(log, bad);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("odom_sigma_mps"), std::string::npos) << e.what();
  }
}

TEST(RunScanToMapSlam, BeatsRawOdometryOnMitCsail) {
  STRNAV_REQUIRE_DATA(log_path, "slam2d/mit-csail.clf.bz2");
  STRNAV_REQUIRE_DATA(rel_path, "slam2d/mit-csail.relations");
  const CarmenLog log = ReadCarmenLog(log_path);
  const auto relations = ReadRelations(rel_path);
  const RelationsResult odom = EvaluateRelations(relations, ScanOdometryTrajectory(log));
  const ScanToMapSlamResult r = RunScanToMapSlam(log);
  const RelationsResult s2m = EvaluateRelations(relations, r.trajectory);
  EXPECT_EQ(s2m.relations, 1172);
  // Measured 0.030 m / 0.34 deg against raw odometry's 1.681 m / 5.07 deg (56x).
  EXPECT_LT(s2m.translation_m.mean, 0.05);
  EXPECT_LT(s2m.translation_m.mean, odom.translation_m.mean / 30.0);
  EXPECT_LT(s2m.rotation_deg.mean, 0.6);
  EXPECT_EQ(r.rejected, 0);
}

}  // namespace
}  // namespace strnav::estimation
