// The ROS1 bag reader on robot_localization's test1.bag, on a bag written by the
// simulator's BagRecorder (the layout of bag_layout.h), and on broken copies.
#include "strnav/estimation/bag_reader.h"

#include <gtest/gtest.h>

#include <cmath>

#include "../planning/data_dir.h"
#include "strnav/vehicle/bag_layout.h"
#include "strnav/vehicle/bag_recorder.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using strnav::testing::ErrorOf;
using strnav::testing::ReadBytes;
using strnav::testing::WriteBytes;
namespace bag = strnav::vehicle::bag;

constexpr const char* kBag1 = "odom_imu/robot_localization/test1.bag";
constexpr const char* kOdom = "/husky_velocity_controller/odom";

TEST(BagReader, RobotLocalizationBag1) {
  STRNAV_REQUIRE_DATA(path, kBag1);
  const BagReader r(path);
  EXPECT_EQ(r.topics().at("/imu/data").type, "sensor_msgs/Imu");
  EXPECT_EQ(r.topics().at("/imu/data").messages, 11865);
  EXPECT_EQ(r.topics().at(kOdom).messages, 3952);
  EXPECT_EQ(r.topics().at("/fix").messages, 989);
  EXPECT_NEAR(r.end_s() - r.begin_s(), 395.0, 1.0);

  const std::vector<msg::Imu> imu = r.ReadImu("/imu/data");
  ASSERT_EQ(imu.size(), 11865u);
  // At rest at the start: the specific force is gravity.
  EXPECT_NEAR(imu.front().linear_acceleration_mps2.norm(), 9.81, 0.3);
  EXPECT_TRUE(imu.front().has_orientation);
  EXPECT_NEAR(imu.front().orientation.norm(), 1.0, 1e-9);
  EXPECT_EQ(imu.front().header.frame_id, "imu_link");
  std::vector<double> recorded;
  const size_t read = r.ReadImu("/imu/data", &recorded).size();
  ASSERT_EQ(recorded.size(), read);
  for (size_t k = 1; k < recorded.size(); ++k) ASSERT_GE(recorded[k], recorded[k - 1]) << k;
  EXPECT_NEAR(recorded.front(), imu.front().header.stamp_s, 0.1);

  const std::vector<msg::Odometry> odom = r.ReadOdometry(kOdom);
  ASSERT_EQ(odom.size(), 3952u);
  EXPECT_EQ(odom.front().child_frame_id, "base_link");
  double max_speed = 0.0;
  for (const msg::Odometry& o : odom) max_speed = std::max(max_speed, o.linear_velocity_mps.norm());
  EXPECT_GT(max_speed, 0.5);  // a Husky driving around a parking lot
  EXPECT_LT(max_speed, 3.0);
  EXPECT_GT(odom.front().twist_covariance(0, 0), 0.0);

  const std::vector<msg::GpsFix> fix = r.ReadNavSatFix("/fix");
  ASSERT_EQ(fix.size(), 989u);
  EXPECT_GT(std::abs(fix.back().latitude_deg), 1.0);
  EXPECT_LE(std::abs(fix.back().latitude_deg), 90.0);
}

TEST(BagReader, MissingTopicAndWrongTypeAreNamed) {
  STRNAV_REQUIRE_DATA(path, kBag1);
  const BagReader r(path);
  std::string e = ErrorOf([&] { r.ReadImu("/imu/raw"); });
  EXPECT_NE(e.find(path + ": topic '/imu/raw' is not in the bag"), std::string::npos) << e;
  EXPECT_NE(e.find("/fix (sensor_msgs/NavSatFix)"), std::string::npos) << e;
  e = ErrorOf([&] { r.ReadOdometry("/imu/data"); });
  EXPECT_NE(e.find("topic '/imu/data' has type sensor_msgs/Imu, expected nav_msgs/Odometry"),
            std::string::npos)
      << e;
}

