// A recorded bag reads back with rosbag::View: topics, types, counts, the cloud layout;
// and a real bag rewritten with bad stamps or compressed chunks (rosbag is the tool to
// write one).
#include <bzlib.h>

#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>

#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>

#include "../common/temp_files.h"
#include "../estimation/test_files.h"
#include "strnav/estimation/bag_reader.h"
#include "strnav/estimation/ekf.h"
#include "strnav/estimation/ekf_bag.h"
#include "strnav/estimation/lio_bag.h"
#include "strnav/estimation/localizer_bag.h"
#include "strnav/planning/map_io.h"
#include "strnav/vehicle/bag_layout.h"
#include "strnav/vehicle/bag_recorder.h"
#include "strnav/vehicle/scenario.h"

namespace strnav::vehicle {
namespace {

namespace fs = std::filesystem;

TEST(Bag, RecordedDemoReadsBackWithTheLayout) {
  const Scenario sc =
      LoadScenario(std::string(STRNAV_SOURCE_DIR) + "/data/scenarios/demo_drive.yaml");
  const fs::path path = fs::temp_directory_path() / "strnav_bag_test.bag";
  fs::remove(path);
  {
    BagRecorder bag(path.string(), sc.sim.sensors);
    Simulator sim(sc.sim, sc.scene, sc.seed);
    sim.set_listener(&bag);
    sim.Reset(sc.start);
    for (int n = 0; n < 200; ++n) sim.Step(1.5, 0.0);  // 1 s
    EXPECT_EQ(strnav::testing::TempFilesBeside(path), 1);
    EXPECT_FALSE(fs::exists(path));
    bag.Close();
  }
  EXPECT_EQ(strnav::testing::TempFilesBeside(path), 0);
  rosbag::Bag in(path.string(), rosbag::bagmode::Read);
  std::map<std::string, int> counts;
  std::map<std::string, std::string> types;
  double first_imu = -1, last_imu = -1;
  int cloud_points = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(in)) {
    ++counts[m.getTopic()];
    if (m.getTopic() == bag::kTfStaticTopic) {
      const auto header = m.getConnectionHeader();
      ASSERT_TRUE(header && header->count("latching"));
      EXPECT_EQ(header->at("latching"), "1");
    }
    types[m.getTopic()] = m.getDataType();
    if (auto imu = m.instantiate<sensor_msgs::Imu>()) {
      if (first_imu < 0) first_imu = imu->header.stamp.toSec();
      last_imu = imu->header.stamp.toSec();
      EXPECT_EQ(imu->header.frame_id, bag::kImuFrame);
      EXPECT_NEAR(imu->linear_acceleration.z, 9.80665, 0.5);
    }
    if (auto c = m.instantiate<sensor_msgs::PointCloud2>()) {
      ASSERT_EQ(c->fields.size(), static_cast<size_t>(bag::kNumCloudFields));
      for (int k = 0; k < bag::kNumCloudFields; ++k) {
        EXPECT_EQ(c->fields[k].name, bag::kCloudFields[k].name);
        EXPECT_EQ(c->fields[k].offset, bag::kCloudFields[k].offset);
        EXPECT_EQ(c->fields[k].datatype, bag::kCloudFields[k].datatype);
      }
      EXPECT_EQ(c->point_step, bag::kPointStep);
      EXPECT_EQ(c->data.size(), static_cast<size_t>(c->width) * bag::kPointStep);
      EXPECT_EQ(c->header.frame_id, bag::kLidarFrame);
      // Recorded at the sweep's end, stamped at its start.
      EXPECT_NEAR((m.getTime() - c->header.stamp).toSec(), 0.1 * 899 / 900, 1e-6);
      cloud_points += c->width;
    }
  }
  EXPECT_EQ(counts[bag::kImuTopic], 200);
  EXPECT_EQ(counts[bag::kEncodersTopic], 50);
  EXPECT_EQ(counts[bag::kOdomTopic], 50);
  EXPECT_EQ(counts[bag::kTfTopic], 50);
  EXPECT_EQ(counts[bag::kTfStaticTopic], 1);
  EXPECT_EQ(counts[bag::kScanTopic], 10);
  EXPECT_EQ(counts[bag::kCloudTopic], 10);
  EXPECT_EQ(counts[bag::kGpsTopic], 5);
  EXPECT_EQ(counts[bag::kGroundTruthTopic], 100);
  EXPECT_EQ(types[bag::kCloudTopic], "sensor_msgs/PointCloud2");
  EXPECT_EQ(types[bag::kScanTopic], "sensor_msgs/LaserScan");
  EXPECT_EQ(types[bag::kGroundTruthTopic], "nav_msgs/Odometry");
  EXPECT_EQ(types[bag::kTfTopic], "tf2_msgs/TFMessage");
  EXPECT_EQ(types[bag::kGpsTopic], "sensor_msgs/NavSatFix");
  EXPECT_EQ(types[bag::kEncodersTopic], "sensor_msgs/JointState");
  EXPECT_NEAR(first_imu, bag::kEpochS, 1e-6);
  EXPECT_NEAR(last_imu, bag::kEpochS + 199 / 200.0, 1e-6);
  EXPECT_GT(cloud_points, 10 * 1000);
  in.close();
  fs::remove(path);
}

TEST(Bag, AnUnclosedRecorderLeavesNothing) {
  const fs::path path = fs::temp_directory_path() / "strnav_bag_unclosed.bag";
  { BagRecorder bag(path.string(), SensorSuite{}); }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(strnav::testing::TempFilesBeside(path), 0);
  EXPECT_THROW(BagRecorder("/proc/strnav/none.bag", SensorSuite{}), std::runtime_error);
}

}  // namespace
}  // namespace strnav::vehicle

