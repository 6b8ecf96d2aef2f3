#include "plan_commands.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "output.h"
#include "stats.h"
#include "strnav/planning/demo_map.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/hybrid_astar.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/map_generator.h"
#include "strnav/planning/map_io.h"
#include "strnav/planning/map_render.h"
#include "strnav/planning/queries.h"
#include "strnav/planning/smoothing.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/vehicle_config.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
using planning::CellIndex;
using planning::GridPlanner;
using planning::OccupancyGrid;
using planning::PlannerKind;
using planning::PlannerOptions;
using planning::PlanResult;
using planning::PlanStatus;

OccupancyGrid LoadAnyMap(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": map file not found");
  try {
    if (fs::path(path).extension() == ".map") return planning::LoadMovingAiMap(path);
    return planning::LoadRosMap(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

vehicle::VehicleConfig LoadVehicle(const std::string& path) {
  try {
    return vehicle::LoadVehicleConfig(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

Eigen::Vector2d ParsePoint(const std::string& text, const char* what) {
  const std::vector<double> v = ParsePose(text, what);
  return {v[0], v[1]};
}

PlannerOptions Options(const std::string& name, double turning_cost_m) {
  PlannerOptions o;
  if (name == "improved") {
    o.kind = PlannerKind::kImproved;
  } else if (name == "jps") {
    o.kind = PlannerKind::kJps;
  } else if (name != "baseline") {
    throw InputError("--planner '" + name + "': expected baseline, improved or jps");
  }
  o.turning_cost_m = turning_cost_m;
  return o;
}

void WritePathCsv(const std::string& path, const std::vector<Eigen::Vector2d>& points_m) {
  std::string csv = "x_m,y_m\n";
  for (const auto& p : points_m) csv += fmt::format("{:.4f},{:.4f}\n", p.x(), p.y());
  WriteFileAtomic(path, csv);
}

// ---- strnav plan -------------------------------------------------------------
struct PlanArgs {
  std::string map, start, goal, planner = "improved", vehicle, out_csv, png, json, reference;
  std::string hybrid_config;
  double inflation_m = -1.0, turning_cost_m = 0.5, speed_mps = 1.1;
  bool smooth = false;
};

// A pose of --`what` with its yaw for the hybrid planner: inside the map, yaw within
// [-2 pi, 2 pi] rad, the body free.
vehicle::Pose2 HybridPose(const std::string& text, const char* what, const OccupancyGrid& raw,
                          const std::function<bool(const vehicle::Pose2&)>& hits) {
  const std::vector<double> v = ParsePose(text, what);
  if (v.size() != 3) {
    throw InputError(
        fmt::format("--{} '{}': --planner hybrid needs x,y,yaw (m, m, rad)", what, text));
  }
  if (std::abs(v[2]) > 2.0 * M_PI) {
    throw InputError(
        fmt::format("--{} '{}': yaw {} rad is not within [-6.2832, 6.2832] rad", what, text, v[2]));
  }
  if (!raw.WorldToCell(v[0], v[1])) {
    throw InputError(fmt::format("--{} '{}': outside the map", what, text));
  }
  const vehicle::Pose2 q{v[0], v[1], v[2]};
  if (hits(q)) {
    throw InputError(
        fmt::format("--{} '{}': the body at this pose touches an obstacle", what, text));
  }
  return q;
}

// `strnav plan --planner hybrid`: Hybrid A* (hybrid_astar.h) with the body as a disc of
// the inflation radius half a wheelbase ahead of the rear axle.
int RunHybridPlan(const PlanArgs& a) {
  if (a.smooth || !a.reference.empty()) {
    throw InputError(fmt::format("--{}: not for --planner hybrid (its path has cusps)",
                                 a.smooth ? "smooth" : "reference"));
  }
  const OccupancyGrid raw = LoadAnyMap(a.map);
  const vehicle::VehicleConfig vc = LoadVehicle(a.vehicle);
  const double radius = a.inflation_m >= 0 ? a.inflation_m : vc.half_width_m;
  if (radius <= 0.0)
    throw InputError("--inflation-m: the hybrid planner's body needs a radius > 0 m");
  planning::HybridAStarOptions o = planning::HybridAStarOptions::Planner();
  if (!a.hybrid_config.empty()) {
    try {
      o = planning::HybridAStarOptionsSchema().Load(a.hybrid_config, o);
    } catch (const std::runtime_error& e) {
      throw InputError(e.what());
    }
  }
  const planning::CircleFootprint fp = planning::CircleFootprint::Disc(vc.ackermann, radius);
  const auto hits = planning::FootprintCollisionTest(raw, fp);
  const vehicle::Pose2 s = HybridPose(a.start, "start", raw, hits);
  const vehicle::Pose2 g = HybridPose(a.goal, "goal", raw, hits);
  const auto t0 = std::chrono::steady_clock::now();
  const planning::ObstacleDistance od(planning::ReferencePointSpace(raw, fp), g.x_m, g.y_m,
                                      o.xy_resolution_m);
  const double heuristic_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const planning::HybridAStarResult r = planning::PlanHybridAStar(s, g, vc.ackermann, hits, o, &od);
  const double total_ms = (heuristic_s + r.time_s) * 1e3;
  if (!r.found) {
    const std::string msg = fmt::format("plan: {} ({}, {} expansions, {:.1f} ms)", r.message,
                                        planning::ToString(r.status), r.expansions, total_ms);
    if (r.status == planning::HybridStatus::kInvalidInput) throw InputError(msg);
    throw std::runtime_error(msg);
  }
  double max_kappa = 0.0;
  std::string csv = "x_m,y_m,yaw_rad,reverse\n";
  std::vector<planning::MapPolyline> lines;
  for (size_t i = 0; i < r.segments.size(); ++i) {
    const planning::MotionSegment& seg = r.segments[i];
    std::vector<Eigen::Vector2d> pts;
    for (size_t k = 0; k < seg.poses.size(); ++k) {
      const vehicle::Pose2& q = seg.poses[k];
      pts.emplace_back(q.x_m, q.y_m);
      if (k == 0 && !lines.empty()) continue;  // the previous segment's last pose
      csv += fmt::format("{:.4f},{:.4f},{:.5f},{}\n", q.x_m, q.y_m, q.yaw_rad, seg.reverse ? 1 : 0);
      if (k > 0) {
        const vehicle::Pose2& p = seg.poses[k - 1];
        const double chord = std::hypot(q.x_m - p.x_m, q.y_m - p.y_m);
        if (chord > 0.0) max_kappa = std::max(max_kappa, std::abs(q.yaw_rad - p.yaw_rad) / chord);
      }
    }
    lines.push_back({pts,
                     seg.reverse ? std::array<unsigned char, 3>{30, 80, 220}
                                 : std::array<unsigned char, 3>{220, 30, 30},
                     2, i < 2 ? (seg.reverse ? "hybrid, reverse" : "hybrid, forward") : ""});
  }
  fmt::print(
      "hybrid A*: length {:.2f} m in {} segment{}, {} gear change{}, max curvature {:.3f} 1/m "
      "(limit {:.3f}), {} expansions, {:.2f} ms (2-D heuristic {:.2f} ms, search {:.2f} ms){}\n",
      r.length_m, r.segments.size(), r.segments.size() == 1 ? "" : "s", r.gear_changes,
      r.gear_changes == 1 ? "" : "s", max_kappa, vehicle::MaxCurvature(vc.ackermann), r.expansions,
      total_ms, heuristic_s * 1e3, r.time_s * 1e3,
      r.analytic ? ", ends with a Reeds-Shepp shot" : "");
  if (!a.out_csv.empty()) WriteFileAtomic(a.out_csv, csv);
  if (!a.png.empty()) planning::RenderMapPng(a.png, raw, lines);
  if (!a.json.empty()) {
    WriteJsonAtomic(a.json, {{"status", planning::ToString(r.status)},
                             {"length_m", r.length_m},
                             {"segments", r.segments.size()},
                             {"gear_changes", r.gear_changes},
                             {"max_curvature_inv_m", max_kappa},
                             {"analytic_expansion", r.analytic},
                             {"expansions", r.expansions},
                             {"planning_time_ms", total_ms},
                             {"heuristic_time_ms", heuristic_s * 1e3},
                             {"search_time_ms", r.time_s * 1e3}});
  }
  return 0;
}

int RunPlan(const PlanArgs& a) {
  if (a.planner == "hybrid") return RunHybridPlan(a);
  if (a.planner != "baseline" && a.planner != "improved" && a.planner != "jps") {
    throw InputError("--planner '" + a.planner + "': expected baseline, improved, jps or hybrid");
  }
  const OccupancyGrid raw = LoadAnyMap(a.map);
  const vehicle::VehicleConfig vc = LoadVehicle(a.vehicle);
  const double radius = a.inflation_m >= 0 ? a.inflation_m : vc.half_width_m;
  const OccupancyGrid grid = planning::Inflate(raw, radius);
  const Eigen::Vector2d s = ParsePoint(a.start, "start"), g = ParsePoint(a.goal, "goal");
  GridPlanner planner(grid);
  const PlanResult r = planner.PlanWorld(s, g, Options(a.planner, a.turning_cost_m));
  if (r.status != PlanStatus::kSolved) {
    const bool bad_input = r.status != PlanStatus::kNoPath && r.status != PlanStatus::kLimit;
    const std::string msg = fmt::format("plan: {} ({})", r.message, planning::ToString(r.status));
    if (bad_input) throw InputError(msg + "; inflation radius " + std::to_string(radius) + " m");
    throw std::runtime_error(msg);
  }
  const planning::PathMetrics m = planning::ComputePathMetrics(r.points_m);
  fmt::print(
      "{}: {} vertices, length {:.2f} m, turning {:.1f} deg, {} inflection points, "
      "{} expansions, {:.2f} ms\n",
      a.planner == "jps" ? "jps" : a.planner + " A*", r.points_m.size(), m.length_m,
      m.turning_angle_deg, m.inflection_points, r.summary.expansions, r.summary.total_time_s * 1e3);
  std::vector<Eigen::Vector2d> path = r.points_m;
  std::vector<planning::MapPolyline> lines = {{r.points_m, {220, 30, 30}, 2, a.planner}};
  if (a.smooth) {
    const planning::PathSmoother smoother(raw, grid);
    planning::SmootherOptions so;
    so.max_curvature_inv_m = 0.9 * vehicle::MaxCurvature(vc.ackermann);
    so.clearance_m = radius + 0.15;
    const planning::SmoothResult sr = smoother.Smooth(path, so);
    fmt::print(
        "smoothing: {}, {} samples, max curvature {:.2f} 1/m (limit {:.2f}), min "
        "clearance {:.2f} m, {} evaluations, {:.1f} ms{}\n",
        sr.smoothed ? "done" : "kept the A* path", sr.points_m.size(), sr.max_curvature_inv_m,
        so.max_curvature_inv_m, sr.min_clearance_m, sr.evaluations, sr.time_s * 1e3,
        sr.message.empty() ? "" : " (" + sr.message + ")");
    path = sr.points_m;
    lines.push_back({path, {20, 160, 60}, 2, "smoothed"});
  }
  if (!a.reference.empty()) {
    planning::ReferenceOptions ro;
    ro.max_speed_mps = std::min(a.speed_mps, vc.ackermann.max_speed_mps);
    ro.dt_s = 1.0 / vc.control_rate_hz;
    const vehicle::ReferenceTrajectory ref = planning::MakeReference(path, ro);
    vehicle::WriteReferenceCsv(a.reference, ref);
    fmt::print("reference: {} samples over {:.1f} s (dt {:.4f} s) written to {}\n",
               ref.samples().size(), ref.end_time_s(), ro.dt_s, a.reference);
  }
  if (!a.out_csv.empty()) {
    WritePathCsv(a.out_csv, path);
  }
  if (!a.png.empty()) planning::RenderMapPng(a.png, raw, lines, &grid);
  if (!a.json.empty()) {
    WriteJsonAtomic(a.json, {{"status", planning::ToString(r.status)},
                             {"length_m", m.length_m},
                             {"turning_angle_deg", m.turning_angle_deg},
                             {"inflection_points", m.inflection_points},
                             {"expansions", r.summary.expansions},
                             {"planning_time_ms", r.summary.total_time_s * 1e3}});
  }
  return 0;
}

// ---- strnav bench planning (B1) ------------------------------------------------
struct PlanningBenchArgs {
  std::vector<std::string> maps;
  std::string vehicle, json, png;
  int queries = 20;
  unsigned seed = 42;
  double min_distance_m = 10.0, turning_cost_m = 0.5;
  std::string curvature = "hard";  // the smoother's curvature limit: hard | penalty
  bool suite = false;
  int suite_seeds = 3;
};

// The hybrid planner on a B1 query the smoother could not make drivable (handed over),
// between the route's ends, leaving in the heading of its first segment and arriving in
// any heading. The route's points are the body disc's centre (what the grid plans), the
// hybrid planner's poses the rear axle, half a wheelbase behind it; its collision test
// is the grid planner's own: the disc centre on a free cell of the inflated grid.
struct HybridFallback {
  const vehicle::VehicleConfig& vc;
  std::function<bool(const vehicle::Pose2&)> hits;
  OccupancyGrid space;  // where the rear axle may be
  // A B1 goal is a position: any heading will do there.
  const planning::HybridAStarOptions options = planning::HybridAStarOptions::AnyHeadingPlanner();

  HybridFallback(const OccupancyGrid& raw, const OccupancyGrid& inflated,
                 const vehicle::VehicleConfig& v)
      : vc(v),
        space(planning::ReferencePointSpace(
            raw, planning::CircleFootprint::Disc(v.ackermann, v.half_width_m))) {
    const double ahead = 0.5 * v.ackermann.wheelbase_m;
    hits = [&inflated, ahead](const vehicle::Pose2& q) {
      const auto cell = inflated.WorldToCell(q.x_m + ahead * std::cos(q.yaw_rad),
                                             q.y_m + ahead * std::sin(q.yaw_rad));
      return !cell || inflated.IsBlocked(*cell);
    };
  }

  nlohmann::json Plan(const std::vector<Eigen::Vector2d>& route) const {
    const auto pose = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& d) {
      const double yaw = std::atan2(d.y(), d.x());
      const double back = 0.5 * vc.ackermann.wheelbase_m;
      return vehicle::Pose2{p.x() - back * std::cos(yaw), p.y() - back * std::sin(yaw), yaw};
    };
    const vehicle::Pose2 s = pose(route.front(), route[1] - route.front());
    const vehicle::Pose2 g = pose(route.back(), route.back() - route[route.size() - 2]);
    const auto t0 = std::chrono::steady_clock::now();
    const planning::ObstacleDistance od(space, g.x_m, g.y_m, options.xy_resolution_m);
    const planning::HybridAStarResult r =
        planning::PlanHybridAStar(s, g, vc.ackermann, hits, options, &od);
    const double ms =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
    return {{"status", planning::ToString(r.status)},
            {"time_ms", ms},
            {"length_m", r.length_m},
            {"gear_changes", r.gear_changes},
            {"expansions", r.expansions},
            {"message", r.message}};
  }
};

// B1 on one map: baseline, improved and improved + smoothing on the same queries.
// `quiet` prints one line instead of the table (the suite).
nlohmann::json BenchOneMap(const OccupancyGrid& raw, const std::string& name,
                           const PlanningBenchArgs& a, const std::string& png, bool quiet) {
  const vehicle::VehicleConfig vc = LoadVehicle(a.vehicle);
  const double inflation_m = vc.half_width_m;
  const OccupancyGrid grid = planning::Inflate(raw, inflation_m);
  const HybridFallback hybrid(raw, grid, vc);
  // On a map smaller than the least distance, queries a third of its diagonal apart.
  const double min_distance_m =
      std::min(a.min_distance_m, std::hypot(raw.width(), raw.height()) * raw.resolution_m() / 3);
  std::vector<std::pair<CellIndex, CellIndex>> queries =
      planning::DrawQueries(grid, a.queries, a.seed, min_distance_m);
  GridPlanner planner(grid);
  nlohmann::json out = {{"map", name},
                        {"cells", {raw.width(), raw.height()}},
                        {"resolution_m", raw.resolution_m()},
                        {"queries", a.queries},
                        {"seed", a.seed},
                        {"min_distance_m", min_distance_m},
                        {"inflation_m", inflation_m},
                        {"turning_cost_m", a.turning_cost_m}};
  if (!quiet) {
    fmt::print("\nB1 planning on {} ({} queries, seed {}, >= {} m apart)\n", name, a.queries,
               a.seed, min_distance_m);
    fmt::print("{:<18}{:>10}{:>12}{:>12}{:>12}{:>12}{:>12}{:>10}\n", "planner", "length m",
               "turn deg", "inflect.", "mean ms", "median ms", "expansions", "success");
  }
  // The geometric floor of the turning: the any-angle path's (Lazy Theta*), which
  // follows the route's corners and nothing else.
  {
    std::vector<double> turn;
    for (const auto& [s, t] : queries) {
      const PlanResult r = planning::AnyAnglePath(planner, s, t);
      if (r.status == PlanStatus::kSolved) {
        turn.push_back(planning::ComputePathMetrics(r.points_m).turning_angle_deg);
      }
    }
    out["any_angle_turning_deg"] = Mean(turn);
  }
  std::vector<planning::MapPolyline> drawn;
  const planning::PathSmoother smoother(raw, grid);
  const std::array<unsigned char, 3> colors[] = {{30, 80, 220}, {220, 30, 30}, {20, 160, 60}};
  int color = 0;
  for (const std::string planner_name : {"baseline", "improved", "improved_smoothed"}) {
    const bool smooth = planner_name == "improved_smoothed";
    const PlannerOptions o = Options(smooth ? "improved" : planner_name, a.turning_cost_m);
    std::vector<double> length, turn, inflect, ms, expansions, smooth_ms;
    int success = 0, smoothed = 0;
    double max_kappa = 0.0;
    nlohmann::json per_query = nlohmann::json::array();
    for (size_t q = 0; q < queries.size(); ++q) {
      const PlanResult r = planner.Plan(queries[q].first, queries[q].second, o);
      double total_s = r.summary.total_time_s;
      expansions.push_back(static_cast<double>(r.summary.expansions));
      std::vector<Eigen::Vector2d> points = r.points_m;
      if (smooth && r.status == PlanStatus::kSolved) {
        planning::SmootherOptions so;
        so.hard_curvature = a.curvature == "hard";
        const planning::SmoothResult sr = smoother.Smooth(points, so);
        total_s += sr.time_s;
        smooth_ms.push_back(sr.time_s * 1e3);
        smoothed += sr.smoothed;
        if (sr.smoothed) max_kappa = std::max(max_kappa, sr.max_curvature_inv_m);
        points = sr.points_m;
        if (!sr.collision_free) {
          throw std::runtime_error(fmt::format("{}: query {}: smoothed path collides", name, q));
        }
        double sx = 0, sy = 0, gx = 0, gy = 0;
        grid.CellToWorld(queries[q].first, &sx, &sy);
        grid.CellToWorld(queries[q].second, &gx, &gy);
        per_query.push_back({{"start", {sx, sy}},
                             {"goal", {gx, gy}},
                             {"smoothed", sr.smoothed},
                             {"time_ms", sr.time_s * 1e3},
                             {"max_curvature_inv_m", sr.max_curvature_inv_m},
                             {"min_clearance_m", sr.min_clearance_m},
                             {"message", sr.message}});
        if (!sr.smoothed && r.points_m.size() >= 2) {
          per_query.back()["hybrid"] = hybrid.Plan(r.points_m);
        }
      }
      ms.push_back(total_s * 1e3);
      if (r.status != PlanStatus::kSolved) continue;
      ++success;
      const planning::PathMetrics m = planning::ComputePathMetrics(points);
      length.push_back(m.length_m);
      turn.push_back(m.turning_angle_deg);
      // A smooth curve turns at every sample: its inflection points are where the
      // curvature changes sign.
      inflect.push_back(smooth ? m.curvature_sign_changes : m.inflection_points);
      if (q == 0) drawn.push_back({points, colors[color], 2, planner_name});
    }
    ++color;
    out["planners"][planner_name] = {
        {"path_length_m", Mean(length)},
        {"turning_angle_deg", Mean(turn)},
        {"inflection_points", Mean(inflect)},
        {"planning_time_ms", {{"mean", Mean(ms)}, {"median", Percentile(ms, 0.5)}}},
        {"mean_expansions", Mean(expansions)},
        {"success", success}};
    if (smooth) {
      const planning::SmootherOptions so;
      auto& j = out["planners"][planner_name];
      j["smoothed"] = smoothed;
      j["curvature_limit"] = a.curvature;
      j["max_curvature_inv_m"] = max_kappa;
      j["limit_curvature_inv_m"] = so.max_curvature_inv_m;
      j["smoothing_time_ms"] = {{"mean", Mean(smooth_ms)},
                                {"median", Percentile(smooth_ms, 0.5)},
                                {"p95", Percentile(smooth_ms, 0.95)},
                                {"max", Percentile(smooth_ms, 1.0)}};
      j["per_query"] = per_query;
    } else {
      out["planners"][planner_name]["planning_time_ms"]["all"] = ms;
    }
    if (!quiet) {
      fmt::print("{:<18}{:>10.2f}{:>12.1f}{:>12.2f}{:>12.3f}{:>12.3f}{:>12.0f}{:>7}/{}\n",
                 planner_name, Mean(length), Mean(turn), Mean(inflect), Mean(ms),
                 Percentile(ms, 0.5), Mean(expansions), success, a.queries);
    }
  }
  const auto& sm = out["planners"]["improved_smoothed"];
  if (!quiet) {
    fmt::print(
        "smoothing ({} curvature limit): {}/{} smoothed, max curvature {:.3f} 1/m (limit "
        "{:.3f}), median {:.1f} ms per query\n",
        a.curvature, sm["smoothed"].get<int>(), a.queries, sm["max_curvature_inv_m"].get<double>(),
        sm["limit_curvature_inv_m"].get<double>(), sm["smoothing_time_ms"]["median"].get<double>());
  } else {
    fmt::print(
        "  {:<40} {:>4}x{:<4} smoothed {:>2}/{:<2} max kappa {:.2f}  smooth median {:>7.1f} "
        "max {:>7.1f} ms  improved/baseline {:.2f}\n",
        name, raw.width(), raw.height(), sm["smoothed"].get<int>(), a.queries,
        sm["max_curvature_inv_m"].get<double>(), sm["smoothing_time_ms"]["median"].get<double>(),
        sm["smoothing_time_ms"]["max"].get<double>(),
        out["planners"]["improved"]["planning_time_ms"]["median"].get<double>() /
            out["planners"]["baseline"]["planning_time_ms"]["median"].get<double>());
  }
  if (!png.empty()) {
    planning::RenderMapPng(png, raw, drawn, &grid);
    fmt::print("wrote {} (query 0, all planners)\n", png);
  }
  return out;
}

// The suite's maps: name, kind and grid. MovingAI grids are read with each of their
// cells 1 m wide, at 0.05 and 0.1 m per cell, cropped to 1000 x 1000 cells.
struct SuiteMap {
  std::string name, kind;
  OccupancyGrid grid;
};

std::vector<SuiteMap> SuiteMaps(int seeds) {
  std::vector<SuiteMap> maps;
  maps.push_back({"demo", "shipped", LoadAnyMap(DataFile("maps/demo.yaml"))});
  for (const char* m : {"depot", "warehouse", "turtlebot3_world", "tb3_sandbox", "testmap"}) {
    maps.push_back({m, "shipped", LoadAnyMap(DataFile(std::string("ros_maps/") + m + ".yaml"))});
  }
  for (const char* m :
       {"arena", "den312d", "8room_000", "Berlin_0_256", "Berlin_0_512", "random512-10-0"}) {
    const OccupancyGrid coarse =
        planning::LoadMovingAiMap(DataFile(std::string("movingai/") + m + ".map"));
    for (const double res : {0.05, 0.1}) {
      maps.push_back({fmt::format("{}@{}", m, res), "movingai",
                      planning::ResampleMap(coarse, 1.0, res, 1000, 1000)});
    }
  }
  for (const planning::MapKind k : planning::AllMapKinds()) {
    for (int s = 1; s <= seeds; ++s) {
      planning::GeneratedMapOptions o;
      o.kind = k;
      o.seed = static_cast<unsigned>(s);
      maps.push_back({fmt::format("{}-{}", planning::ToString(k), s), planning::ToString(k),
                      planning::GenerateMap(o)});
    }
  }
  return maps;
}

// The suite's figures per map kind, from the per-map JSON of BenchOneMap.
nlohmann::json SuiteSummary(const nlohmann::json& maps) {
  struct Acc {
    int maps = 0, skipped = 0, queries = 0, smoothed = 0, hybrid = 0;
    std::vector<double> hybrid_ms;
    double max_kappa = 0.0, turn_base = 0, turn_impr = 0, turn_floor = 0, infl_base = 0,
           infl_impr = 0;
    std::vector<double> smooth_ms, base_ms, impr_ms;
    std::map<std::string, int> reasons;
  };
  std::map<std::string, Acc> kinds;
  std::vector<std::string> order;
  for (const auto& m : maps) {
    const std::string kind = m["kind"];
    if (!kinds.count(kind)) order.push_back(kind);
    Acc& k = kinds[kind];
    if (m.contains("skipped")) {
      ++k.skipped;
      continue;
    }
    ++k.maps;
    const auto& p = m["planners"];
    for (const auto& q : p["improved_smoothed"]["per_query"]) {
      ++k.queries;
      k.smooth_ms.push_back(q["time_ms"]);
      if (q["smoothed"].get<bool>()) {
        ++k.smoothed;
        k.max_kappa = std::max(k.max_kappa, q["max_curvature_inv_m"].get<double>());
      } else {  // counted by the message's kind: the text before its details
        const std::string msg = q["message"];
        ++k.reasons[msg.substr(0, msg.find(':'))];
        if (q.contains("hybrid")) {
          k.hybrid += q["hybrid"]["status"] == "found";
          k.hybrid_ms.push_back(q["hybrid"]["time_ms"]);
        }
      }
    }
    for (double v : p["baseline"]["planning_time_ms"]["all"]) k.base_ms.push_back(v);
    for (double v : p["improved"]["planning_time_ms"]["all"]) k.impr_ms.push_back(v);
    k.turn_base += p["baseline"]["turning_angle_deg"].get<double>();
    k.turn_impr += p["improved"]["turning_angle_deg"].get<double>();
    k.turn_floor += m["any_angle_turning_deg"].get<double>();
    k.infl_base += p["baseline"]["inflection_points"].get<double>();
    k.infl_impr += p["improved"]["inflection_points"].get<double>();
  }
  nlohmann::json out = nlohmann::json::array();
  fmt::print("\nsuite by map kind (smoothing: improved A* + the smoother, curvature limit hard)\n");
  fmt::print("{:<10}{:>6}{:>9}{:>11}{:>10}{:>10}{:>10}{:>10}{:>9}{:>11}{:>10}{:>8}{:>8}{:>8}\n",
             "kind", "maps", "queries", "smoothed", "max kap", "med ms", "p95 ms", "max ms",
             "hybrid", "drivable", "impr/base", "turn%", "floor%", "infl%");
  for (const std::string& name : order) {
    const Acc& k = kinds[name];
    const double ratio = Percentile(k.impr_ms, 0.5) / Percentile(k.base_ms, 0.5);
    const double turn = k.turn_base > 0 ? 100.0 * k.turn_impr / k.turn_base : std::nan("");
    const double floor = k.turn_base > 0 ? 100.0 * k.turn_floor / k.turn_base : std::nan("");
    const double infl = k.infl_base > 0 ? 100.0 * k.infl_impr / k.infl_base : std::nan("");
    nlohmann::json reasons = nlohmann::json::object();
    for (const auto& [r, n] : k.reasons) reasons[r] = n;
    out.push_back(
        {{"kind", name},
         {"maps", k.maps},
         {"maps_skipped", k.skipped},
         {"queries", k.queries},
         {"smoothed", k.smoothed},
         {"max_curvature_inv_m", k.max_kappa},
         {"smoothing_time_ms",
          {{"median", Percentile(k.smooth_ms, 0.5)},
           {"p95", Percentile(k.smooth_ms, 0.95)},
           {"max", Percentile(k.smooth_ms, 1.0)}}},
         {"hybrid_found", k.hybrid},
         {"drivable", k.smoothed + k.hybrid},
         {"hybrid_time_ms",
          {{"median", Percentile(k.hybrid_ms, 0.5)}, {"max", Percentile(k.hybrid_ms, 1.0)}}},
         {"improved_over_baseline_median_time", ratio},
         {"turning_angle_percent_of_baseline", turn},
         {"any_angle_turning_percent_of_baseline", floor},
         {"inflection_points_percent_of_baseline", infl},
         {"not_smoothed_reasons", reasons}});
    fmt::print(
        "{:<10}{:>6}{:>9}{:>7}/{:<3}{:>10.2f}{:>10.1f}{:>10.1f}{:>10.1f}{:>5}/{:<3}{:>7}/{:<3}"
        "{:>10.2f}{:>8.1f}{:>8.1f}{:>8.1f}\n",
        name, k.maps, k.queries, k.smoothed, k.queries, k.max_kappa, Percentile(k.smooth_ms, 0.5),
        Percentile(k.smooth_ms, 0.95), Percentile(k.smooth_ms, 1.0), k.hybrid,
        k.queries - k.smoothed, k.smoothed + k.hybrid, k.queries, ratio, turn, floor, infl);
    if (!k.hybrid_ms.empty()) {
      fmt::print(
          "{:<10}  hybrid A* on the {} not smoothed: {} found, median {:.1f} ms, max {:.1f} ms\n",
          "", k.queries - k.smoothed, k.hybrid, Percentile(k.hybrid_ms, 0.5),
          Percentile(k.hybrid_ms, 1.0));
    }
    for (const auto& [r, n] : k.reasons) fmt::print("{:<10}  not smoothed x{}: {}\n", "", n, r);
    if (k.skipped > 0) fmt::print("{:<10}  {} map(s) skipped (see the JSON)\n", "", k.skipped);
  }
  return out;
}

int RunPlanningBench(const PlanningBenchArgs& a) {
  if (a.suite) {
    if (!a.maps.empty()) throw InputError("--suite and --map: choose one");
    nlohmann::json all = {{"suite", nlohmann::json::array()},
                          {"queries", a.queries},
                          {"seed", a.seed},
                          {"suite_seeds", a.suite_seeds}};
    fmt::print("B1 planning suite: {} queries per map, seed {}, >= {} m apart\n", a.queries, a.seed,
               a.min_distance_m);
    for (SuiteMap& m : SuiteMaps(a.suite_seeds)) {
      nlohmann::json j;
      try {
        j = BenchOneMap(m.grid, m.name, a, "", true);
      } catch (const std::runtime_error& e) {  // too little free space for the queries
        j = {{"map", m.name}, {"skipped", e.what()}};
        fmt::print("  {:<40} skipped: {}\n", m.name, e.what());
      }
      j["kind"] = m.kind;
      all["suite"].push_back(j);
    }
    all["kinds"] = SuiteSummary(all["suite"]);
    if (!a.json.empty()) WriteJsonAtomic(a.json, all);
    return 0;
  }
  std::vector<std::string> maps = a.maps;
  if (maps.empty()) maps.push_back(DataFile("maps/demo.yaml"));
  nlohmann::json all;
  for (size_t k = 0; k < maps.size(); ++k) {
    std::string png = a.png;
    if (!png.empty() && maps.size() > 1) {
      png = (fs::path(png).parent_path() /
             (fs::path(png).stem().string() + "_" + fs::path(maps[k]).stem().string() + ".png"))
                .string();
    }
    nlohmann::json j;
    const OccupancyGrid raw = LoadAnyMap(maps[k]);
    try {
      j = BenchOneMap(raw, maps[k], a, png, false);
    } catch (const std::runtime_error& e) {
      throw InputError(maps[k] + ": " + e.what());
    }
    if (maps.size() == 1) {
      all = j;
    } else {
      all["maps"].push_back(j);
    }
  }
  if (!a.json.empty()) WriteJsonAtomic(a.json, all);
  return 0;
}

// ---- strnav bench movingai (B2) -----------------------------------------------
struct MovingAiArgs {
  std::vector<std::string> maps, scens;
  std::string planner = "baseline", compare, json;
  int repeat = 1;
};

// One planner's figures over a scenario file.
struct MovingAiRun {
  PlannerOptions options;
  std::vector<double> us;
  double max_err = 0.0, expansions = 0.0;
  int failed = 0, length_errors = 0;

  nlohmann::json Json(const std::string& name) const {
    return {{"planner", name},
            {"failed", failed},
            {"length_errors", length_errors},
            {"max_abs_length_error", max_err},
            {"mean_query_us", Mean(us)},
            {"median_query_us", Percentile(us, 0.5)},
            {"mean_expansions", expansions / std::max<size_t>(1, us.size())}};
  }
};

constexpr double kLengthTolerance = 1e-4;  // cells, against the file's optimal lengths

// One or two planners (`runs`) on every scenario of one file. Each planner answers the
// file's queries in a row, as a benchmark of one planner does (its caches keep its own
// data from query to query), the planners in turn; with --repeat the rounds alternate
// which planner goes first, and a query's time is its fastest round, which filters out
// the time other processes take and a drift of the machine's speed.
nlohmann::json MovingAiFile(const std::string& map, const std::string& scen_path, int repeat,
                            const std::vector<std::string>& names, std::vector<MovingAiRun>* runs) {
  const OccupancyGrid grid = LoadAnyMap(map);
  std::vector<planning::MovingAiScenario> scen;
  try {
    scen = planning::LoadMovingAiScenarios(scen_path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
  for (const auto& s : scen) {
    if (s.width != grid.width() || s.height != grid.height()) {
      throw InputError(fmt::format("{}: scenario map size {}x{} differs from {} ({}x{})", scen_path,
                                   s.width, s.height, map, grid.width(), grid.height()));
    }
  }
  GridPlanner planner(grid);
  // What Jump Point Search builds (its bit lines) is built once per map, outside the
  // queries.
  double prepare_s = 0.0;
  for (const MovingAiRun& run : *runs) {
    if (run.options.kind == PlannerKind::kJps) prepare_s = planner.PrepareJps();
  }
  for (MovingAiRun& run : *runs)
    run.us.assign(scen.size(), std::numeric_limits<double>::infinity());
  for (int k = 0; k < repeat; ++k) {
    for (size_t n = 0; n < runs->size(); ++n) {
      MovingAiRun& run = (*runs)[(n + k) % runs->size()];
      for (size_t q = 0; q < scen.size(); ++q) {
        const planning::MovingAiScenario& s = scen[q];
        // The query alone (the map and planner are set up above).
        const PlanResult r =
            planner.Plan({s.start_x, s.start_y}, {s.goal_x, s.goal_y}, run.options);
        run.us[q] = std::min(run.us[q], r.summary.total_time_s * 1e6);
        if (k > 0) continue;
        run.expansions += r.summary.expansions;
        if (r.status != PlanStatus::kSolved) {
          ++run.failed;
          continue;
        }
        const double err = std::abs(r.length_m - s.optimal_length);
        run.max_err = std::max(run.max_err, err);
        run.length_errors += err > kLengthTolerance;
      }
    }
  }
  std::vector<double> ratio;  // per query: the compared planner's time over the first's
  if (runs->size() == 2) {
    for (size_t q = 0; q < scen.size(); ++q) {
      ratio.push_back((*runs)[1].us[q] / std::max((*runs)[0].us[q], 1e-3));
    }
  }
  const MovingAiRun& main = runs->front();
  nlohmann::json j = main.Json(names[0]);
  j["map"] = map;
  j["scenarios"] = scen.size();
  j["repeat"] = repeat;
  if (prepare_s > 0.0) j["jps_prepare_ms"] = prepare_s * 1e3;
  std::string line = fmt::format(
      "B2 MovingAI {} ({}): {} scenarios, {} failed, {} length errors, max |length error| "
      "{:.2e}, mean {:.1f} us, median {:.1f} us{}, mean expansions {:.0f}{}\n",
      map, names[0], scen.size(), main.failed, main.length_errors, main.max_err, Mean(main.us),
      Percentile(main.us, 0.5),
      repeat > 1 ? fmt::format(" (fastest of {} runs per query)", repeat) : "",
      j["mean_expansions"].get<double>(),
      prepare_s > 0.0 ? fmt::format("; jps bit lines built in {:.2f} ms", prepare_s * 1e3) : "");
  if (runs->size() == 2) {
    const MovingAiRun& other = (*runs)[1];
    j["compare"] = other.Json(names[1]);
    j["speedup_mean"] = Mean(other.us) / Mean(main.us);
    j["speedup_median"] = Percentile(other.us, 0.5) / Percentile(main.us, 0.5);
    j["speedup_per_query_median"] = Percentile(ratio, 0.5);
    // The same with what jps builds per map spread over the file's queries.
    if (prepare_s > 0.0 && main.options.kind == PlannerKind::kJps) {
      j["speedup_mean_with_prepare"] =
          Mean(other.us) / (Mean(main.us) + prepare_s * 1e6 / std::max<size_t>(1, scen.size()));
    }
    line += fmt::format(
        "  against {}: {} failed, {} length errors, mean {:.1f} us, median {:.1f} us, mean "
        "expansions {:.0f}; {} is {:.2f}x faster by the mean, {:.2f}x by the median, {:.2f}x "
        "per query (median)\n",
        names[1], other.failed, other.length_errors, Mean(other.us), Percentile(other.us, 0.5),
        j["compare"]["mean_expansions"].get<double>(), names[0], j["speedup_mean"].get<double>(),
        j["speedup_median"].get<double>(), j["speedup_per_query_median"].get<double>());
  }
  fmt::print("{}", line);
  return j;
}

int RunMovingAi(const MovingAiArgs& a) {
  if (!a.scens.empty() && a.scens.size() != a.maps.size()) {
    throw InputError(
        fmt::format("--scen given {} times for {} --map: give it once per map or "
                    "not at all (MAP.scen)",
                    a.scens.size(), a.maps.size()));
  }
  if (a.compare == a.planner) throw InputError("--compare: the same planner as --planner");
  std::vector<std::string> names = {a.planner};
  if (!a.compare.empty()) names.push_back(a.compare);
  nlohmann::json all;
  std::vector<std::string> rows;
  bool ok = true;
  for (size_t m = 0; m < a.maps.size(); ++m) {
    std::vector<MovingAiRun> runs;
    for (const std::string& name : names) {
      MovingAiRun run;
      run.options = Options(name, 0.5);  // no corner cutting: the MovingAI convention
      run.options.heuristic = planning::Heuristic::kOctile;
      runs.push_back(run);
    }
    const std::string scen = a.scens.empty() ? a.maps[m] + ".scen" : a.scens[m];
    nlohmann::json j = MovingAiFile(a.maps[m], scen, a.repeat, names, &runs);
    for (const MovingAiRun& run : runs) {
      ok = ok && run.failed == 0 && run.length_errors == 0;
    }
    if (runs.size() == 2) {
      rows.push_back(
          fmt::format("{:<24}{:>7}{:>9}{:>9}{:>11.1f}{:>11.1f}{:>11.1f}{:>11.1f}{:>9.2f}{:>9.2f}",
                      fs::path(a.maps[m]).stem().string(), j["scenarios"].get<size_t>(),
                      j["length_errors"].get<int>(), j["compare"]["length_errors"].get<int>(),
                      j["compare"]["mean_query_us"].get<double>(),
                      j["compare"]["median_query_us"].get<double>(),
                      j["mean_query_us"].get<double>(), j["median_query_us"].get<double>(),
                      j["speedup_mean"].get<double>(), j["speedup_median"].get<double>()));
    }
    if (a.maps.size() == 1) {
      all = j;
    } else {
      all["maps"].push_back(j);
    }
  }
  if (rows.size() > 1) {
    fmt::print("\n{:<24}{:>7}{:>9}{:>9}{:>22}{:>22}{:>18}\n", "", "", "errors", "errors",
               names[1] + " us", names[0] + " us", "speed-up");
    fmt::print("{:<24}{:>7}{:>9}{:>9}{:>11}{:>11}{:>11}{:>11}{:>9}{:>9}\n", "file", "scen.",
               names[0], names[1], "mean", "median", "mean", "median", "mean", "median");
    for (const std::string& r : rows) fmt::print("{}\n", r);
  }
  if (!a.json.empty()) WriteJsonAtomic(a.json, all);
  return ok ? 0 : 1;
}

}  // namespace

int RunDemoPlanning(const std::string& out_dir) {
  PlanningBenchArgs a;
  a.vehicle = DataFile("configs/vehicle.yaml");
  a.json = (fs::path(out_dir) / "planning.json").string();
  a.png = (fs::path(out_dir) / "planning.png").string();
  const int rc = RunPlanningBench(a);
  fmt::print("wrote {}\n", a.json);
  return rc;
}

void AddPlanCommands(CLI::App& app, CLI::App& bench, Action* action) {
  auto plan = std::make_shared<PlanArgs>();
  plan->vehicle = DataFile("configs/vehicle.yaml");
  CLI::App* p = app.add_subcommand("plan",
                                   "Plan a path on a map (A*, baseline or improved, Jump Point "
                                   "Search, or Hybrid A* forward and reverse)");
  p->add_option("--map", plan->map, "map_server YAML or MovingAI .map")->required();
  p->add_option("--start", plan->start,
                "x,y[,yaw]: metres, radians (yaw in [-2 pi, 2 pi], needed by hybrid)")
      ->required();
  p->add_option("--goal", plan->goal, "x,y[,yaw]: as --start")->required();
  p->add_option("--planner", plan->planner, "baseline | improved | jps | hybrid")
      ->capture_default_str();
  p->add_option(
      "--hybrid-config", plan->hybrid_config,
      "hybrid: YAML of maneuver keys (strnav config describe maneuver) over the "
      "planner's preset (Reeds-Shepp heuristic weighted 1.5, a shot every 5th expansion, 5 "
      "steering levels, steering costs)");
  p->add_option("--vehicle", plan->vehicle, "Vehicle YAML (half_width_m inflates obstacles)")
      ->capture_default_str();
  p->add_option("--inflation-m", plan->inflation_m, "Override the inflation radius D_s (m)")
      ->check(Within(0.0, 100.0, "m"));
  p->add_option("--turning-cost-m", plan->turning_cost_m, "Turning cost C of Eq. 5 (m)")
      ->capture_default_str();
  p->add_flag("--smooth", plan->smooth, "Smooth the path with NLopt (curvature, clearance)");
  p->add_option("--reference", plan->reference,
                "Write the SE(2) reference trajectory CSV (t,x,y,yaw,v,omega)");
  p->add_option("--speed", plan->speed_mps, "Cruise speed of the reference (m/s)")
      ->capture_default_str()
      ->check(Within(0.01, 100.0, "m/s"));
  p->add_option("--out", plan->out_csv,
                "Write the path as CSV (x_m,y_m; hybrid: x_m,y_m,yaw_rad,reverse)");
  p->add_option("--png", plan->png, "Write a PNG of the map with the path");
  p->add_option("--json", plan->json, "Write the path metrics as JSON");
  p->callback([plan, action] { *action = [plan] { return RunPlan(*plan); }; });

  auto demo_map = std::make_shared<std::pair<std::string, planning::DemoMapOptions>>();
  demo_map->first = DataFile("maps/demo.yaml");
  CLI::App* map = app.add_subcommand("map", "Map tools");
  map->require_subcommand(1);
  CLI::App* md = map->add_subcommand("demo", "Regenerate the demo map (YAML + PNG)");
  md->add_option("--out", demo_map->first, "Output YAML")->capture_default_str();
  md->add_option("--seed", demo_map->second.seed, "Seed of the tree positions")
      ->capture_default_str();
  md->callback([demo_map, action] {
    *action = [demo_map] {
      planning::SaveRosMap(demo_map->first, planning::MakeDemoMap(demo_map->second), "png");
      fmt::print("wrote {} (+ .png)\n", demo_map->first);
      return 0;
    };
  });

  struct GenerateArgs {
    planning::GeneratedMapOptions map;
    std::string kind = "office", out, format = "pgm";
  };
  auto gen = std::make_shared<GenerateArgs>();
  CLI::App* mg = map->add_subcommand(
      "generate",
      "A generated map (planning/map_generator.h): an office floor plan, a maze of narrow "
      "passages, a parking lot or an open field with scattered obstacles, drawn from a seed; "
      "written as map_server YAML + image");
  mg->add_option("--kind", gen->kind, "office | maze | parking | open")
      ->capture_default_str()
      ->check(CLI::IsMember({"office", "maze", "parking", "open"}));
  mg->add_option("--seed", gen->map.seed, "Seed of the layout")->capture_default_str();
  mg->add_option("--resolution", gen->map.resolution_m, "Metres per cell")
      ->capture_default_str()
      ->check(Within(0.01, 1.0, "m"));
  mg->add_option("--width", gen->map.width_m,
                 "Width (m); default: office, parking, open 40, maze 15")
      ->check(Within(10.0, 500.0, "m"));
  mg->add_option("--height", gen->map.height_m,
                 "Height (m); default: office, parking 30, open 40, maze 15")
      ->check(Within(10.0, 500.0, "m"));
  mg->add_option("--format", gen->format, "Image format: pgm | png")
      ->capture_default_str()
      ->check(CLI::IsMember({"pgm", "png"}));
  mg->add_option("--out", gen->out, "Output YAML (the image is written next to it)")->required();
  mg->callback([gen, action] {
    *action = [gen] {
      gen->map.kind = *planning::ParseMapKind(gen->kind);
      OccupancyGrid g;
      try {
        g = planning::GenerateMap(gen->map);
      } catch (const std::invalid_argument& e) {  // a size beyond the cell limit
        throw InputError(e.what());
      }
      planning::SaveRosMap(gen->out, g, gen->format);
      fmt::print("wrote {} (+ .{}): {} map, seed {}, {} x {} cells of {} m\n", gen->out,
                 gen->format, gen->kind, gen->map.seed, g.width(), g.height(), g.resolution_m());
      return 0;
    };
  });

  auto pb = std::make_shared<PlanningBenchArgs>();
  pb->vehicle = DataFile("configs/vehicle.yaml");
  CLI::App* b1 = bench.add_subcommand("planning", "B1: baseline vs improved A* on maps");
  b1->add_option("--map", pb->maps, "map_server YAML (repeatable; default: the demo map)");
  b1->add_option("--queries", pb->queries, "Start-goal queries per map")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  b1->add_option("--seed", pb->seed, "Seed of the queries")->capture_default_str();
  b1->add_option("--min-distance-m", pb->min_distance_m, "Least start-goal distance")
      ->capture_default_str();
  b1->add_option("--vehicle", pb->vehicle, "Vehicle YAML (inflation)")->capture_default_str();
  b1->add_option("--turning-cost-m", pb->turning_cost_m, "Turning cost C (m)")
      ->capture_default_str();
  b1->add_option("--smoother-curvature", pb->curvature,
                 "The smoother's curvature limit: hard (a constraint) or penalty")
      ->capture_default_str()
      ->check(CLI::IsMember({"hard", "penalty"}));
  b1->add_flag("--suite", pb->suite,
               "Run the map suite instead of --map: the shipped maps, the MovingAI maps (cells "
               "of 1 m, as grids of 0.05 and 0.1 m, cropped to 1000 x 1000) and generated "
               "office, maze, parking and open maps (seeds 1..--suite-seeds); figures per map "
               "kind");
  b1->add_option("--suite-seeds", pb->suite_seeds, "Generated maps per kind in the suite")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  b1->add_option("--json", pb->json, "Write the figures as JSON");
  b1->add_option("--png", pb->png, "PNG of both planners' paths for query 0");
  b1->callback([pb, action] { *action = [pb] { return RunPlanningBench(*pb); }; });

  auto ma = std::make_shared<MovingAiArgs>();
  CLI::App* b2 = bench.add_subcommand("movingai",
                                      "B2: baseline A* or Jump Point Search on MovingAI scenarios");
  b2->add_option("--map", ma->maps, "MovingAI .map (repeatable)")->required();
  b2->add_option("--scen", ma->scens,
                 "MovingAI .map.scen, once per --map (default: the map's path + .scen)");
  b2->add_option("--planner", ma->planner, "baseline | jps")
      ->capture_default_str()
      ->check(CLI::IsMember({"baseline", "jps"}));
  b2->add_option("--compare", ma->compare,
                 "Also run this planner on the same queries (the two take turns over the "
                 "file) and report the speed-up of --planner over it (baseline | jps)")
      ->check(CLI::IsMember({"baseline", "jps"}));
  b2->add_option("--repeat", ma->repeat,
                 "Run the file's queries N times over and time each query's fastest run "
                 "(filters machine load)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  b2->add_option("--json", ma->json, "Write the figures as JSON");
  b2->callback([ma, action] { *action = [ma] { return RunMovingAi(*ma); }; });
}

planning::OccupancyGrid LoadMapFile(const std::string& path) { return LoadAnyMap(path); }
vehicle::VehicleConfig LoadVehicleFile(const std::string& path) { return LoadVehicle(path); }

std::vector<double> ParsePose(const std::string& text, const char* what) {
  std::vector<double> v;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x)) {
      throw InputError(fmt::format("--{} '{}': expected x,y[,yaw] in metres", what, text));
    }
    v.push_back(x);
  }
  if (v.size() != 2 && v.size() != 3) {
    throw InputError(fmt::format("--{} '{}': expected x,y[,yaw] in metres", what, text));
  }
  return v;
}

}  // namespace strnav::app
