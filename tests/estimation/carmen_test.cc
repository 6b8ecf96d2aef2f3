// CARMEN logs and relations of the Freiburg SLAM benchmark, on the real files and on
// broken copies; the relations metric on raw odometry against docs/benchmarks.md.
#include "strnav/estimation/carmen.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "../planning/data_dir.h"
#include "strnav/estimation/kitti_io.h"
#include "strnav/estimation/metrics.h"
#include "test_files.h"

namespace strnav::estimation {
namespace {

using strnav::testing::ErrorOf;
using strnav::testing::ReadBytes;
using strnav::testing::WriteBytes;

TEST(Carmen, ReadsIntel) {
  STRNAV_REQUIRE_DATA(path, "slam2d/intel.clf.bz2");
  const CarmenLog log = ReadCarmenLog(path);
  ASSERT_EQ(log.scans.size(), 13631u);
  EXPECT_EQ(log.odometry.size(), 26915u);
  EXPECT_EQ(log.other_messages.at("PARAM"), 2);
  EXPECT_EQ(log.scans.front().ranges_m.size(), 180u);
  EXPECT_NEAR(log.scans.front().ranges_m[0], 1.07, 1e-12);
  EXPECT_NEAR(log.scans.front().angle_min_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(log.scans.front().angle_increment_rad, M_PI / 180, 1e-12);
  EXPECT_NEAR(log.odometry.front().pose.theta_rad, -0.002458, 1e-12);
  EXPECT_NEAR(log.odometry.front().ipc_timestamp_s, 976052857.337284, 1e-6);
  EXPECT_NEAR(log.scans.back().ipc_timestamp_s - log.scans.front().ipc_timestamp_s, 2700, 100);
}

TEST(Carmen, ReadsMitCsail) {
  STRNAV_REQUIRE_DATA(path, "slam2d/mit-csail.clf.bz2");
  const CarmenLog log = ReadCarmenLog(path);
  ASSERT_EQ(log.scans.size(), 1988u);
  EXPECT_EQ(log.scans.front().ranges_m.size(), 361u);
  EXPECT_NEAR(log.scans.front().angle_increment_rad, M_PI / 360, 1e-12);
  EXPECT_NEAR(log.scans.front().angle_min_rad + 360 * log.scans.front().angle_increment_rad,
              M_PI / 2, 1e-12);
}

TEST(Carmen, TruncatedBzip2IsAnError) {
  STRNAV_REQUIRE_DATA(path, "slam2d/mit-csail.clf.bz2");
  const std::string bytes = ReadBytes(path);
  const std::string cut = WriteBytes("cut.clf.bz2", bytes.substr(0, bytes.size() / 2));
  const std::string e = ErrorOf([&] { ReadCarmenLog(cut); });
  EXPECT_NE(e.find(cut), std::string::npos) << e;
  EXPECT_NE(e.find("truncated bzip2"), std::string::npos) << e;
}

TEST(Carmen, CorruptBzip2IsAnError) {
  STRNAV_REQUIRE_DATA(path, "slam2d/mit-csail.clf.bz2");
  std::string bytes = ReadBytes(path);
  for (size_t k = 1000; k < 1100; ++k) bytes[k] = static_cast<char>(bytes[k] ^ 0x5a);
  const std::string bad = WriteBytes("corrupt.clf.bz2", bytes);
  const std::string e = ErrorOf([&] { ReadCarmenLog(bad); });
  EXPECT_NE(e.find(bad + ": "), std::string::npos) << e;
}

// The plain text of mit-csail with one line changed or cut.
class CarmenText : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string path = strnav::testing::DataFile("slam2d/mit-csail.clf.bz2");
    if (path.empty()) GTEST_FAIL() << "missing data file slam2d/mit-csail.clf.bz2";
    const CarmenLog log = ReadCarmenLog(path);
    scans_ = log.scans.size();
    plain_ = WriteBytes("plain.clf", "");
    std::string cmd = "bzcat '" + path + "' > '" + plain_ + "'";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    text_ = ReadBytes(plain_);
  }
  // 1-based number of the line where `needle` first starts a line, and its offset.
  std::pair<int, size_t> LineOf(const std::string& needle) const {
    size_t at = text_.find("\n" + needle) + 1;
    return {static_cast<int>(std::count(text_.begin(), text_.begin() + at, '\n')) + 1, at};
  }
  std::string text_, plain_;
  size_t scans_ = 0;
};

TEST_F(CarmenText, PlainCopyReadsTheSame) { EXPECT_EQ(ReadCarmenLog(plain_).scans.size(), scans_); }

TEST_F(CarmenText, BadNumberNamesLineAndField) {
  auto [line, at] = LineOf("FLASER");
  std::string bad = text_;
  const size_t field = bad.find(' ', bad.find(' ', at) + 1) + 1;  // the first range
  bad.insert(field, "x");
  const std::string p = WriteBytes("bad_number.clf", bad);
  const std::string e = ErrorOf([&] { ReadCarmenLog(p); });
  EXPECT_NE(e.find(p + ":" + std::to_string(line) + ":"), std::string::npos) << e;
  EXPECT_NE(e.find("'range'"), std::string::npos) << e;
}

TEST_F(CarmenText, TruncatedLastLineIsAnError) {
  // Cut in the middle of the last FLASER line.
  const size_t last = text_.rfind("\nFLASER") + 1;
  const std::string cut = text_.substr(0, last + 200);
  const int line = static_cast<int>(std::count(cut.begin(), cut.end(), '\n')) + 1;
  const std::string p = WriteBytes("truncated.clf", cut);
  const std::string e = ErrorOf([&] { ReadCarmenLog(p); });
  EXPECT_NE(e.find(p + ":" + std::to_string(line) + ": expected 372 fields"), std::string::npos)
      << e;
}

TEST(Carmen, SmallLogAndOdomWithMissingField) {
  const std::string good =
      "# a small log\nODOM 1 2 0.5 0.1 0.2 0 100.0 nohost 100.5\n"
      "FLASER 4 1 2 3 4 1 2 0.5 1 2 0.5 100.1 nohost 100.6\nRAWLASER1 x\n";
  const CarmenLog log = ReadCarmenLog(WriteBytes("small.clf", good));
  ASSERT_EQ(log.odometry.size(), 1u);
  ASSERT_EQ(log.scans.size(), 1u);
  EXPECT_DOUBLE_EQ(log.odometry[0].rv_radps, 0.2);
  EXPECT_DOUBLE_EQ(log.odometry[0].logger_timestamp_s, 100.5);
  EXPECT_DOUBLE_EQ(log.scans[0].ranges_m[3], 4.0);
  EXPECT_DOUBLE_EQ(log.scans[0].angle_increment_rad, M_PI / 4);
  EXPECT_DOUBLE_EQ(log.scans[0].ipc_timestamp_s, 100.1);
  EXPECT_EQ(log.other_messages.at("RAWLASER1"), 1);
  const std::string p = WriteBytes("odom.clf", good + "ODOM 2 0.5 0.1 0.2 0 100.2 nohost 100.7\n");
  const std::string e = ErrorOf([&] { ReadCarmenLog(p); });
  EXPECT_NE(e.find(p + ":5: expected 10 fields (ODOM"), std::string::npos) << e;
  const std::string q = WriteBytes("odom_nan.clf", "ODOM 1 nan 0.5 0.1 0.2 0 100.0 nohost 100.5\n");
  EXPECT_NE(ErrorOf([&] { ReadCarmenLog(q); }).find(q + ":1: field 'y' is not finite"),
            std::string::npos);
}

TEST(Carmen, NotALogIsAnError) {
  const std::string p = WriteBytes("empty.clf", "# nothing\nPARAM a b c\n");
  EXPECT_NE(ErrorOf([&] { ReadCarmenLog(p); }).find("no ODOM or FLASER"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ReadCarmenLog("/nonexistent/x.clf"); }).find("/nonexistent/x.clf"),
            std::string::npos);
}