namespace strnav::estimation {
namespace {

// robot_localization's bag1 rewritten with every 100th IMU header stamp moved 1e5 s
// ahead (a clock glitch) and another one in 100 with a NaN rate: those messages are
// left out and counted, the run stays as quick and ends where the clean run ends (the
// moved stamps used to drag the filter's clock 1e5 s ahead and extrapolate it to
// x = -2.85e9 m; a NaN made the whole state NaN).
TEST(EkfBag, StampsFarFromTheRecordTimeAreLeftOut) {
  const std::string source =
      std::string(STRNAV_SOURCE_DIR) + "/data/odom_imu/robot_localization/test1.bag";
  const std::string skewed =
      (std::filesystem::temp_directory_path() / "strnav_skewed.bag").string();
  int moved = 0, poisoned = 0;  // stamps moved, values made NaN
  {
    rosbag::Bag in(source, rosbag::bagmode::Read);
    rosbag::Bag out(skewed, rosbag::bagmode::Write);
    int imu = 0;
    for (const rosbag::MessageInstance& m : rosbag::View(in)) {
      if (m.getTopic() == "/imu/data") {
        sensor_msgs::Imu::Ptr msg = m.instantiate<sensor_msgs::Imu>();
        ASSERT_TRUE(msg);
        if (imu % 100 == 0) {
          msg->header.stamp.sec += 100000;
          ++moved;
        } else if (imu % 100 == 50) {
          msg->angular_velocity.z = std::numeric_limits<double>::quiet_NaN();
          ++poisoned;
        }
        ++imu;
        out.write(m.getTopic(), m.getTime(), *msg, m.getConnectionHeader());
      } else {
        out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
      }
    }
  }
  const EkfConfig c = LoadEkfConfig(std::string(STRNAV_SOURCE_DIR) +
                                    "/data/configs/ekf_robot_localization_bag1.yaml");
  const EkfRunResult clean = RunEkfOnBag(source, c);
  const EkfRunResult r = RunEkfOnBag(skewed, c);
  EXPECT_EQ(moved, 119);
  EXPECT_EQ(poisoned, 119);
  EXPECT_EQ(r.skipped, moved + poisoned);
  EXPECT_NE(r.first_skipped.find("/imu/data #0"), std::string::npos) << r.first_skipped;
  EXPECT_EQ(r.measurements, clean.measurements - moved - poisoned);
  EXPECT_NEAR(r.duration_s, clean.duration_s, 1.0);
  EXPECT_LT((r.final_state.head<3>() - clean.final_state.head<3>()).norm(), 0.5);
  std::filesystem::remove(skewed);
}

// `source` rewritten by rosbag with chunks of about 64 KiB compressed as `compression`.
std::string Compressed(const std::string& source, rosbag::compression::CompressionType compression,
                       const std::string& name) {
  const std::string path = strnav::testing::ScratchPath(name);
  rosbag::Bag in(source, rosbag::bagmode::Read);
  rosbag::Bag out(path, rosbag::bagmode::Write);
  out.setCompression(compression);
  out.setChunkThreshold(64 * 1024);
  for (const rosbag::MessageInstance& m : rosbag::View(in))
    out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
  return path;
}

uint32_t Le32At(const std::string& b, size_t at) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + k]);
  return v;
}
void PutLe32(std::string* b, size_t at, uint64_t v) {
  for (int k = 0; k < 4; ++k) (*b)[at + k] = static_cast<char>((v >> (8 * k)) & 0xff);
}

