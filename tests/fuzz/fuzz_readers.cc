// The fuzz targets: one executable per reader, fuzz_NAME, this file linked with a
// generated definition of kStrnavFuzzTarget = "NAME" (tests/fuzz/CMakeLists.txt). Each
// writes the input as the file its reader takes and checks the outcome with
// fuzz::ExpectCleanOutcome.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_input.h"
#include "strnav/estimation/bag_reader.h"
#include "strnav/estimation/carmen.h"
#include "strnav/estimation/ekf.h"
#include "strnav/estimation/kitti_io.h"
#include "strnav/estimation/lio.h"
#include "strnav/estimation/lio_bag.h"
#include "strnav/estimation/mat_v5.h"
#include "strnav/estimation/point_cloud_io.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/navigation/navigator.h"
#include "strnav/planning/map_io.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/reference.h"
#include "strnav/vehicle/scenario.h"
#include "strnav/vehicle/tracking.h"
#include "strnav/vehicle/tuning.h"
#include "strnav/vehicle/vehicle_config.h"
#include "tune_journal.h"

// The target of this executable (a generated source defines it).
extern const char kStrnavFuzzTarget[];

namespace strnav::fuzz {
namespace {

using Input = std::string_view;

// A reader of one file: `name` is the file the input is written to.
template <typename F>
void OneFile(const char* name, Input input, F&& read) {
  const std::string path =
      WriteFile(name, reinterpret_cast<const uint8_t*>(input.data()), input.size());
  ExpectCleanOutcome(path, [&] { read(path); });
}

// map_server / Nav2 YAML and its image: the YAML text, a line "#IMAGE", then the image
// bytes, written as map.yaml beside map.pgm and map.png (the seeds name one of them).
void RosMap(Input input) {
  constexpr Input kSeparator = "\n#IMAGE\n";
  const size_t cut = input.find(kSeparator);
  const Input image = cut == Input::npos ? Input() : input.substr(cut + kSeparator.size());
  for (const char* name : {"map.pgm", "map.png"}) {
    WriteFile(name, reinterpret_cast<const uint8_t*>(image.data()), image.size());
  }
  OneFile("map.yaml", input.substr(0, cut), [](const std::string& path) {
    std::vector<std::string> warnings;
    planning::LoadRosMap(path, &warnings);
  });
}

void ReadEveryTopic(const estimation::BagReader& bag) {
  for (const auto& [topic, info] : bag.topics()) {
    std::vector<double> record_s;
    if (info.type == "sensor_msgs/Imu") {
      bag.ReadImu(topic, &record_s);
    } else if (info.type == "nav_msgs/Odometry") {
      bag.ReadOdometry(topic, &record_s);
    } else if (info.type == "sensor_msgs/NavSatFix") {
      bag.ReadNavSatFix(topic, &record_s);
    } else if (info.type == "sensor_msgs/LaserScan") {
      bag.ReadLaserScans(topic, &record_s);
    } else if (info.type == "sensor_msgs/PointCloud2") {
      bag.ReadPointClouds(topic, &record_s);
    } else if (info.type == "tf2_msgs/TFMessage" || info.type == "tf/tfMessage") {
      bag.ReadTransforms(topic, &record_s);
    } else if (info.type == "geometry_msgs/PoseStamped" ||
               info.type == "geometry_msgs/PoseWithCovarianceStamped") {
      bag.ReadPoses(topic, &record_s);
    }
  }
  bag.Mount("imu");
}

// A ROS1 bag through strnav's reader (the record walk of bag_structure.cc, each
// message's wire-layout walk of message_wire.cc, then librosbag), every topic by its type
// and the mounts; then the LIO's reader.
void Bag(Input input) {
  OneFile("in.bag", input, [](const std::string& path) {
    const estimation::BagReader bag(path);
    ReadEveryTopic(bag);
  });
  OneFile("in.bag", input, [](const std::string& path) { estimation::ReadLioBag(path, false); });
}

struct Target {
  const char* name;
  void (*run)(Input input);
};

#define STRNAV_ONE_FILE(file, call) \
  [](Input in) { OneFile(file, in, [](const std::string& path) { call; }); }

const Target kTargets[] = {
    {"ros_map", RosMap},
    {"bag", Bag},
    {"movingai_map", STRNAV_ONE_FILE("in.map", planning::LoadMovingAiMap(path))},
    {"movingai_scen", STRNAV_ONE_FILE("in.map.scen", planning::LoadMovingAiScenarios(path))},
    // Plain and bzip2 logs go through the same reader (it looks for the bzip2 magic);
    // the two targets differ in their seeds.
    {"carmen", STRNAV_ONE_FILE("in.clf", estimation::ReadCarmenLog(path))},
    {"carmen_bz2", STRNAV_ONE_FILE("in.clf.bz2", estimation::ReadCarmenLog(path))},
    {"relations", STRNAV_ONE_FILE("in.relations", estimation::ReadRelations(path))},
    {"pcd", STRNAV_ONE_FILE("in.pcd", estimation::ReadPcd(path))},
    {"vtk", STRNAV_ONE_FILE("in.vtk", estimation::ReadVtkPoints(path))},
    {"ply", STRNAV_ONE_FILE("in.ply", estimation::ReadPly(path))},
    {"cloud_csv", STRNAV_ONE_FILE("in.csv", estimation::ReadCsvPoints(path))},
    {"kitti_bin", STRNAV_ONE_FILE("in.bin", estimation::ReadKittiBin(path))},
    {"tum", STRNAV_ONE_FILE("in.tum", estimation::ReadTum(path))},
    {"euroc", STRNAV_ONE_FILE("data.csv", estimation::ReadEurocCsv(path))},
    {"kitti", STRNAV_ONE_FILE("poses.txt", estimation::ReadKittiPoses(path))},
    {"kitti_times", STRNAV_ONE_FILE("times.txt", estimation::ReadKittiTimes(path))},
    {"mat", STRNAV_ONE_FILE("in.mat", estimation::ReadMatV5(path))},
    {"reference_csv", STRNAV_ONE_FILE("reference.csv", vehicle::LoadReferenceCsv(path))},
    {"scenario_yaml", STRNAV_ONE_FILE("scenarios/scenario.yaml", vehicle::LoadScenario(path))},
    {"vehicle_yaml", STRNAV_ONE_FILE("vehicle.yaml", vehicle::LoadVehicleConfig(path))},
    {"controller_yaml", STRNAV_ONE_FILE("controller.yaml", vehicle::LoadControllerConfig(path))},
    {"profile_yaml", STRNAV_ONE_FILE("profile.yaml", vehicle::LoadProfile(path))},
    {"ekf_yaml", STRNAV_ONE_FILE("ekf.yaml", estimation::LoadEkfConfig(path))},
    {"lio_yaml", STRNAV_ONE_FILE("lio.yaml", estimation::LoadLioOptions(path))},
    {"tune_space_yaml",
     STRNAV_ONE_FILE("tune_space.yaml", vehicle::tuning::LoadSearchSpace(
                                            path, {"Q", "R", "Rdelta", "dt", "horizon", "alat"}))},
    {"navigator_yaml", STRNAV_ONE_FILE("navigator.yaml", navigation::LoadNavigatorConfig(path))},
    {"tune_journal", STRNAV_ONE_FILE("evaluations.jsonl", app::ReadEvaluations(path))},
};

#undef STRNAV_ONE_FILE

const Target& ThisTarget() {
  static const Target* target = [] {
    for (const Target& t : kTargets) {
      if (std::strcmp(t.name, kStrnavFuzzTarget) == 0) return &t;
    }
    std::fprintf(stderr, "no fuzz target '%s' in fuzz_readers.cc\n", kStrnavFuzzTarget);
    std::abort();
  }();
  return *target;
}

}  // namespace
}  // namespace strnav::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  strnav::fuzz::ThisTarget().run(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
