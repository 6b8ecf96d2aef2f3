// `strnav localize`: the navigator's dual-layer localizer offline on a recorded bag and a
// map (strnav/estimation/localizer_bag.h), with the navigator's localizer options.
#include "localize_command.h"

#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "output.h"
#include "strnav/estimation/kitti_io.h"
#include "strnav/estimation/localizer_bag.h"
#include "strnav/estimation/metrics.h"
#include "strnav/navigation/navigator.h"
#include "strnav/planning/map_render.h"

namespace strnav::app {
namespace {

namespace est = strnav::estimation;
namespace fs = std::filesystem;

struct LocalizeArgs {
  std::string bag, map, out, config, start, gt;
  est::LocalizerBagOptions o;
};

nlohmann::json Stats(const est::ErrorStats& s) {
  return {
      {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"max", s.max}, {"count", s.count}};
}

int RunLocalize(LocalizeArgs a) {
  const planning::OccupancyGrid map = LoadMapFile(a.map);
  a.o.localizer = navigation::NavigatorConfig::DefaultLocalizerOptions();
  if (!a.config.empty()) {
    a.o.localizer =
        AsInputError([&] { return est::LocalizerOptionsSchema().Load(a.config, a.o.localizer); });
  }
  if (!a.start.empty()) {
    const std::vector<double> p = ParsePose(a.start, "start");
    a.o.start = opt::SE2(p[0], p[1], p.size() > 2 ? p[2] : 0.0);
  }
  std::vector<est::StampedPose> reference;
  if (!a.gt.empty()) reference = AsInputError([&] { return est::ReadTum(a.gt); });
  const est::LocalizerBagRun run =
      AsInputError([&] { return est::RunLocalizerOnBag(a.bag, map, a.o); });
  if (a.gt.empty()) reference = run.truth;

  MakeOutputDir(a.out);
  const fs::path dir(a.out);
  est::WriteTum((dir / "trajectory.tum").string(), run.trajectory);
  std::ostringstream csv;
  csv << "t,matched,usable,inlier_fraction,correction_m,status,lost\n";
  int usable = 0, lost_scans = 0;
  for (const est::LocalizerHealth& h : run.health) {
    csv << fmt::format("{:.6f},{},{},{:.4f},{:.4f},{},{}\n", h.t_s, h.matched ? 1 : 0,
                       h.usable ? 1 : 0, h.inlier_fraction, h.correction_m, h.status,
                       h.lost ? 1 : 0);
    usable += h.usable ? 1 : 0;
    lost_scans += h.lost ? 1 : 0;
  }
  WriteFileAtomic((dir / "health.csv").string(), csv.str());
  planning::MapPolyline path;
  for (const est::StampedPose& p : run.trajectory) path.points_m.emplace_back(p.position.head<2>());
  path.label = "localizer";
  std::vector<planning::MapPolyline> lines;
  if (!reference.empty()) {
    planning::MapPolyline truth;
    for (const est::StampedPose& p : reference) truth.points_m.emplace_back(p.position.head<2>());
    truth.rgb = {30, 120, 220};
    truth.label = a.gt.empty() ? "ground truth (bag)" : "reference";
    lines.push_back(truth);
  }
  lines.push_back(path);
  planning::RenderMapPng((dir / "localize.png").string(), map, lines);

  nlohmann::json j = {{"bag", a.bag},
                      {"map", a.map},
                      {"scans", run.scans},
                      {"odometry", run.odometry},
                      {"imu", run.imu},
                      {"map_matches", run.matches},
                      {"map_rejected", run.rejected},
                      {"gated", run.gated},
                      {"usable_scans", usable},
                      {"lost_scans", lost_scans},
                      {"duration_s", run.duration_s},
                      {"messages_left_out", run.skipped},
                      {"first_left_out", run.first_skipped},
                      {"start", {run.start.x(), run.start.y(), run.start.angle()}}};
  fmt::print(
      "localize on {}: {} scans over {:.1f} s, {} map matches used, {} rejected, {} "
      "scans lost\n",
      a.bag, run.scans, run.duration_s, run.matches, run.rejected, lost_scans);
  if (run.skipped > 0) {
    fmt::print(stderr, "warning: {} messages left out (the first: {})\n", run.skipped,
               run.first_skipped);
  }
  if (!reference.empty()) {
    std::vector<Eigen::Isometry3d> ref, est;
    for (const auto& [i, k] : est::AssociateByTime(reference, run.trajectory, 0.02)) {
      ref.push_back(est::ToIsometry(reference[static_cast<size_t>(i)]));
      est.push_back(est::ToIsometry(run.trajectory[static_cast<size_t>(k)]));
    }
    if (ref.size() < 2) {
      throw InputError(fmt::format("{}: fewer than 2 poses within 0.02 s of the reference",
                                   a.gt.empty() ? a.bag : a.gt));
    }
    // Unaligned: the localizer estimates the pose in the map's frame, as the truth is.
    const est::AteResult ate = est::ComputeAte(ref, est, est::Alignment::kNone);
    est::RpeOptions rpe;
    rpe.delta_m = 1.0;
    const est::RpeResult r = est::ComputeRpe(ref, est, rpe);
    fmt::print(
        "ATE (unaligned) RMSE {:.4f} m, max {:.4f} m over {} poses; RPE per 1 m: {:.4f} m, "
        "{:.3f} deg\n",
        ate.translation_m.rmse, ate.translation_m.max, ref.size(), r.translation_m.rmse,
        r.rotation_deg.rmse);
    j["ate_m"] = Stats(ate.translation_m);
    j["rpe_1m"] = {{"translation_m", Stats(r.translation_m)},
                   {"rotation_deg", Stats(r.rotation_deg)}};
  } else {
    j["ate_m"] = nullptr;
  }
  WriteJsonAtomic((dir / "summary.json").string(), j);
  fmt::print("wrote {}/trajectory.tum, health.csv, localize.png, summary.json\n", a.out);
  return 0;
}

}  // namespace

void AddLocalizeCommand(CLI::App& app, Action* action) {
  auto a = std::make_shared<LocalizeArgs>();
  CLI::App* c = app.add_subcommand(
      "localize",
      "The dual-layer localizer (EKF + scan-to-map) offline on a bag with a 2D scan, "
      "odometry and IMU, in a map: trajectory (TUM), health over time, a PNG; ATE and RPE "
      "against the bag's ground truth or --gt");
  c->add_option("--bag", a->bag, "ROS1 bag")->required();
  c->add_option("--map", a->map, "map_server YAML (or MovingAI .map) of the scans' world")
      ->required();
  c->add_option("--out", a->out, "Output folder")->required();
  c->add_option("--scan-topic", a->o.scan_topic, "sensor_msgs/LaserScan")->capture_default_str();
  c->add_option("--odom-topic", a->o.odom_topic, "nav_msgs/Odometry (its twist)")
      ->capture_default_str();
  c->add_option("--imu-topic", a->o.imu_topic, "sensor_msgs/Imu (skipped when absent)")
      ->capture_default_str();
  c->add_option("--truth-topic", a->o.truth_topic,
                "nav_msgs/Odometry ground truth in the map frame (used when present)")
      ->capture_default_str();
  c->add_option("--base-frame", a->o.base_frame, "The robot's frame of the sensor mounts (TF)")
      ->capture_default_str();
  c->add_option("--start", a->start,
                "x,y[,yaw] in the map: the start pose (default: the first ground truth, else "
                "the origin)");
  c->add_option("--config", a->config,
                "localizer YAML (`strnav config describe localizer`), over the navigator's "
                "defaults");
  c->add_option("--gt", a->gt, "Reference trajectory (TUM) for ATE/RPE instead of the bag's");
  c->callback([a, action] { *action = [a] { return RunLocalize(*a); }; });
}

}  // namespace strnav::app