// The records of a bag, as offsets: the bag header's, the first chunk's, its data's.
struct FirstChunk {
  size_t bag_header = 13, chunk = 0, data = 0;
  uint32_t data_len = 0;
  explicit FirstChunk(const std::string& b) {
    chunk = bag_header + 4 + Le32At(b, bag_header);
    chunk += 4 + Le32At(b, chunk);
    data = chunk + 4 + Le32At(b, chunk) + 4;
    data_len = Le32At(b, data - 4);
  }
};

// robot_localization's bag1 rewritten by rosbag with bz2 and with lz4 chunks reads as the
// uncompressed bag. A chunk whose packed data is corrupt, whose declared size disagrees
// with what it unpacks to, or whose unpacked records run past it (a record's header_len
// corrupted, then packed again) is an error naming the offset, found by the structure
// walk before librosbag reads the chunk.
TEST(BagReader, CompressedChunksReadAsTheUncompressedBagAndAreWalked) {
  using strnav::testing::ErrorOf;
  using strnav::testing::ReadBytes;
  using strnav::testing::WriteBytes;
  const std::string source =
      std::string(STRNAV_SOURCE_DIR) + "/data/odom_imu/robot_localization/test1.bag";
  const EkfConfig c = LoadEkfConfig(std::string(STRNAV_SOURCE_DIR) +
                                    "/data/configs/ekf_robot_localization_bag1.yaml");
  const EkfRunResult clean = RunEkfOnBag(source, c);
  const BagReader plain(source);
  for (const auto& [compression, name] :
       {std::pair{rosbag::compression::BZ2, std::string("bz2")},
        std::pair{rosbag::compression::LZ4, std::string("lz4")}}) {
    SCOPED_TRACE(name);
    const std::string path = Compressed(source, compression, name + ".bag");
    const std::string good = ReadBytes(path);
    ASSERT_NE(good.find("compression=" + name), std::string::npos);
    const BagReader r(path);
    ASSERT_EQ(r.topics().size(), plain.topics().size());
    for (const auto& [topic, info] : plain.topics())
      EXPECT_EQ(r.topics().at(topic).messages, info.messages);
    const EkfRunResult e = RunEkfOnBag(path, c);
    EXPECT_EQ(e.measurements, clean.measurements);
    EXPECT_EQ((e.final_state - clean.final_state).norm(), 0.0);

    const FirstChunk first(good);
    const size_t size_field = good.find("size=", first.chunk) + 5;
    ASSERT_LT(size_field, first.data);
    std::string bad = good;
    bad[first.data + first.data_len / 2] ^= 0x5a;
    std::string err = ErrorOf([&] { BagReader b(WriteBytes("flipped.bag", bad)); });
    EXPECT_NE(err.find("offset " + std::to_string(first.chunk) + ": a"), std::string::npos) << err;
    // libbz2 checks its CRC at the end of a block: the data may first unpack past the size.
    EXPECT_TRUE(err.find(" chunk holds corrupt " + name + " data") != std::string::npos ||
                err.find(" chunk unpacks to more than its size") != std::string::npos)
        << err;
    for (const int by : {-1, +1}) {
      bad = good;
      PutLe32(&bad, size_field, Le32At(good, size_field) + by);
      err = ErrorOf([&] { BagReader b(WriteBytes("size.bag", bad)); });
      EXPECT_NE(
          err.find(by < 0 ? "unpacks to more than its size"
                          : "unpacks to " + std::to_string(Le32At(good, size_field)) + " bytes"),
          std::string::npos)
          << by << ": " << err;
    }
  }

  // A bz2 chunk whose first record's header_len runs past the chunk, packed again (the
  // bag header's index_pos moved by as much as the chunk's data).
  const std::string good = ReadBytes(Compressed(source, rosbag::compression::BZ2, "inner.bag"));
  const FirstChunk first(good);
  std::string unknown = good;
  unknown.replace(unknown.find("compression=bz2"), 15, "compression=zst");
  const std::string e = ErrorOf([&] { BagReader b(WriteBytes("zst.bag", unknown)); });
  EXPECT_NE(e.find("a chunk compressed as 'zst' (none, bz2 or lz4)"), std::string::npos) << e;
  const size_t size_field = good.find("size=", first.chunk) + 5;
  std::string raw(Le32At(good, size_field), '\0');
  unsigned raw_size = static_cast<unsigned>(raw.size());
  std::string packed = good.substr(first.data, first.data_len);
  ASSERT_EQ(BZ2_bzBuffToBuffDecompress(raw.data(), &raw_size, packed.data(),
                                       static_cast<unsigned>(packed.size()), 0, 0),
            BZ_OK);
  ASSERT_EQ(raw_size, raw.size());
  PutLe32(&raw, 0, raw.size());  // the first record's header_len
  packed.assign(raw.size() + raw.size() / 100 + 1000, '\0');
  unsigned packed_size = static_cast<unsigned>(packed.size());
  ASSERT_EQ(BZ2_bzBuffToBuffCompress(packed.data(), &packed_size, raw.data(), raw_size, 9, 0, 0),
            BZ_OK);
  packed.resize(packed_size);
  // The record up to its data length, the new length, the packed data, the rest.
  std::string bad = good.substr(0, first.data - 4) + std::string(4, '\0') + packed +
                    good.substr(first.data + first.data_len);
  PutLe32(&bad, first.data - 4, packed.size());
  const size_t index_pos = good.find("index_pos=") + 10;
  ASSERT_LT(index_pos, first.chunk);
  uint64_t pos = 0;
  std::memcpy(&pos, good.data() + index_pos, 8);
  pos += packed.size() - static_cast<int64_t>(first.data_len);
  std::memcpy(bad.data() + index_pos, &pos, 8);
  const std::string err = ErrorOf([&] { BagReader b(WriteBytes("inner.bag", bad)); });
  EXPECT_NE(err.find("offset " + std::to_string(first.chunk) + ": header_len " +
                     std::to_string(raw.size()) +
                     " runs past the chunk (in a bz2 chunk, at byte 0 of its unpacked data)"),
            std::string::npos)
      << err;
}