TEST(Relations, ReadsAndRejectsBadLines) {
  STRNAV_REQUIRE_DATA(path, "slam2d/intel.relations");
  const std::vector<Relation> rel = ReadRelations(path);
  ASSERT_GT(rel.size(), 1000u);
  EXPECT_NEAR(rel[0].t1_s, 976052905.167303, 1e-6);
  EXPECT_NEAR(rel[0].T_1_2.translation().x(), -0.056990, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(rel[0].T_1_2.linear()).angle(), 1.682210, 1e-9);
  const std::string p = WriteBytes("bad.relations", "1 2 0 0 0 0 0 0\n1 2 0 0 0 0 0\n");
  const std::string e = ErrorOf([&] { ReadRelations(p); });
  EXPECT_NE(e.find(p + ":2: expected 8 fields"), std::string::npos) << e;
  const std::string far = WriteBytes("far.relations", "1 2 0 0 0 0 0 0\n1 2 0 1e300 0 0 0 0\n");
  const std::string f = ErrorOf([&] { ReadRelations(far); });
  EXPECT_NE(f.find(far + ":2: field 'y' 1e+300 is not within +-1e+07"), std::string::npos) << f;
  const std::string spin = WriteBytes("spin.relations", "1 2 0 0 0 0 0 1e9\n");
  const std::string g = ErrorOf([&] { ReadRelations(spin); });
  EXPECT_NE(g.find(spin + ":1: field 'yaw' 1e+09 is not within"), std::string::npos) << g;
}

