#include "strnav/estimation/tum_io.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "strnav/common/atomic_file.h"
#include "strnav/common/text_lines.h"

namespace strnav::estimation {

namespace {

// Calls parse(line, fail) for each line that is not blank or a '#' comment; fail(what)
// throws "path:line: what". Each pose is checked (unit quaternion, time order) and kept.
template <typename Parse>
std::vector<StampedPose> ReadPoseLines(const std::string& path, Parse parse) {
  text::RequireRegularFile(path);
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<StampedPose> poses;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++line_no;
    const size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    StampedPose p = parse(line, fail);
    if (const std::string why = PoseProblem(p); !why.empty()) fail(why);
    const double norm = p.orientation.norm();
    if (norm < 0.9 || norm > 1.1) fail("quaternion norm " + std::to_string(norm) + " is not ~1");
    p.orientation.normalize();
    if (!poses.empty() && p.t_s < poses.back().t_s) fail("time goes backwards");
    poses.push_back(p);
  }
  return poses;
}

}  // namespace

std::string PoseProblem(const StampedPose& p) {
  auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  if (!(std::abs(p.t_s) <= kMaxPoseTime_s))
    return "time " + g(p.t_s) + " s is not within +-" + g(kMaxPoseTime_s) + " s";
  for (int k = 0; k < 3; ++k) {
    if (!(std::abs(p.position[k]) <= kMaxPoseCoordinate_m)) {
      return std::string(1, "xyz"[k]) + " " + g(p.position[k]) + " m is not within +-" +
             g(kMaxPoseCoordinate_m) + " m";
    }
  }
  return "";
}

std::vector<StampedPose> ReadTum(const std::string& path) {
  return ReadPoseLines(path, [](const std::string& line, const auto& fail) {
    std::istringstream ss(line);
    double v[8];
    std::string token;
    for (int k = 0; k < 8; ++k) {
      char* end = nullptr;
      if (!(ss >> token) || (v[k] = std::strtod(token.c_str(), &end), *end != '\0')) {
        fail("expected 8 numbers 't x y z qx qy qz qw', got '" + line + "'");
      }
      if (!std::isfinite(v[k])) fail("non-finite value in '" + line + "'");
    }
    if (ss >> token) fail("more than 8 values in '" + line + "'");
    StampedPose p;
    p.t_s = v[0];
    p.position = Eigen::Vector3d(v[1], v[2], v[3]);
    p.orientation = Eigen::Quaterniond(v[7], v[4], v[5], v[6]);
    return p;
  });
}

std::vector<StampedPose> ReadEurocCsv(const std::string& path) {
  return ReadPoseLines(path, [](const std::string& line, const auto& fail) {
    std::vector<std::string> cells;
    std::istringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (cells.size() < 8) {
      fail(
          "expected at least 8 columns 'timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z', "
          "got " +
          std::to_string(cells.size()));
    }
    const size_t start = cells[0].find_first_not_of(" \t");
    const std::string stamp = start == std::string::npos ? "" : cells[0].substr(start);
    char* end = nullptr;
    const unsigned long long ns = std::strtoull(stamp.c_str(), &end, 10);
    if (stamp.empty() || stamp[0] == '-' ||
        (*end != '\0' && !std::isspace(static_cast<unsigned char>(*end))) || ns > 9e18) {
      fail("timestamp '" + cells[0] + "' is not a non-negative integer of nanoseconds");
    }
    double v[7];
    for (int k = 0; k < 7; ++k) {
      const std::string& cell = cells[static_cast<size_t>(k + 1)];
      v[k] = std::strtod(cell.c_str(), &end);
      while (*end != '\0' && std::isspace(static_cast<unsigned char>(*end))) ++end;
      if (end == cell.c_str() || *end != '\0')
        fail("column " + std::to_string(k + 2) + " is not a number: '" + cell + "'");
      if (!std::isfinite(v[k])) fail("non-finite value in column " + std::to_string(k + 2));
    }
    StampedPose p;
    p.t_s = static_cast<double>(ns) * 1e-9;
    p.position = Eigen::Vector3d(v[0], v[1], v[2]);
    p.orientation = Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
    return p;
  });
}

void WriteTum(const std::string& path, const std::vector<StampedPose>& poses) {
  std::ostringstream out;
  out << std::setprecision(9) << std::fixed;
  for (const StampedPose& p : poses) {
    const Eigen::Quaterniond& q = p.orientation;
    out << p.t_s << ' ' << p.position.x() << ' ' << p.position.y() << ' ' << p.position.z() << ' '
        << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  }
  WriteFileAtomic(path, out.str());
}

}  // namespace strnav::estimation