// A bag rewritten with one message of `topic` (its index-th) changed by `edit`.
template <typename M>
std::string Poisoned(const std::string& source, const std::string& name, const std::string& topic,
                     int index, const std::function<void(M*)>& edit) {
  const std::string path = strnav::testing::ScratchPath(name);
  rosbag::Bag in(source, rosbag::bagmode::Read);
  rosbag::Bag out(path, rosbag::bagmode::Write);
  int k = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(in)) {
    if (m.getTopic() == topic && k++ == index) {
      typename M::Ptr msg = m.instantiate<M>();
      EXPECT_TRUE(msg) << topic;
      edit(msg.get());
      out.write(m.getTopic(), m.getTime(), *msg, m.getConnectionHeader());
    } else {
      out.write(m.getTopic(), m.getTime(), m, m.getConnectionHeader());
    }
  }
  return path;
}

// Messages the runs cannot use, in a 2 s recording of the demo drive: the LIO refuses the
// bag naming the message (topic, index, what); the localizer leaves such messages out and
// counts them. Both read the clean recording without complaint.
TEST(BagScreen, TheLioRefusesAndTheLocalizerLeavesOutMessagesTheyCannotUse) {
  using strnav::testing::ErrorOf;
  vehicle::Scenario sc =
      vehicle::LoadScenario(std::string(STRNAV_SOURCE_DIR) + "/data/scenarios/demo_drive.yaml");
  sc.duration_s = 2.0;
  const std::string clean = strnav::testing::ScratchPath("screen.bag");
  vehicle::RecordScenarioBag(sc, clean);
  const LioSequence seq = ReadLioBag(clean);
  ASSERT_GT(seq.scans.size(), 10u);
  ASSERT_FALSE(seq.wheel.empty());
  ASSERT_FALSE(seq.ground_truth.empty());

  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const std::function<void(sensor_msgs::Imu*)> nan_rate = [&](auto* m) {
    m->angular_velocity.z = kNaN;
  };
  const std::function<void(sensor_msgs::Imu*)> huge_force = [](auto* m) {
    m->linear_acceleration.x = 1e300;
  };
  const std::function<void(sensor_msgs::Imu*)> late = [](auto* m) {
    m->header.stamp.sec += 100000;
  };
  const std::function<void(sensor_msgs::PointCloud2*)> point_time = [](auto* m) {
    const float t = 1e6f;
    std::memcpy(m->data.data() + 18, &t, 4);  // the first point's time (bag_layout.h)
  };
  const std::function<void(sensor_msgs::PointCloud2*)> late_cloud = [](auto* m) {
    m->header.stamp.sec += 100000;
  };
  const std::function<void(nav_msgs::Odometry*)> fast = [](auto* m) {
    m->twist.twist.linear.x = 1e300;
  };
  const std::function<void(nav_msgs::Odometry*)> nan_truth = [&](auto* m) {
    m->pose.pose.position.x = kNaN;
  };
  namespace bag = strnav::vehicle::bag;
  const std::string imu = bag::kImuTopic, cloud = bag::kCloudTopic;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {Poisoned(clean, "a.bag", imu, 7, nan_rate),
       imu + ": message 7 at 1000000000.035000 s: angular rate is not finite"},
      {Poisoned(clean, "b.bag", imu, 7, huge_force),
       imu + ": message 7 at 1000000000.035000 s: specific force 1e+300 m/s^2 (at most "
             "1000 m/s^2)"},
      {Poisoned(clean, "c.bag", imu, 7, late),
       imu + ": message 7 at 1000100000.035000 s: stamp 1000100000.035000 s, recorded at "
             "1000000000.035000 s (more than 10 s "
             "apart)"},
      {Poisoned(clean, "d.bag", cloud, 3, point_time),
       cloud + ": message 3 at 1000000000.300000 s: a point's time offset 1e+06 s "
               "(at most 1 s)"},
      {Poisoned(clean, "e.bag", cloud, 3, late_cloud), cloud + ": message 3 at 1000100000"},
      {Poisoned(clean, "f.bag", std::string(bag::kOdomTopic), 4, fast),
       "/odom: message 4 at 1000000000.080000 s: speed 1e+300 m/s (at most 100 m/s)"},
      {Poisoned(clean, "g.bag", std::string(bag::kGroundTruthTopic), 4, nan_truth),
       "/ground_truth: message 4 at 1000000000.040000 s: a coordinate is not finite"}};
  for (const auto& [path, expected] : cases) {
    const std::string e = ErrorOf([&, p = path] { ReadLioBag(p); });
    EXPECT_NE(e.find(path + ": " + expected), std::string::npos) << e;
  }

  const planning::OccupancyGrid map =
      planning::LoadRosMap(std::string(STRNAV_SOURCE_DIR) + "/data/maps/demo.yaml");
  const LocalizerBagRun base = RunLocalizerOnBag(clean, map);
  EXPECT_EQ(base.skipped, 0);
  EXPECT_EQ(base.first_skipped, "");
  const std::function<void(sensor_msgs::LaserScan*)> bad_beams = [&](auto* m) {
    m->angle_increment = static_cast<float>(kNaN);
  };
  const std::function<void(sensor_msgs::LaserScan*)> no_returns = [&](auto* m) {
    for (float& r : m->ranges) r = std::numeric_limits<float>::infinity();  // REP 117
  };
  const std::function<void(nav_msgs::Odometry*)> nan_speed = [&](auto* m) {
    m->twist.twist.linear.x = kNaN;
  };
  std::string path = Poisoned(clean, "h.bag", std::string(bag::kScanTopic), 3, bad_beams);
  path = Poisoned(path, "i.bag", std::string(bag::kScanTopic), 5, no_returns);
  path = Poisoned(path, "j.bag", std::string(bag::kOdomTopic), 6, nan_speed);
  path = Poisoned(path, "k.bag", imu, 7, late);
  path = Poisoned(path, "l.bag", std::string(bag::kGroundTruthTopic), 8, nan_truth);
  const LocalizerBagRun r = RunLocalizerOnBag(path, map);
  EXPECT_EQ(r.skipped, 4);
  EXPECT_EQ(r.first_skipped, "/scan #3: angle_increment is not finite");
  EXPECT_EQ(r.scans, base.scans - 1);  // the scan of no returns is a scan
  EXPECT_EQ(r.odometry, base.odometry - 1);
  EXPECT_EQ(r.imu, base.imu - 1);
  EXPECT_EQ(r.truth.size(), base.truth.size() - 1);
}

}  // namespace
}  // namespace strnav::estimation
