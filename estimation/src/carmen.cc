#include "strnav/estimation/carmen.h"

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "strnav/common/params.h"
#include "strnav/common/text_lines.h"
#include "strnav/estimation/tum_io.h"

namespace strnav::estimation {
namespace {

using text::LineReader;

// Fields after the ranges of a FLASER line, and of an ODOM line, after the type.
constexpr size_t kFlaserTail = 9;
constexpr size_t kOdomFields = 9;

Pose2D PoseAt(const LineReader& r, size_t k, const char* x, const char* y, const char* theta) {
  return {r.Number(k, x), r.Number(k + 1, y), r.Number(k + 2, theta)};
}

}  // namespace

CarmenLog ReadCarmenLog(const std::string& path) {
  LineReader r(path, text::ReadFileText(path));
  CarmenLog log;
  while (r.Next()) {
    const std::string type(r.tokens()[0]);
    if (type == "ODOM") {
      r.ExpectTokens(1 + kOdomFields,
                     "ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp");
      CarmenOdometry o;
      o.pose = PoseAt(r, 1, "x", "y", "theta");
      o.tv_mps = r.Number(4, "tv");
      o.rv_radps = r.Number(5, "rv");
      o.accel_mps2 = r.Number(6, "accel");
      o.ipc_timestamp_s = r.Number(7, "ipc_timestamp");
      o.logger_timestamp_s = r.Number(9, "logger_timestamp");
      log.odometry.push_back(o);
    } else if (type == "FLASER") {
      const long n = r.Integer(1, "n");
      if (n < 2) r.Fail("FLASER with " + std::to_string(n) + " beams");
      r.ExpectTokens(2 + static_cast<size_t>(n) + kFlaserTail,
                     "FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp "
                     "ipc_hostname logger_timestamp");
      CarmenLaserScan s;
      s.angle_min_rad = -0.5 * M_PI;
      s.angle_increment_rad = M_PI / static_cast<double>(n % 2 == 0 ? n : n - 1);
      s.ranges_m.resize(static_cast<size_t>(n));
      for (long k = 0; k < n; ++k) {
        s.ranges_m[static_cast<size_t>(k)] = r.Number(2 + static_cast<size_t>(k), "range");
      }
      const size_t t = 2 + static_cast<size_t>(n);
      s.laser_pose = PoseAt(r, t, "x", "y", "theta");
      s.odom_pose = PoseAt(r, t + 3, "odom_x", "odom_y", "odom_theta");
      s.ipc_timestamp_s = r.Number(t + 6, "ipc_timestamp");
      s.logger_timestamp_s = r.Number(t + 8, "logger_timestamp");
      log.scans.push_back(std::move(s));
    } else {
      ++log.other_messages[type];
    }
  }
  if (log.odometry.empty() && log.scans.empty())
    throw std::runtime_error(path + ": no ODOM or FLASER line (not a CARMEN log?)");
  return log;
}

std::vector<StampedPose> ScanOdometryTrajectory(const CarmenLog& log) {
  std::vector<StampedPose> poses;
  poses.reserve(log.scans.size());
  for (const CarmenLaserScan& s : log.scans) {
    StampedPose p;
    p.t_s = s.ipc_timestamp_s;
    p.position = Eigen::Vector3d(s.odom_pose.x_m, s.odom_pose.y_m, 0.0);
    p.orientation = Eigen::AngleAxisd(s.odom_pose.theta_rad, Eigen::Vector3d::UnitZ());
    poses.push_back(p);
  }
  return poses;
}

std::vector<Relation> ReadRelations(const std::string& path) {
  LineReader r(path, text::ReadFileText(path));
  std::vector<Relation> relations;
  while (r.Next()) {
    r.ExpectTokens(8, "t1 t2 x y z roll pitch yaw");
    Relation rel;
    rel.t1_s = r.Number(0, "t1");
    rel.t2_s = r.Number(1, "t2");
    const Eigen::Vector3d t(r.Number(2, "x"), r.Number(3, "y"), r.Number(4, "z"));
    const double roll = r.Number(5, "roll"), pitch = r.Number(6, "pitch"), yaw = r.Number(7, "yaw");
    // Bounds as trajectories have them (tum_io.h); angles within +-4 pi.
    for (const auto& [what, v, limit] :
         {std::tuple{"t1", rel.t1_s, kMaxPoseTime_s}, std::tuple{"t2", rel.t2_s, kMaxPoseTime_s},
          std::tuple{"x", t.x(), kMaxPoseCoordinate_m},
          std::tuple{"y", t.y(), kMaxPoseCoordinate_m},
          std::tuple{"z", t.z(), kMaxPoseCoordinate_m}, std::tuple{"roll", roll, 4 * M_PI},
          std::tuple{"pitch", pitch, 4 * M_PI}, std::tuple{"yaw", yaw, 4 * M_PI}}) {
      if (std::abs(v) > limit) {
        r.Fail(std::string("field '") + what + "' " + params::Shortest(v) + " is not within +-" +
               params::Shortest(limit));
      }
    }
    rel.T_1_2.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                             .toRotationMatrix();
    rel.T_1_2.translation() = t;
    rel.line = r.line_no();
    relations.push_back(rel);
  }
  if (relations.empty()) throw std::runtime_error(path + ": no relations");
  return relations;
}

}  // namespace strnav::estimation