TEST(BagReader, BrokenBagsAreErrors) {
  STRNAV_REQUIRE_DATA(path, kBag1);
  const std::string bytes = ReadBytes(path);
  const std::string cut = WriteBytes("cut.bag", bytes.substr(0, bytes.size() / 2));
  std::string e = ErrorOf([&] { BagReader r(cut); });
  EXPECT_NE(e.find(cut + ": cannot read the bag"), std::string::npos) << e;
  const std::string junk = WriteBytes("junk.bag", "not a bag at all\n");
  e = ErrorOf([&] { BagReader r(junk); });
  EXPECT_NE(e.find(junk + ": cannot read the bag"), std::string::npos) << e;
  e = ErrorOf([] { BagReader r("/nonexistent/a.bag"); });
  EXPECT_NE(e.find("/nonexistent/a.bag"), std::string::npos) << e;
}

// Messages with known values through the simulator's recorder, read back.
// One corrupted 32-bit length (the bag header's or a chunk's header_len, a chunk's
// data_len or its uncompressed size) is an error naming the offset, not an abort on a
// 4 GiB allocation inside librosbag.
TEST(BagReader, CorruptLengthsAreErrorsNotAborts) {
  STRNAV_REQUIRE_DATA(path, "odom_imu/robot_localization/test1.bag");
  const std::string good = ReadBytes(path);
  auto le32 = [&good](size_t at) {
    uint32_t v = 0;
    for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(good[at + b]);
    return v;
  };
  const size_t bag_header = 13;  // after "#ROSBAG V2.0\n"
  const size_t bag_data = bag_header + 4 + le32(bag_header);
  const size_t chunk = bag_data + 4 + le32(bag_data);  // the first record after the header
  const size_t chunk_data = chunk + 4 + le32(chunk);
  const size_t size_field = good.find("size=", chunk) + 5;
  ASSERT_LT(size_field, chunk_data);
  for (const size_t at : {bag_header, chunk, chunk_data, size_field}) {
    std::string bad = good;
    for (int b = 0; b < 4; ++b) bad[at + b] = static_cast<char>(b < 3 ? 0xf0 : 0x7f);
    const std::string e = ErrorOf([&] { BagReader r(WriteBytes("corrupt.bag", bad)); });
    EXPECT_NE(e.find("corrupt or truncated bag"), std::string::npos) << at << ": " << e;
  }
  // A bag cut in the middle of a record.
  const std::string e =
      ErrorOf([&] { BagReader r(WriteBytes("cut.bag", good.substr(0, chunk_data + 100))); });
  EXPECT_NE(e.find("cut.bag"), std::string::npos) << e;
}

// A bag of five IMU messages written by the simulator's recorder (one uncompressed chunk).
std::string FiveImuMessages(const std::string& name) {
  const std::string path = strnav::testing::ScratchPath(name);
  vehicle::SensorSuite sensors;
  sensors.imu.enabled = true;
  vehicle::BagRecorder rec(path, sensors);
  for (int k = 0; k < 5; ++k) {
    msg::Imu imu;
    imu.header = {0.1 * k, bag::kImuFrame};
    rec.OnImu(imu);
  }
  rec.Close();
  return path;
}

// Found by the bag fuzzer: a message record whose header_len runs past its
// (uncompressed) chunk made librosbag parse the header beyond its buffer (ASan:
// heap-buffer-overflow). The structure pre-walk refuses it, naming the offset.
TEST(BagReader, ARecordRunningPastItsChunkIsAnError) {
  const std::string path = FiveImuMessages("chunked.bag");
  const std::string good = ReadBytes(path);
  ASSERT_NE(good.find("compression=none"), std::string::npos);
  auto le32 = [&good](size_t at) {
    uint32_t v = 0;
    for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(good[at + b]);
    return v;
  };
  // The records: the bag header, then the first chunk; its data holds the records.
  const size_t bag_header = 13;
  const size_t chunk =
      bag_header + 4 + le32(bag_header) + 4 + le32(bag_header + 4 + le32(bag_header));
  const size_t inner = chunk + 4 + le32(chunk) + 4;  // the chunk's first record
  ASSERT_LT(inner + 4, good.size());
  std::string bad = good;
  for (int b = 0; b < 4; ++b) bad[inner + b] = static_cast<char>(b < 3 ? 0xf0 : 0x00);
  const std::string e = ErrorOf([&] { BagReader r(WriteBytes("inner.bag", bad)); });
  EXPECT_NE(e.find("in a chunk"), std::string::npos) << e;
  EXPECT_NE(e.find("inner.bag"), std::string::npos) << e;
}

