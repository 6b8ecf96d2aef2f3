#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <tuple>

#include <gtest/gtest.h>

#include "../common/temp_files.h"
#include "strnav/estimation/kitti_io.h"
#include "strnav/estimation/tum_io.h"

namespace strnav::estimation {
namespace {

namespace fs = std::filesystem;

fs::path TempFile(const std::string& name, const std::string& content) {
  const fs::path p = fs::temp_directory_path() / ("strnav_tum_" + name);
  std::ofstream(p) << content;
  return p;
}

std::string ErrorOf(const fs::path& p) {
  try {
    ReadTum(p.string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Tum, WriteThenReadRoundTrip) {
  std::vector<StampedPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].t_s = 10.0 + 0.1 * i;
    poses[i].position = Eigen::Vector3d(i, -2.0 * i, 0.5);
    poses[i].orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d::UnitZ()));
  }
  const fs::path p = fs::temp_directory_path() / "strnav_tum_roundtrip.txt";
  WriteTum(p.string(), poses);
  EXPECT_EQ(strnav::testing::TempFilesBeside(p), 0);
  const auto back = ReadTum(p.string());
  ASSERT_EQ(back.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(back[i].t_s, poses[i].t_s, 1e-9);
    EXPECT_LT((back[i].position - poses[i].position).norm(), 1e-8);
    EXPECT_LT(back[i].orientation.angularDistance(poses[i].orientation), 1e-8);
  }
  fs::remove(p);
}

TEST(Tum, CommentsAndBlankLinesAreSkipped) {
  const fs::path p = TempFile("comments.txt", "# t x y z qx qy qz qw\n\n1 0 0 0 0 0 0 1\n");
  EXPECT_EQ(ReadTum(p.string()).size(), 1u);
}

TEST(Tum, BadInputNamesFileAndLine) {
  EXPECT_NE(ErrorOf("/nonexistent/strnav.tum").find("cannot open"), std::string::npos);
  const fs::path shortline = TempFile("short.txt", "1 0 0 0 0 0 0 1\n2 0 0 0 0 0\n");
  EXPECT_NE(ErrorOf(shortline).find(":2: expected 8 numbers"), std::string::npos)
      << ErrorOf(shortline);
  const fs::path nan = TempFile("nan.txt", "1 0 nan 0 0 0 0 1\n");
  EXPECT_NE(ErrorOf(nan).find(":1: non-finite"), std::string::npos) << ErrorOf(nan);
  const fs::path quat = TempFile("quat.txt", "1 0 0 0 0 0 0 2\n");
  EXPECT_NE(ErrorOf(quat).find("quaternion norm"), std::string::npos);
  const fs::path back = TempFile("back.txt", "2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  EXPECT_NE(ErrorOf(back).find(":2: time goes backwards"), std::string::npos);
  const fs::path extra = TempFile("extra.txt", "1 0 0 0 0 0 0 1 9\n");
  EXPECT_NE(ErrorOf(extra).find("more than 8"), std::string::npos);
  // Finite but absurd: a coordinate of 1e300 m made the RPE inf with exit 0.
  const fs::path far = TempFile("far.txt", "1 0 0 0 0 0 0 1\n2 0 -1e300 0 0 0 0 1\n");
  EXPECT_NE(ErrorOf(far).find(":2: y -1e+300 m is not within +-1e+07 m"), std::string::npos)
      << ErrorOf(far);
  const fs::path late = TempFile("late.txt", "1e300 0 0 0 0 0 0 1\n");
  EXPECT_NE(ErrorOf(late).find(":1: time 1e+300 s is not within +-1e+10 s"), std::string::npos)
      << ErrorOf(late);
}

// EuRoC's ground-truth CSV: the same checks as TUM, each naming the file and line.
TEST(Tum, EurocCsvBadLinesNameFileAndLine) {
  auto error = [](const char* name, const std::string& text) {
    const fs::path p = TempFile(name, "#timestamp,p_x,p_y,p_z,q_w,q_x,q_y,q_z\n" + text);
    try {
      ReadEurocCsv(p.string());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string ok = "1000000000,0,0,0,1,0,0,0\n";
  EXPECT_EQ(error("ok.csv", ok), "");
  for (const auto& [name, line, expected] :
       {std::tuple{"short.csv", "2000000000,0,0,0,1,0,0", ":3: expected at least 8 columns"},
        std::tuple{"nan.csv", "2000000000,0,nan,0,1,0,0,0", ":3: non-finite value in column 3"},
        std::tuple{"word.csv", "2000000000,0,x,0,1,0,0,0", ":3: column 3 is not a number: 'x'"},
        std::tuple{"far.csv", "2000000000,0,0,3e7,1,0,0,0", ":3: z 3e+07 m is not within"},
        std::tuple{"quat.csv", "2000000000,0,0,0,2,0,0,0", ":3: quaternion norm"},
        std::tuple{"back.csv", "500000000,0,0,0,1,0,0,0", ":3: time goes backwards"},
        std::tuple{"stamp.csv", "-5,0,0,0,1,0,0,0", ":3: timestamp '-5' is not a non-negative"}}) {
    const std::string e = error(name, ok + line + "\n");
    EXPECT_NE(e.find(std::string(name) + expected), std::string::npos) << e;
  }
}

TEST(Tum, KittiPosesAndTimesHaveTheSameBounds) {
  auto error = [](const char* name, const std::string& text, bool times) {
    const fs::path p = TempFile(name, text);
    try {
      if (times) {
        ReadKittiTimes(p.string());
      } else {
        ReadKittiPoses(p.string());
      }
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("k.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 2e7\n", false)
                .find(":2: z 2e+07 m is not within +-1e+07 m"),
            std::string::npos);
  EXPECT_EQ(error("k_ok.txt", "1 0 0 5 0 1 0 0 0 0 1 -9e6\n", false), "");
  EXPECT_NE(error("t.txt", "0\n0.1\n1e11\n", true).find(":3: time 1e+11 s is not within"),
            std::string::npos);
  EXPECT_NE(error("t_nan.txt", "0\nnan\n", true).find(":2: field 'time' is not finite"),
            std::string::npos);
}

TEST(Tum, RealKittiTimesFileIsNotTum) {
  // The KITTI times file has one number per line: the reader must refuse it, naming line 1.
  const char* dir = std::getenv("STRNAV_DATA_DIR");
  const fs::path times =
      fs::path(dir ? dir : STRNAV_SOURCE_DIR "/data") / "kitti_poses" / "00_times.txt";
  if (!fs::exists(times)) GTEST_FAIL() << "missing data file " << times;
  EXPECT_NE(ErrorOf(times).find(":1: expected 8 numbers"), std::string::npos);
}

}  // namespace
}  // namespace strnav::estimation