struct RawOdometryCase {
  const char* log;
  double t_mean, t_std, r_mean, r_std;
};

// docs/benchmarks.md, B5: raw odometry, Intel 7.37 +- 14.35 m and 39.2 deg mean; MIT-CSAIL
// 1.68 +- 5.29 m and 5.1 deg. The figures are printed with 2-3 digits.
void ExpectRawOdometryScore(const RawOdometryCase& c) {
  const std::string base = std::string("slam2d/") + c.log;
  STRNAV_REQUIRE_DATA(log_path, base + ".clf.bz2");
  STRNAV_REQUIRE_DATA(rel_path, base + ".relations");
  const std::vector<Relation> rel = ReadRelations(rel_path);
  const RelationsResult r = EvaluateRelations(rel, ScanOdometryTrajectory(ReadCarmenLog(log_path)));
  EXPECT_EQ(r.relations, static_cast<int>(rel.size()));
  EXPECT_EQ(r.unmatched, 0);
  EXPECT_NEAR(r.translation_m.mean, c.t_mean, 0.006);
  EXPECT_NEAR(r.translation_m.std, c.t_std, 0.006);
  EXPECT_NEAR(r.rotation_deg.mean, c.r_mean, 0.06);
  ::testing::Test::RecordProperty("rotation_std_deg", std::to_string(r.rotation_deg.std));
}

TEST(RelationsMetric, IntelRawOdometry) { ExpectRawOdometryScore({"intel", 7.37, 14.35, 39.2, 0}); }
TEST(RelationsMetric, MitCsailRawOdometry) {
  ExpectRawOdometryScore({"mit-csail", 1.68, 5.29, 5.1, 0});
}

TEST(RelationsMetric, ExactEstimateScoresZeroAndMissingPosesAreNamed) {
  // Three poses on a circle; relations made from them.
  std::vector<StampedPose> est;
  std::vector<Relation> rel;
  for (int k = 0; k < 3; ++k) {
    StampedPose p;
    p.t_s = k;
    p.position = Eigen::Vector3d(std::cos(k), std::sin(k), 0);
    p.orientation = Eigen::AngleAxisd(k + M_PI / 2, Eigen::Vector3d::UnitZ());
    est.push_back(p);
  }
  for (int k = 0; k < 2; ++k) {
    Relation r;
    r.t1_s = k;
    r.t2_s = k + 1;
    r.line = k + 1;
    r.T_1_2 = ToIsometry(est[k]).inverse() * ToIsometry(est[k + 1]);
    rel.push_back(r);
  }
  const RelationsResult r = EvaluateRelations(rel, est);
  EXPECT_EQ(r.relations, 2);
  EXPECT_NEAR(r.translation_m.max, 0.0, 1e-12);
  EXPECT_NEAR(r.rotation_deg.max, 0.0, 1e-6);
  rel[1].t2_s = 2.5;
  EXPECT_NE(ErrorOf([&] { EvaluateRelations(rel, est); }).find("relation at line 2"),
            std::string::npos);
  RelationsOptions o;
  o.skip_unmatched = true;
  EXPECT_EQ(EvaluateRelations(rel, est, o).unmatched, 1);
}

}  // namespace
}  // namespace strnav::estimation