// Found by the bag fuzzer: an index entry (op 0x04) whose offset into its chunk had a
// flipped bit made librosbag read a message header 512 MiB past its chunk's buffer (ASan:
// SEGV); a chunk info (op 0x06) may point anywhere too. Offsets must be where a message
// (or the connection records before one) starts, chunk_pos where a chunk starts.
TEST(BagReader, IndexOffsetsOutsideTheirChunkAreErrors) {
  const std::string path = FiveImuMessages("indexed.bag");
  const std::string good = ReadBytes(path);
  auto le32 = [&good](size_t at) {
    uint32_t v = 0;
    for (int b = 3; b >= 0; --b) v = (v << 8) | static_cast<unsigned char>(good[at + b]);
    return v;
  };
  // The records in file order: their offsets and ops.
  size_t index_data = 0, chunk_info = 0;
  for (size_t at = 13; at < good.size();) {
    const uint32_t hl = le32(at);
    const std::string header = good.substr(at + 4, hl);
    const size_t op = header.find(std::string("op=") + '\x04');
    if (op != std::string::npos && index_data == 0) index_data = at;
    if (header.find(std::string("op=") + '\x06') != std::string::npos && chunk_info == 0)
      chunk_info = at;
    at += 8 + hl + le32(at + 4 + hl);
  }
  ASSERT_GT(index_data, 0u);
  ASSERT_GT(chunk_info, 0u);
  std::string bad = good;
  const size_t entry_offset = index_data + 4 + le32(index_data) + 4 + 8;  // entry 0's offset
  bad[entry_offset + 3] = static_cast<char>(bad[entry_offset + 3] ^ 0x20);
  std::string e = ErrorOf([&] { BagReader r(WriteBytes("index.bag", bad)); });
  EXPECT_NE(
      e.find("index entry 0 points at byte " + std::to_string(le32(entry_offset) ^ (0x20u << 24)) +
             " of its chunk, where no message starts"),
      std::string::npos)
      << e;
  bad = good;
  const size_t chunk_pos = good.find("chunk_pos=", chunk_info) + 10;
  bad[chunk_pos] = static_cast<char>(bad[chunk_pos] + 1);
  e = ErrorOf([&] { BagReader r(WriteBytes("info.bag", bad)); });
  EXPECT_NE(e.find("is not where a chunk starts"), std::string::npos) << e;
}

// A uint32 in little-endian bytes, and a string as ROS serializes it (its length first).
std::string Le32(uint32_t v) {
  std::string b(4, '\0');
  for (int k = 0; k < 4; ++k) b[static_cast<size_t>(k)] = static_cast<char>((v >> (8 * k)) & 0xff);
  return b;
}
std::string Serialized(const std::string& s) { return Le32(static_cast<uint32_t>(s.size())) + s; }

// Where `pattern` occurs in `bytes`, once.
size_t FindOnce(const std::string& bytes, const std::string& pattern) {
  const size_t at = bytes.find(pattern);
  EXPECT_NE(at, std::string::npos);
  EXPECT_EQ(bytes.find(pattern, at + 1), std::string::npos);
  return at;
}

