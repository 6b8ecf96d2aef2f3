#include "bench_estimation.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "bench_icp3d.h"
#include "eval_commands.h"
#include "output.h"
#include "strnav/vehicle/bag_recorder.h"
#include "strnav/vehicle/scenario.h"

namespace strnav::app {
namespace {

namespace fs = std::filesystem;
namespace est = strnav::estimation;

struct BenchEstimationArgs {
  std::string data, json;
  std::vector<std::string> logs = {"intel", "mit-csail"};
  std::vector<std::string> estimators;  ///< empty: all of Slam2dEstimators()
  bool skip_bag = false;
  bool skip_lio = false;
  bool skip_icp3d = false;
  bool lio_only = false;
};

// The peer's reference final position of robot_localization's bag1 test
// (test_ekf_localization_node_bag1.test).
const Eigen::Vector3d kBag1Reference(-40.0454, -76.9988, -2.6974);

std::string RequireFile(const fs::path& p, const std::string& what) {
  if (!fs::exists(p)) {
    throw InputError(
        fmt::format("{}: {} not found (set --data or STRNAV_DATA_DIR to a data "
                    "folder holding it)",
                    p.string(), what));
  }
  return p.string();
}

nlohmann::json BenchBag1(const fs::path& data) {
  const std::string bag =
      RequireFile(data / "odom_imu/robot_localization/test1.bag", "robot_localization bag");
  const std::string config =
      RequireFile(DataFile("configs/ekf_robot_localization_bag1.yaml"), "EKF configuration");
  const EkfBagRun run = EvaluateEkfBag(bag, config);
  const Eigen::Vector3d p = run.result.final_state.head<3>();
  const double distance = (p - kBag1Reference).norm();
  fmt::print(
      "robot_localization_bag1: final [{:.4f}, {:.4f}, {:.4f}], {:.4f} m from the "
      "reference, {:.0f}x realtime\n",
      p.x(), p.y(), p.z(), distance, run.realtime_factor);
  return {{"final_position", {p.x(), p.y(), p.z()}},
          {"distance_to_reference_m", distance},
          {"realtime_factor", run.realtime_factor}};
}

nlohmann::json BenchSlam2d(const fs::path& data, const std::vector<std::string>& logs,
                           const std::vector<std::string>& estimators) {
  nlohmann::json out;
  fmt::print("{:<10} {:<13} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10}\n", "log", "estimator", "t mean",
             "t std", "r mean", "r std", "relations", "scans/s");
  for (const std::string& name : logs) {
    const std::string log_path = RequireFile(data / "slam2d" / (name + ".clf.bz2"), "CARMEN log");
    const std::string rel_path =
        RequireFile(data / "slam2d" / (name + ".relations"), "relations file");
    const est::CarmenLog log = AsInputError([&] { return est::ReadCarmenLog(log_path); });
    const auto relations = AsInputError([&] { return est::ReadRelations(rel_path); });
    for (const std::string& estimator : estimators) {
      const Slam2dRun run = EvaluateSlam2d(log, relations, estimator);
      const est::RelationsResult& r = run.relations;
      fmt::print("{:<10} {:<13} {:>9.3f} {:>9.3f} {:>9.3f} {:>9.3f} {:>9} {:>10.0f}\n", name,
                 estimator, r.translation_m.mean, r.translation_m.std, r.rotation_deg.mean,
                 r.rotation_deg.std, r.relations, run.scans_per_s);
      out[name][estimator] = Slam2dRecord(run);
    }
  }
  return out;
}

// B5's `icp3d` key (icp3d.<fast_gicp|libpointmatcher>.<strnav|strnav_gicp|pcl_icp|
// pcl_gicp>): the same run as `strnav bench icp3d` on DATA/pointclouds.
nlohmann::json BenchIcp3d(const fs::path& data) {
  BenchIcp3dOptions o;
  o.data_dir = (data / "pointclouds").string();
  return AsInputError([&] { return RunBenchIcp3d(o); });
}

// B5's `lio` key: lio.sequences = [{name, ate_rmse_m, drift_percent, realtime_factor,
// cpu_realtime_factor, lidar_only: {the same four}, wheel: {the same four, with the
// wheel odometry: data/configs/lio_wheel.yaml}}], on the bags of data/scenarios/lio_*.yaml
// recorded into a temporary folder (deterministic: the scenarios are seeded).

nlohmann::json BenchLio() {
  const fs::path dir = fs::temp_directory_path() / fmt::format("strnav_bench_lio_{}", ::getpid());
  fs::create_directories(dir);
  nlohmann::json sequences = nlohmann::json::array();
  fmt::print("{:<14} {:>10} {:>8} {:>15} | lidar only {:>7} {:>8} {:>15}\n", "lio sequence",
             "ATE RMSE m", "drift %", "realtime wall/CPU", "ATE m", "drift %", "realtime wall/CPU");
  try {
    for (const char* name : {"lio_outdoor", "lio_turns", "lio_corridor", "lio_open_field"}) {
      const vehicle::Scenario sc = AsInputError([&] {
        return vehicle::LoadScenario(DataFile(std::string("scenarios/") + name + ".yaml"));
      });
      const std::string bag = (dir / (std::string(name) + ".bag")).string();
      vehicle::RecordScenarioBag(sc, bag);
      const LioBagRun lio = EvaluateLioBag(bag, "", "", false);
      const LioBagRun lo = EvaluateLioBag(bag, "", "", true);
      nlohmann::json rec = LioRecord(lio);
      rec["name"] = name;
      rec["lidar_only"] = LioRecord(lo);
      const LioBagRun wh = EvaluateLioBag(bag, DataFile("configs/lio_wheel.yaml"), "", false);
      rec["wheel"] = LioRecord(wh);
      sequences.push_back(rec);
      fmt::print(
          "{:<14} {:>10.4f} {:>8.3f} {:>8.1f}x /{:>5.1f}x | {:>18.4f} {:>8.3f} {:>8.1f}x "
          "/{:>5.1f}x\n",
          name, lio.metrics->ate_rmse_m, lio.metrics->drift_percent, lio.realtime_factor,
          lio.cpu_realtime_factor, lo.metrics->ate_rmse_m, lo.metrics->drift_percent,
          lo.realtime_factor, lo.cpu_realtime_factor);
      fmt::print(
          "{:<14} {:>10.4f} {:>8.3f} {:>8.1f}x /{:>5.1f}x   (with the wheel odometry, "
          "lio_wheel.yaml)\n",
          "", wh.metrics->ate_rmse_m, wh.metrics->drift_percent, wh.realtime_factor,
          wh.cpu_realtime_factor);
    }
  } catch (...) {
    fs::remove_all(dir);
    throw;
  }
  fs::remove_all(dir);
  return {{"sequences", sequences}};
}

int RunBenchEstimation(const BenchEstimationArgs& a) {
  if (a.lio_only) {
    const nlohmann::json j = {{"lio", BenchLio()}};
    if (!a.json.empty()) {
      WriteJsonAtomic(a.json, j);
      fmt::print("wrote {}\n", a.json);
    }
    return 0;
  }
  const fs::path data = SharedDataDir(a.data);
  std::vector<std::string> estimators = a.estimators;
  if (estimators.empty()) estimators = Slam2dEstimators();
  for (const std::string& e : estimators) CheckSlam2dEstimator(e);
  nlohmann::json j;
  if (!a.skip_bag) j["robot_localization_bag1"] = BenchBag1(data);
  j["slam2d"] = BenchSlam2d(data, a.logs, estimators);
  if (!a.skip_icp3d) {
    const nlohmann::json icp3d = BenchIcp3d(data);
    if (!icp3d.is_null()) j["icp3d"] = icp3d;
  }
  if (!a.skip_lio) j["lio"] = BenchLio();
  if (!a.json.empty()) {
    WriteJsonAtomic(a.json, j);
    fmt::print("wrote {}\n", a.json);
  }
  return 0;
}

}  // namespace

void AddBenchEstimationCommand(CLI::App& bench, Action* action) {
  auto a = std::make_shared<BenchEstimationArgs>();
  CLI::App* b5 = bench.add_subcommand(
      "estimation", "B5: the EKF on robot_localization's bag1 and the slam2d estimators");
  b5->add_option("--data", a->data,
                 "Datasets folder (default: the data folder, $STRNAV_DATA_DIR or "
                 "PREFIX/share/strnav)");
  b5->add_option("--json", a->json, "Write the B5 record as JSON to this file");
  b5->add_option("--logs", a->logs, "slam2d logs (names in DIR/slam2d), comma separated")
      ->delimiter(',')
      ->capture_default_str();
  b5->add_option("--estimators", a->estimators, "slam2d estimators, comma separated (default: all)")
      ->delimiter(',');
  b5->add_flag("--no-bag", a->skip_bag, "Leave out robot_localization_bag1");
  b5->add_flag("--no-lio", a->skip_lio,
               "Leave out lio (the LIO and LiDAR-only odometry on the simulated sequences)");
  b5->add_flag("--no-icp3d", a->skip_icp3d,
               "Leave out icp3d (the 3-D registrations of DATA/pointclouds)");
  b5->add_flag("--lio-only", a->lio_only, "Only lio (needs no shared data)");
  b5->callback([action, a] { *action = [a] { return RunBenchEstimation(*a); }; });
}

}  // namespace strnav::app
