#include "eval_commands.h"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>

#include <fmt/format.h>

#include "output.h"
#include "strnav/estimation/bag_reader.h"
#include "strnav/estimation/carmen.h"
#include "strnav/estimation/ekf.h"
#include "strnav/estimation/ekf_bag.h"
#include "strnav/estimation/kitti_io.h"
#include "strnav/estimation/lio_bag.h"
#include "strnav/estimation/metrics.h"
#include "strnav/estimation/point_cloud_io.h"
#include "strnav/estimation/scan_matching.h"
#include "strnav/estimation/scan_to_map_slam.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/map_io.h"
#include "strnav/planning/map_render.h"

namespace strnav::app {
namespace {

namespace est = strnav::estimation;
namespace fs = std::filesystem;
using Poses = std::vector<Eigen::Isometry3d>;

nlohmann::json StatsJson(const est::ErrorStats& s) {
  return {{"mean", s.mean},
          {"std", s.std},
          {"rmse", s.rmse},
          {"median", s.median},
          {"max", s.max},
          {"count", s.count},
          {"squared_mean", s.squared_mean}};
}

void PrintRow(const char* name, const char* unit, const est::ErrorStats& s) {
  fmt::print("  {:<22} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f} {:>10.4f}  {}\n", name, s.rmse,
             s.mean, s.median, s.std, s.max, unit);
}

struct TrajArgs {
  std::string ref, est, format = "tum", align = "se3", json;
  double max_dt_s = 0.02;
  int rpe_frames = 1;
  double rpe_m = 0.0;
};

int RunTraj(const TrajArgs& a) {
  const est::Alignment alignment = AsInputError([&] { return est::ParseAlignment(a.align); });
  Poses ref, estimate;
  if (a.format == "kitti") {
    ref = AsInputError([&] { return est::ReadKittiPoses(a.ref); });
    estimate = AsInputError([&] { return est::ReadKittiPoses(a.est); });
    if (ref.size() != estimate.size()) {
      throw InputError(fmt::format("{} has {} poses but {} has {} (KITTI poses pair by index)",
                                   a.ref, ref.size(), a.est, estimate.size()));
    }
  } else if (a.format == "tum" || a.format == "euroc") {
    // euroc: EuRoC ground-truth CSVs (the estimate too when it is a .csv, else TUM).
    auto read = [&a](const std::string& path) {
      const bool csv = a.format == "euroc" && fs::path(path).extension() == ".csv";
      return AsInputError([&] { return csv ? est::ReadEurocCsv(path) : est::ReadTum(path); });
    };
    const auto r = read(a.ref);
    const auto e = read(a.est);
    for (const auto& [i, j] : est::AssociateByTime(r, e, a.max_dt_s)) {
      ref.push_back(est::ToIsometry(r[static_cast<size_t>(i)]));
      estimate.push_back(est::ToIsometry(e[static_cast<size_t>(j)]));
    }
    fmt::print("associated {} of {} estimated poses with the {} reference poses (max dt {} s)\n",
               ref.size(), e.size(), r.size(), a.max_dt_s);
  } else if (a.format == "bag") {
    // BAG:TOPIC, poses (PoseStamped, PoseWithCovarianceStamped, Odometry) by header time.
    auto read = [](const std::string& spec, const char* option) {
      const size_t colon = spec.rfind(":/");
      if (colon == std::string::npos)
        throw InputError(fmt::format(
            "{} '{}': with --format bag, BAG:TOPIC (run.bag:/ground_truth)", option, spec));
      const std::string bag = spec.substr(0, colon), topic = spec.substr(colon + 1);
      std::vector<est::StampedPose> out;
      for (const msg::Pose& p :
           AsInputError([&] { return est::BagReader(bag).ReadPoses(topic); })) {
        est::StampedPose s;
        s.t_s = p.header.stamp_s;
        s.position = p.T_frame_body.translation();
        s.orientation = Eigen::Quaterniond(p.T_frame_body.linear());
        if (const std::string why = est::PoseProblem(s); !why.empty()) {
          throw InputError(fmt::format("{} '{}': message {}: {}", option, spec, out.size(), why));
        }
        out.push_back(s);
      }
      if (out.empty()) throw InputError(fmt::format("{} '{}': no pose on the topic", option, spec));
      return out;
    };
    const auto r = read(a.ref, "--ref");
    const auto e = read(a.est, "--est");
    for (const auto& [i, j] : est::AssociateByTime(r, e, a.max_dt_s)) {
      ref.push_back(est::ToIsometry(r[static_cast<size_t>(i)]));
      estimate.push_back(est::ToIsometry(e[static_cast<size_t>(j)]));
    }
    fmt::print("associated {} of {} estimated poses with the {} reference poses (max dt {} s)\n",
               ref.size(), e.size(), r.size(), a.max_dt_s);
  } else {
    throw InputError("--format: '" + a.format + "' is not one of tum, kitti, euroc, bag");
  }
  const est::AteResult ate =
      AsInputError([&] { return est::ComputeAte(ref, estimate, alignment); });
  est::RpeOptions rpe_options;
  rpe_options.delta_frames = a.rpe_frames;
  rpe_options.delta_m = a.rpe_m;
  const est::RpeResult rpe =
      AsInputError([&] { return est::ComputeRpe(ref, estimate, rpe_options); });
  const est::KittiSegmentErrors kitti = est::ComputeKittiSegmentErrors(ref, estimate);

  const std::string rpe_delta =
      a.rpe_m > 0 ? fmt::format("{} m", a.rpe_m) : fmt::format("{} frames", a.rpe_frames);
  fmt::print("{} poses, ATE alignment {} (scale {:.6f}), RPE over {}\n", ref.size(),
             est::AlignmentName(alignment), ate.T_ref_est.scale, rpe_delta);
  fmt::print("  {:<22} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "metric", "rmse", "mean", "median",
             "std", "max");
  PrintRow("ATE translation", "m", ate.translation_m);
  const bool has_rpe = rpe.translation_m.count > 0;
  if (has_rpe) {
    PrintRow("RPE translation", "m", rpe.translation_m);
    PrintRow("RPE rotation", "deg", rpe.rotation_deg);
  } else {
    fmt::print("  RPE: no pair of poses {} apart (nothing to measure)\n", rpe_delta);
  }
  if (kitti.segments > 0) {
    fmt::print("KITTI segment errors ({} segments): {:.4f} %, {:.6f} deg/m\n", kitti.segments,
               kitti.translation_percent, kitti.rotation_deg_per_m);
    for (const auto& p : kitti.per_length) {
      fmt::print("  {:>5.0f} m {:>6} segments {:>9.4f} % {:>10.6f} deg/m\n", p.length_m, p.segments,
                 p.translation_percent, p.rotation_deg_per_m);
    }
  } else {
    fmt::print("KITTI segment errors: none (the reference is shorter than 100 m)\n");
  }
  if (!a.json.empty()) {
    nlohmann::json j;
    j["poses"] = ref.size();
    j["ate"] = {{"alignment", est::AlignmentName(alignment)},
                {"scale", ate.T_ref_est.scale},
                {"translation_m", StatsJson(ate.translation_m)}};
    j["rpe"] = {{"delta_frames", a.rpe_m > 0 ? 0 : a.rpe_frames},
                {"delta_m", a.rpe_m},
                {"translation_m", has_rpe ? StatsJson(rpe.translation_m) : nlohmann::json()},
                {"rotation_deg", has_rpe ? StatsJson(rpe.rotation_deg) : nlohmann::json()}};
    nlohmann::json per = nlohmann::json::array();
    for (const auto& p : kitti.per_length) {
      per.push_back({{"length_m", p.length_m},
                     {"segments", p.segments},
                     {"translation_percent", p.translation_percent},
                     {"rotation_deg_per_m", p.rotation_deg_per_m}});
    }
    j["kitti"] = {{"segments", kitti.segments},
                  {"translation_percent", kitti.translation_percent},
                  {"rotation_deg_per_m", kitti.rotation_deg_per_m},
                  {"per_length", per}};
    WriteJsonAtomic(a.json, j);
    fmt::print("wrote {}\n", a.json);
  }
  return 0;
}

struct Slam2dArgs {
  std::string log, relations, estimator = "odometry", json, out;
};

void PrintSlam2d(const std::string& log_path, const std::string& relations_path,
                 const Slam2dRun& run, size_t scans) {
  const est::RelationsResult& r = run.relations;
  fmt::print("slam2d {} with {}: {} scans, {} relations ({})\n",
             std::filesystem::path(log_path).filename().string(), run.estimator, scans, r.relations,
             relations_path);
  fmt::print("  {:<22} {:>10} {:>10} {:>10} {:>12}\n", "error", "mean", "std", "max",
             "mean square");
  fmt::print("  {:<22} {:>10.3f} {:>10.3f} {:>10.3f} {:>12.3f}\n", "translation [m]",
             r.translation_m.mean, r.translation_m.std, r.translation_m.max,
             r.translation_m.squared_mean);
  fmt::print("  {:<22} {:>10.3f} {:>10.3f} {:>10.3f} {:>12.3f}\n", "rotation [deg]",
             r.rotation_deg.mean, r.rotation_deg.std, r.rotation_deg.max,
             r.rotation_deg.squared_mean);
  fmt::print("  {:.0f} scans/s\n", run.scans_per_s);
  if (run.estimator == "scan_to_scan") {
    fmt::print("  {} increments matched, {} from odometry (rejected), mean residual {:.4f} m\n",
               run.extra["matched"].get<int>(), run.extra["rejected"].get<int>(),
               run.extra["mean_residual_m"].get<double>());
  } else if (run.estimator == "scan_to_map" || run.estimator == "ekf") {
    fmt::print(
        "  {} matches accepted, {} degenerate (used), {} rejected (odometry kept: {} low score, "
        "{} diverged), {} scans mapped, mean inlier fraction {:.3f}\n",
        run.extra["accepted"].get<int>(), run.extra["degenerate"].get<int>(),
        run.extra["rejected"].get<int>(), run.extra["low_score"].get<int>(),
        run.extra["diverged"].get<int>(), run.extra["inserted"].get<int>(),
        run.extra["mean_inlier_fraction"].get<double>());
  }
}

void WriteSlam2dOutputs(const std::string& dir, const Slam2dRun& run) {
  MakeOutputDir(dir);
  const std::string tum = (std::filesystem::path(dir) / "trajectory.tum").string();
  est::WriteTum(tum, run.trajectory);
  fmt::print("wrote {}\n", tum);
  if (run.map) {
    const std::string yaml = (std::filesystem::path(dir) / "map.yaml").string();
    const std::string png = (std::filesystem::path(dir) / "map.png").string();
    planning::SaveRosMap(yaml, *run.map, "pgm");
    planning::MapPolyline line;
    for (const est::StampedPose& p : run.trajectory)
      line.points_m.emplace_back(p.position.x(), p.position.y());
    line.rgb = {220, 30, 30};
    line.thickness_px = 1;
    line.label = run.estimator;
    planning::RenderMapPng(png, *run.map, {line});
    fmt::print("wrote {} (+ map.pgm), {}\n", yaml, png);
  }
}

int RunSlam2d(const Slam2dArgs& a) {
  CheckSlam2dEstimator(a.estimator);
  const est::CarmenLog log = AsInputError([&] { return est::ReadCarmenLog(a.log); });
  const auto relations = AsInputError([&] { return est::ReadRelations(a.relations); });
  // A progress bar on stderr (the table and JSON go to stdout).
  const auto bar = [](size_t done, size_t all) {
    const int width = 30, filled = static_cast<int>(width * done / std::max<size_t>(all, 1));
    fmt::print(stderr, "\r  [{}{}] {}/{} scans{}", std::string(filled, '#'),
               std::string(width - filled, ' '), done, all, done == all ? "\n" : "");
    std::fflush(stderr);
  };
  const Slam2dRun run =
      EvaluateSlam2d(log, relations, a.estimator, std::function<void(size_t, size_t)>(bar));
  PrintSlam2d(a.log, a.relations, run, log.scans.size());
  if (!a.out.empty()) WriteSlam2dOutputs(a.out, run);
  if (!a.json.empty()) {
    nlohmann::json j = Slam2dRecord(run);
    j["log"] = std::filesystem::path(a.log).filename().string();
    j["estimator"] = a.estimator;
    j["scans"] = log.scans.size();
    j["translation_m"]["squared_mean"] = run.relations.translation_m.squared_mean;
    j["rotation_deg"]["squared_mean"] = run.relations.rotation_deg.squared_mean;
    for (const auto& [k, v] : run.extra.items()) j[k] = v;
    WriteJsonAtomic(a.json, j);
    fmt::print("wrote {}\n", a.json);
  }
  return 0;
}

struct EkfArgs {
  std::string bag, config, json, out;
};

int RunEkf(const EkfArgs& a) {
  const EkfBagRun run = EvaluateEkfBag(a.bag, a.config);
  const est::EkfRunResult& r = run.result;
  const Eigen::Vector3d p = r.final_state.head<3>();
  fmt::print("ekf on {}: {} measurements ({} gated out), {:.1f} s of data in {:.3f} s ({:.0f}x)\n",
             a.bag, r.measurements, r.rejected, r.duration_s, run.wall_s, run.realtime_factor);
  fmt::print("  final position [{:.4f}, {:.4f}, {:.4f}] m, yaw {:.4f} rad\n", p.x(), p.y(), p.z(),
             r.final_state(est::kYaw));
  if (r.skipped > 0) {
    fmt::print(stderr,
               "warning: {} messages left out (a stamp more than {} s from the bag's record "
               "time, or a non-finite or absurd value; the first: {})\n",
               r.skipped, est::kMaxStampSkew_s, r.first_skipped);
  }
  if (!a.out.empty()) {
    const std::string tum = (std::filesystem::path(a.out) / "trajectory.tum").string();
    std::vector<est::StampedPose> poses;
    for (size_t k = 0; k < r.poses.size(); ++k)
      poses.push_back(est::FromIsometry(r.t_s[k], r.poses[k]));
    est::WriteTum(tum, poses);
    fmt::print("wrote {}\n", tum);
  }
  if (!a.json.empty()) {
    WriteJsonAtomic(a.json, {{"final_position", {p.x(), p.y(), p.z()}},
                             {"measurements", r.measurements},
                             {"rejected", r.rejected},
                             {"duration_s", r.duration_s},
                             {"realtime_factor", run.realtime_factor}});
    fmt::print("wrote {}\n", a.json);
  }
  return 0;
}

struct LioArgs {
  std::string bag, config, gt, out, imu_topic = "/imu/data", cloud_topic = "/points";
  bool lidar_only = false;
  double wheel_sigma = 0.0;
};

int RunLioCommand(const LioArgs& a) {
  const LioBagRun run = EvaluateLioBag(a.bag, a.config, a.gt, a.lidar_only, a.wheel_sigma,
                                       a.imu_topic, a.cloud_topic);
  const est::LioResult& r = run.result;
  fmt::print(
      "lio{} on {}: {} scans ({} with too few planes), {:.1f} s of data in {:.3f} s "
      "({:.1f}x realtime; CPU {:.3f} s, {:.1f}x)\n",
      a.lidar_only ? " (lidar only)" : "", a.bag, r.scans, r.degenerate_scans, r.duration_s,
      run.wall_s, run.realtime_factor, run.cpu_s, run.cpu_realtime_factor);
  fmt::print(
      "  {} scans with a pose direction the LiDAR does not observe (kept at the prediction; "
      "{} directions in all)\n",
      r.remapped_scans, r.remapped_directions);
  fmt::print("  {:.0f} plane correspondences and {:.2f} re-associations per scan, {} map points\n",
             r.mean_correspondences, r.mean_iterations, r.map.size());
  if (run.metrics) {
    fmt::print("  ATE RMSE {:.4f} m, drift {:.3f} % of {:.1f} m\n", run.metrics->ate_rmse_m,
               run.metrics->drift_percent, run.metrics->distance_m);
  } else {
    fmt::print("  no reference (no --gt, no /ground_truth in the bag): no ATE or drift\n");
  }
  if (!a.out.empty()) {
    const fs::path dir(a.out);
    MakeOutputDir(dir.string());
    est::WriteTum((dir / "trajectory.tum").string(), r.trajectory);
    est::PointCloud3 map;
    map.points = r.map;
    est::WritePcd((dir / "map.pcd").string(), map);
    nlohmann::json j = LioRecord(run);
    j["scans"] = r.scans;
    j["degenerate_scans"] = r.degenerate_scans;
    j["remapped_directions"] = r.remapped_directions;
    j["duration_s"] = r.duration_s;
    j["wall_s"] = run.wall_s;
    j["lidar_only"] = a.lidar_only;
    j["map_points"] = r.map.size();
    if (run.metrics) j["distance_m"] = run.metrics->distance_m;
    WriteJsonAtomic((dir / "summary.json").string(), j);
    fmt::print("wrote {}/trajectory.tum, map.pcd, summary.json\n", a.out);
  }
  return 0;
}

}  // namespace

LioBagRun EvaluateLioBag(const std::string& bag, const std::string& config_path,
                         const std::string& gt_path, bool lidar_only, double wheel_speed_sigma_mps,
                         const std::string& imu_topic, const std::string& cloud_topic) {
  est::LioOptions options;
  if (!config_path.empty())
    options = AsInputError([&] { return est::LoadLioOptions(config_path); });
  if (lidar_only) options.lidar_only = true;
  if (wheel_speed_sigma_mps > 0.0) options.wheel_speed_sigma_mps = wheel_speed_sigma_mps;
  const est::LioSequence seq = AsInputError(
      [&] { return est::ReadLioBag(bag, !options.lidar_only, imu_topic, cloud_topic); });
  std::vector<est::StampedPose> reference = seq.ground_truth;
  if (!gt_path.empty()) reference = AsInputError([&] { return est::ReadTum(gt_path); });
  LioBagRun run;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  run.result = AsInputError([&] { return est::RunLio(seq, options); });
  run.cpu_s = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.realtime_factor = run.result.duration_s / std::max(run.wall_s, 1e-9);
  run.cpu_realtime_factor = run.result.duration_s / std::max(run.cpu_s, 1e-9);
  if (!reference.empty()) {
    run.metrics = AsInputError([&] { return est::EvaluateLio(run.result.trajectory, reference); });
  }
  return run;
}

nlohmann::json LioRecord(const LioBagRun& run) {
  nlohmann::json j;
  j["ate_rmse_m"] = run.metrics ? nlohmann::json(run.metrics->ate_rmse_m) : nlohmann::json();
  j["drift_percent"] = run.metrics ? nlohmann::json(run.metrics->drift_percent) : nlohmann::json();
  j["realtime_factor"] = run.realtime_factor;
  j["cpu_realtime_factor"] = run.cpu_realtime_factor;
  j["remapped_scans"] = run.result.remapped_scans;
  return j;
}

const std::vector<std::string>& Slam2dEstimators() {
  static const std::vector<std::string> names = {"odometry", "scan_to_scan", "scan_to_map", "ekf"};
  return names;
}

void CheckSlam2dEstimator(const std::string& estimator) {
  const auto& names = Slam2dEstimators();
  if (std::find(names.begin(), names.end(), estimator) == names.end()) {
    throw InputError(fmt::format("--estimator: '{}' is not available (available: {})", estimator,
                                 fmt::join(names, ", ")));
  }
}

Slam2dRun EvaluateSlam2d(const est::CarmenLog& log, const std::vector<est::Relation>& relations,
                         const std::string& estimator,
                         const std::function<void(size_t, size_t)>& progress) {
  CheckSlam2dEstimator(estimator);
  Slam2dRun run;
  run.estimator = estimator;
  const auto start = std::chrono::steady_clock::now();
  if (estimator == "scan_to_scan") {
    est::ScanOdometryOptions so;
    if (progress) so.progress = &progress;
    const est::ScanOdometryResult r = est::RunScanOdometry(log, so);
    run.trajectory = r.trajectory;
    run.extra = {
        {"matched", r.matched}, {"rejected", r.rejected}, {"mean_residual_m", r.mean_residual_m}};
  } else if (estimator == "scan_to_map" || estimator == "ekf") {
    est::EkfSlamOptions eo;
    if (progress) eo.slam.progress = &progress;
    est::ScanToMapSlamResult r = estimator == "ekf" ? est::RunEkfScanToMapSlam(log, eo)
                                                    : est::RunScanToMapSlam(log, eo.slam);
    run.trajectory = std::move(r.trajectory);
    run.map = std::move(r.map);
    run.extra = {{"accepted", r.accepted},
                 {"degenerate", r.degenerate},
                 {"rejected", r.rejected},
                 {"low_score", r.low_score},
                 {"diverged", r.diverged},
                 {"inserted", r.inserted},
                 {"mean_inlier_fraction", r.mean_inlier_fraction}};
  } else {
    run.trajectory = est::ScanOdometryTrajectory(log);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.scans_per_s = static_cast<double>(log.scans.size()) / std::max(wall_s, 1e-9);
  run.relations = AsInputError([&] { return est::EvaluateRelations(relations, run.trajectory); });
  return run;
}

nlohmann::json Slam2dRecord(const Slam2dRun& run) {
  const est::RelationsResult& r = run.relations;
  return {{"translation_m", {{"mean", r.translation_m.mean}, {"std", r.translation_m.std}}},
          {"rotation_deg", {{"mean", r.rotation_deg.mean}, {"std", r.rotation_deg.std}}},
          {"relations", r.relations},
          {"scans_per_s", run.scans_per_s}};
}

EkfBagRun EvaluateEkfBag(const std::string& bag, const std::string& config_path) {
  const est::EkfConfig config = AsInputError([&] { return est::LoadEkfConfig(config_path); });
  EkfBagRun run;
  const auto start = std::chrono::steady_clock::now();
  run.result = AsInputError([&] { return est::RunEkfOnBag(bag, config); });
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  run.realtime_factor = run.result.duration_s / std::max(run.wall_s, 1e-9);
  return run;
}

void AddEvalCommands(CLI::App& app, Action* action) {
  CLI::App* eval = app.add_subcommand("eval", "Evaluate trajectories and estimators (B5)");
  eval->require_subcommand(1);

  auto t = std::make_shared<TrajArgs>();
  CLI::App* traj = eval->add_subcommand(
      "traj", "ATE (Umeyama-aligned), RPE and KITTI segment errors of an estimate");
  traj->add_option("--ref", t->ref, "Reference trajectory (bag: BAG:TOPIC)")->required();
  traj->add_option("--est", t->est, "Estimated trajectory (bag: BAG:TOPIC)")->required();
  traj->add_option("--format", t->format,
                   "tum (paired by time), kitti (paired by line), euroc (EuRoC ground-truth "
                   "CSV, paired by time; a .csv estimate is read as one too, else as TUM) or bag "
                   "(--ref and --est as BAG:TOPIC: PoseStamped, PoseWithCovarianceStamped or "
                   "Odometry messages, paired by header time)")
      ->capture_default_str();
  traj->add_option("--align", t->align, "ATE alignment: none, se2, se3, sim3")
      ->capture_default_str();
  traj->add_option("--max-dt", t->max_dt_s, "TUM: largest time difference of a pair (s)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  traj->add_option("--rpe-frames", t->rpe_frames, "RPE over this many frames")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  traj->add_option("--rpe-m", t->rpe_m, "RPE over this distance (m) instead of frames")
      ->check(CLI::PositiveNumber);
  traj->add_option("--json", t->json, "Write the figures as JSON to this file");
  traj->callback([action, t] { *action = [t] { return RunTraj(*t); }; });

  auto s = std::make_shared<Slam2dArgs>();
  CLI::App* slam2d = eval->add_subcommand(
      "slam2d", "The relations metric (Kuemmerle et al. 2009) of an estimator on a CARMEN log");
  slam2d->add_option("--log", s->log, "CARMEN log (.clf or .clf.bz2)")->required();
  slam2d->add_option("--relations", s->relations, "The log's .relations file")->required();
  slam2d
      ->add_option("--estimator", s->estimator,
                   "odometry (raw wheel odometry) | scan_to_scan (point-to-line ICP) | "
                   "scan_to_map (matching against the map built online) | ekf (the EKF "
                   "fusing wheel odometry and scan_to_map)")
      ->capture_default_str();
  slam2d->add_option("--json", s->json, "Write the B5 record as JSON to this file");
  slam2d->add_option("--out", s->out,
                     "Write DIR/trajectory.tum; scan_to_map and ekf also the built map (map.yaml + "
                     "map.pgm) and map.png with the trajectory");
  slam2d->callback([action, s] { *action = [s] { return RunSlam2d(*s); }; });

  auto k = std::make_shared<EkfArgs>();
  CLI::App* ekf = eval->add_subcommand(
      "ekf", "The 15-state EKF (robot_localization's model and parameters) over a ROS1 bag");
  ekf->add_option("--bag", k->bag, "ROS1 bag")->required();
  ekf->add_option("--config", k->config, "EKF YAML (robot_localization's parameter names)")
      ->required();
  ekf->add_option("--json", k->json, "Write final_position, realtime_factor, ... as JSON");
  ekf->add_option("--out", k->out, "Write the filtered trajectory as DIR/trajectory.tum");
  ekf->callback([action, k] { *action = [k] { return RunEkf(*k); }; });

  auto l = std::make_shared<LioArgs>();
  CLI::App* lio = eval->add_subcommand(
      "lio",
      "LiDAR-inertial odometry (IMU preintegration + point-to-plane to a local map, Ceres) over "
      "a ROS1 bag with /imu/data and /points (per-point time), e.g. from `strnav sim --record`");
  lio->add_option("--bag", l->bag, "ROS1 bag")->required();
  lio->add_option("--imu-topic", l->imu_topic, "sensor_msgs/Imu")->capture_default_str();
  lio->add_option("--cloud-topic", l->cloud_topic,
                  "sensor_msgs/PointCloud2 with a per-point time field")
      ->capture_default_str();
  lio->add_option("--config", l->config,
                  "LIO YAML (the LioOptions keys of estimation/lio.h); with wheel odometry in "
                  "the bag (/odom) use data/configs/lio_wheel.yaml");
  lio->add_option("--gt", l->gt,
                  "Reference trajectory (TUM) of the base frame; default: the bag's "
                  "/ground_truth, if any");
  lio->add_flag("--lidar-only", l->lidar_only,
                "No IMU: constant-velocity prediction, deskew and prior (same code otherwise)");
  lio->add_option(
         "--wheel-sigma", l->wheel_sigma,
         "Add the wheel-odometry factor (the bag's /odom speed and the non-holonomic "
         "constraint) with this speed sigma in m/s (wheel_speed_sigma_mps; IMU mode), with the "
         "config's (default) window")
      ->check(CLI::PositiveNumber);
  lio->add_option("--out", l->out,
                  "Write DIR/trajectory.tum, DIR/summary.json (ate_rmse_m, drift_percent, "
                  "realtime_factor, scans, remapped_scans) and DIR/map.pcd (the registered "
                  "map)");
  lio->callback([action, l] { *action = [l] { return RunLioCommand(*l); }; });
}

}  // namespace strnav::app