// Found by the bag fuzzer: a TFMessage whose transforms[] count was about 4e9 made
// librosbag's deserializer resize its vector to that count (ASan: out of memory asking for
// hundreds of GB); a smaller count (1e7) allocates gigabytes before the stream overrun is
// noticed. Every message is checked against its wire layout before it is deserialized:
// a count or string length beyond the message's bytes is an error naming the bag, the
// topic, the message and the field, and nothing of that size is allocated.
TEST(BagReader, LengthPrefixesBeyondTheMessageAreErrorsNamingTheField) {
  const std::string path = strnav::testing::ScratchPath("lengths.bag");
  const std::string scan_frame = "scan_frame_under_test";
  {
    vehicle::SensorSuite sensors;
    sensors.imu.enabled = true;  // /tf_static: one transform, base -> imu
    vehicle::BagRecorder rec(path, sensors);
    msg::LaserScan scan;
    scan.header = {0.2, scan_frame};
    scan.ranges_m = {1.0f, 2.0f, 3.0f, 4.0f, 5.0f};
    rec.OnScan(scan);
    rec.Close();
  }
  const std::string good = ReadBytes(path);
  {
    const BagReader r(path);  // the bag as written reads
    ASSERT_EQ(r.ReadTransforms(bag::kTfStaticTopic).size(), 1u);
    ASSERT_EQ(r.ReadLaserScans(bag::kScanTopic).at(0).ranges_m.size(), 5u);
  }
  auto with = [&good](size_t at, uint32_t v) {
    std::string bad = good;
    bad.replace(at, 4, Le32(v));
    return bad;
  };
  // TFMessage: transforms count, then the header (seq, stamp, frame_id), child_frame_id.
  const size_t tf_frames = FindOnce(good, Serialized(bag::kBaseFrame) + Serialized(bag::kImuFrame));
  const size_t transforms = tf_frames - 12 - 4;
  ASSERT_EQ(good.substr(transforms, 4), Le32(1));
  std::string bad = WriteBytes("tf_count.bag", with(transforms, 0xFFFFFFF0u));
  std::string e = ErrorOf([&] { BagReader(bad).ReadTransforms(bag::kTfStaticTopic); });
  EXPECT_NE(e.find(bad + ": topic '" + bag::kTfStaticTopic + "', message 0: recorded at "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("field 'transforms' holds 4294967280 elements"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { BagReader(bad).Mount(bag::kImuFrame); }).find("field 'transforms'"),
            std::string::npos);
  // The same count inside the element: its frame_id of 4e9 bytes.
  e = ErrorOf([&] {
    BagReader(WriteBytes("tf_frame.bag", with(tf_frames, 4000000000u)))
        .ReadTransforms(bag::kTfStaticTopic);
  });
  EXPECT_NE(e.find("field 'transforms[0].header.frame_id' holds a string of 4000000000 bytes"),
            std::string::npos)
      << e;

  // LaserScan: header (frame_id), 7 float32, then the ranges count.
  const size_t scan_frame_at = FindOnce(good, Serialized(scan_frame));
  const size_t ranges = scan_frame_at + 4 + scan_frame.size() + 7 * 4;
  ASSERT_EQ(good.substr(ranges, 4), Le32(5));
  bad = WriteBytes("scan_ranges.bag", with(ranges, 100000000u));
  e = ErrorOf([&] { BagReader(bad).ReadLaserScans(bag::kScanTopic); });
  EXPECT_NE(e.find(bad + ": topic '" + bag::kScanTopic + "', message 0"), std::string::npos) << e;
  EXPECT_NE(e.find("field 'ranges' holds 100000000 elements of 4 bytes"), std::string::npos) << e;
  bad = WriteBytes("scan_frame.bag", with(scan_frame_at, 4000000000u));
  e = ErrorOf([&] { BagReader(bad).ReadLaserScans(bag::kScanTopic); });
  EXPECT_NE(e.find("field 'header.frame_id' holds a string of 4000000000 bytes"), std::string::npos)
      << e;
  // A count below the data (ranges 4 of 5): the fifth range (5.0f) is read as the
  // intensities count, more than the bytes left hold.
  e = ErrorOf([&] {
    BagReader(WriteBytes("scan_short.bag", with(ranges, 4))).ReadLaserScans(bag::kScanTopic);
  });
  EXPECT_NE(e.find("field 'intensities' holds 1084227584 elements"), std::string::npos) << e;
  // The fifth range zero as well (an empty intensities): the fields end 4 bytes before
  // the message does.
  std::string shorter = with(ranges, 4);
  shorter.replace(ranges + 4 + 4 * 4, 4, Le32(0));
  e = ErrorOf(
      [&] { BagReader(WriteBytes("scan_over.bag", shorter)).ReadLaserScans(bag::kScanTopic); });
  EXPECT_NE(e.find("4 bytes follow the last field of sensor_msgs/LaserScan"), std::string::npos)
      << e;
}

TEST(BagReader, ReadsTheSimulatorLayout) {
  vehicle::SensorSuite sensors;
  sensors.imu.enabled = true;
  sensors.imu.mount.z_m = 0.3;
  sensors.lidar_2d.enabled = true;
  sensors.lidar_3d.enabled = true;
  sensors.lidar_3d.mount.x_m = 0.5;
  sensors.lidar_3d.mount.yaw_rad = 0.25;
  sensors.gps.enabled = true;
  const std::string path = strnav::testing::ScratchPath("sim.bag");
  {
    vehicle::BagRecorder rec(path, sensors);
    for (int k = 0; k < 5; ++k) {
      const double t = 0.1 * k;
      msg::Imu imu;
      imu.header = {t, bag::kImuFrame};
      imu.angular_velocity_radps = Eigen::Vector3d(0.0, 0.0, 0.1 * k);
      imu.linear_acceleration_mps2 = Eigen::Vector3d(0.5, 0.0, 9.81);
      rec.OnImu(imu);
      vehicle::EncoderMsg enc;
      enc.t_s = t;
      enc.speed_mps = 1.0;
      msg::Odometry odom;
      odom.header = {t, bag::kOdomFrame};
      odom.child_frame_id = bag::kBaseFrame;
      odom.T_frame_child = msg::PlanarPose(0.1 * k, 0.0, 0.05 * k);
      odom.linear_velocity_mps.x() = 1.0;
      odom.angular_velocity_radps.z() = 0.5;
      rec.OnEncoders(enc, odom);
    }
    msg::LaserScan scan;
    scan.header = {0.2, bag::kLaserFrame};
    scan.angle_min_rad = -1.0;
    scan.angle_increment_rad = 0.5;
    scan.angle_max_rad = 1.0;
    scan.time_increment_s = 1e-3;
    scan.range_max_m = 30.0;
    scan.ranges_m = {1.0f, 2.0f, std::numeric_limits<float>::infinity(), 4.0f, 5.0f};
    rec.OnScan(scan);
    msg::PointCloud cloud;
    cloud.header = {0.1, bag::kLidarFrame};
    for (int k = 0; k < 100; ++k) {
      msg::CloudPoint p;
      p.x_m = static_cast<float>(k);
      p.y_m = -1.0f;
      p.z_m = 0.5f;
      p.intensity = 0.25f;
      p.ring = static_cast<std::uint16_t>(k % 16);
      p.time_s = 0.001f * static_cast<float>(k);
      cloud.points.push_back(p);
    }
    rec.OnCloud(cloud, 0.2);
    msg::GpsFix gps;
    gps.header = {0.3, bag::kGpsFrame};
    gps.latitude_deg = 49.0;
    gps.longitude_deg = 8.4;
    gps.position_covariance_m2.diagonal() << 4.0, 4.0, 9.0;
    gps.position_covariance_type = 2;
    rec.OnGps(gps);
    rec.Close();
  }
  const BagReader r(path);
  const std::vector<msg::Imu> imu = r.ReadImu(bag::kImuTopic);
  ASSERT_EQ(imu.size(), 5u);
  EXPECT_FALSE(imu[0].has_orientation);
  EXPECT_NEAR(imu[3].header.stamp_s, bag::kEpochS + 0.3, 1e-6);
  EXPECT_NEAR(imu[3].angular_velocity_radps.z(), 0.3, 1e-12);
  EXPECT_EQ(imu[3].header.frame_id, bag::kImuFrame);

  const std::vector<msg::Odometry> odom = r.ReadOdometry(bag::kOdomTopic);
  ASSERT_EQ(odom.size(), 5u);
  EXPECT_EQ(odom[4].header.frame_id, bag::kOdomFrame);
  EXPECT_NEAR(odom[4].T_frame_child.translation().x(), 0.4, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(odom[4].T_frame_child.linear()).angle(), 0.2, 1e-9);

  const std::vector<msg::Transform> tf = r.ReadTransforms(bag::kTfTopic);
  ASSERT_EQ(tf.size(), 5u);
  EXPECT_EQ(tf[2].child_frame_id, bag::kBaseFrame);
  const std::vector<msg::Transform> tf_static = r.ReadTransforms(bag::kTfStaticTopic);
  ASSERT_EQ(tf_static.size(), 4u);  // imu, laser, lidar, gps
  bool lidar_seen = false;
  for (const msg::Transform& t : tf_static) {
    EXPECT_EQ(t.header.frame_id, bag::kBaseFrame);
    if (t.child_frame_id != bag::kLidarFrame) continue;
    lidar_seen = true;
    EXPECT_NEAR(t.T_parent_child.translation().x(), 0.5, 1e-12);
    EXPECT_NEAR(Eigen::AngleAxisd(t.T_parent_child.linear()).angle(), 0.25, 1e-9);
  }
  EXPECT_TRUE(lidar_seen);

  const std::vector<msg::LaserScan> scans = r.ReadLaserScans(bag::kScanTopic);
  ASSERT_EQ(scans.size(), 1u);
  ASSERT_EQ(scans[0].ranges_m.size(), 5u);
  EXPECT_TRUE(std::isinf(scans[0].ranges_m[2]));
  EXPECT_NEAR(scans[0].angle_max_rad, 1.0, 1e-6);
  EXPECT_NEAR(scans[0].time_increment_s, 1e-3, 1e-9);

  std::vector<double> cloud_recorded;
  const std::vector<msg::PointCloud> clouds = r.ReadPointClouds(bag::kCloudTopic, &cloud_recorded);
  ASSERT_EQ(clouds.size(), 1u);
  const msg::PointCloud& c = clouds[0];
  EXPECT_TRUE(c.has_time && c.has_ring && c.has_intensity);
  EXPECT_NEAR(c.header.stamp_s, bag::kEpochS + 0.1, 1e-6);  // stamped at the start
  ASSERT_EQ(cloud_recorded.size(), 1u);
  EXPECT_NEAR(cloud_recorded[0], bag::kEpochS + 0.2, 1e-6);  // recorded at the end
  ASSERT_EQ(c.points.size(), 100u);
  EXPECT_FLOAT_EQ(c.points[42].x_m, 42.0f);
  EXPECT_FLOAT_EQ(c.points[42].z_m, 0.5f);
  EXPECT_FLOAT_EQ(c.points[42].intensity, 0.25f);
  EXPECT_EQ(c.points[42].ring, 42 % 16);
  EXPECT_FLOAT_EQ(c.points[42].time_s, 0.042f);

  const std::vector<msg::GpsFix> gps = r.ReadNavSatFix(bag::kGpsTopic);
  ASSERT_EQ(gps.size(), 1u);
  EXPECT_DOUBLE_EQ(gps[0].latitude_deg, 49.0);
  EXPECT_DOUBLE_EQ(gps[0].position_covariance_m2(0, 0), 4.0);
  EXPECT_DOUBLE_EQ(gps[0].position_covariance_m2(2, 2), 9.0);
  EXPECT_NE(
      ErrorOf([&] { r.ReadPoses(bag::kGpsTopic); }).find("expected geometry_msgs/PoseStamped"),
      std::string::npos);
}

}  // namespace
}  // namespace strnav::estimation
