// The readers PCL has none for, written by hand: ASCII VTK legacy (the POINTS section;
// "The VTK User's Guide", section "VTK File Formats": header line, title,
// ASCII|BINARY, DATASET, then sections), libpointmatcher's CSV and KITTI's velodyne
// .bin; and the helpers of point_cloud_io.h that need no PCL.
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "strnav/common/text_lines.h"
#include "strnav/estimation/point_cloud_io.h"

namespace strnav::estimation {
namespace {

// Lines of a text with their numbers; blank lines are kept (the VTK title may be empty).
class RawLines {
 public:
  RawLines(std::string path, std::string text) : path_(std::move(path)), text_(std::move(text)) {}
  bool Next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string::npos) end = text_.size();
    *line = std::string_view(text_.data() + pos_, end - pos_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos_ = end + 1;
    ++line_no_;
    return true;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw std::runtime_error(path_ + ":" + std::to_string(line_no_) + ": " + what);
  }
  /// Bytes after the current line.
  size_t Remaining() const { return pos_ < text_.size() ? text_.size() - pos_ : 0; }

 private:
  std::string path_;
  std::string text_;
  size_t pos_ = 0;
  int line_no_ = 0;
};

std::string Trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

std::string Upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

PointCloud3 ReadVtkPoints(const std::string& path) {
  RawLines r(path, text::ReadFileText(path, kMaxCloudFileBytes));
  std::string_view line;
  if (!r.Next(&line) || line.rfind("# vtk DataFile Version", 0) != 0)
    r.Fail("expected '# vtk DataFile Version x.y' (not a VTK legacy file)");
  if (!r.Next(&line)) r.Fail("missing title line");
  if (!r.Next(&line)) r.Fail("missing ASCII|BINARY line");
  const std::string format = Upper(Trim(line));
  if (format == "BINARY") r.Fail("BINARY VTK files are not supported (only ASCII)");
  if (format != "ASCII") r.Fail("expected ASCII or BINARY, got '" + Trim(line) + "'");
  // DATASET, then the POINTS section (other keywords before it are skipped).
  bool dataset = false;
  while (r.Next(&line)) {
    const std::string t = Trim(line);
    if (t.empty()) continue;
    if (t.rfind("DATASET", 0) == 0) {
      const std::string kind = Upper(Trim(std::string_view(t).substr(7)));
      if (kind != "POLYDATA" && kind != "UNSTRUCTURED_GRID" && kind != "STRUCTURED_GRID")
        r.Fail("DATASET " + kind + " has no POINTS section (POLYDATA expected)");
      dataset = true;
      continue;
    }
    if (t.rfind("POINTS", 0) != 0) continue;
    if (!dataset) r.Fail("POINTS before DATASET");
    char count_text[32] = {0}, type[32] = {0};
    if (std::sscanf(t.c_str(), "POINTS %31s %31s", count_text, type) != 2)
      r.Fail("expected 'POINTS n float|double'");
    char* end = nullptr;
    const long n = std::strtol(count_text, &end, 10);
    if (end == count_text || *end != '\0' || n < 0)
      r.Fail(std::string("POINTS count is not a non-negative integer: '") + count_text + "'");
    const std::string ty = type;
    if (ty != "float" && ty != "double") r.Fail("POINTS type '" + ty + "' is not float or double");
    // n points take at least 6 n - 1 bytes ("0 0 0" and a separator each): a larger
    // count is refused before the points are allocated.
    const size_t room = (r.Remaining() + 1) / 6;
    if (static_cast<unsigned long>(n) > room) {
      r.Fail("POINTS " + std::to_string(n) + " is more than the " + std::to_string(r.Remaining()) +
             " bytes after it can hold (at most " + std::to_string(room) + " points)");
    }
    PointCloud3 cloud;
    cloud.points.resize(static_cast<size_t>(n));
    const size_t total = static_cast<size_t>(n) * 3;
    size_t k = 0;
    while (k < total) {
      if (!r.Next(&line)) {
        r.Fail("POINTS announced " + std::to_string(n) + " points, the file ends after " +
               std::to_string(k) + " coordinates");
      }
      const std::string l(line);
      const char* s = l.c_str();
      while (true) {
        while (*s != '\0' && std::isspace(static_cast<unsigned char>(*s))) ++s;
        if (*s == '\0') break;
        if (k == total) r.Fail("more coordinates than POINTS announced");
        char* e = nullptr;
        const double v = std::strtod(s, &e);
        if (e == s || (*e != '\0' && !std::isspace(static_cast<unsigned char>(*e)))) {
          const char* stop = s;
          while (*stop != '\0' && !std::isspace(static_cast<unsigned char>(*stop))) ++stop;
          r.Fail("coordinate " + std::to_string(k % 3) + " of point " + std::to_string(k / 3) +
                 " is not a number: '" + std::string(s, stop) + "'");
        }
        cloud.points[k / 3][static_cast<int>(k % 3)] = v;
        ++k;
        s = e;
      }
    }
    return cloud;
  }
  r.Fail(dataset ? "no POINTS section" : "no DATASET line");
}

PointCloud3 ReadCsvPoints(const std::string& path) {
  RawLines r(path, text::ReadFileText(path, kMaxCloudFileBytes));
  PointCloud3 cloud;
  int columns[4] = {0, 1, 2, -1};  // x, y, z, intensity (-1: none)
  bool first = true;
  std::string_view line;
  std::vector<std::string> cells;
  while (r.Next(&line)) {
    cells.clear();
    size_t at = 0;
    while (at <= line.size()) {
      size_t end = line.find(',', at);
      if (end == std::string_view::npos) end = line.size();
      std::string_view c = line.substr(at, end - at);
      while (!c.empty() && std::isspace(static_cast<unsigned char>(c.front()))) c.remove_prefix(1);
      while (!c.empty() && std::isspace(static_cast<unsigned char>(c.back()))) c.remove_suffix(1);
      cells.emplace_back(c);
      at = end + 1;
    }
    if (cells.size() == 1 && cells[0].empty()) continue;  // a blank line
    const bool header = first && !cells[0].empty() &&
                        !std::isdigit(static_cast<unsigned char>(cells[0][0])) &&
                        cells[0][0] != '-' && cells[0][0] != '+' && cells[0][0] != '.';
    if (header) {
      // Named columns: x, y (z and intensity optional), others ignored.
      int found[4] = {-1, -1, -1, -1};
      const char* names[4] = {"x", "y", "z", "intensity"};
      for (size_t k = 0; k < cells.size(); ++k) {
        for (int a = 0; a < 4; ++a) {
          if (cells[k] == names[a]) found[a] = static_cast<int>(k);
        }
      }
      if (found[0] < 0 || found[1] < 0) r.Fail("the header names no x and y columns");
      std::memcpy(columns, found, sizeof columns);
      first = false;
      continue;
    }
    if (first && cells.size() < 3) columns[2] = -1;  // 2D points: z = 0
    first = false;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    float intensity = 0.0f;
    for (int a = 0; a < 4; ++a) {
      if (columns[a] < 0) continue;
      if (static_cast<size_t>(columns[a]) >= cells.size()) {
        r.Fail("has " + std::to_string(cells.size()) + " columns, column " +
               std::to_string(columns[a] + 1) + " expected");
      }
      const std::string& c = cells[static_cast<size_t>(columns[a])];
      char* e = nullptr;
      const double v = std::strtod(c.c_str(), &e);
      if (c.empty() || *e != '\0' || !std::isfinite(v)) {
        r.Fail("column " + std::to_string(columns[a] + 1) + " is not a finite number: '" + c + "'");
      }
      if (a < 3) {
        p[a] = v;
      } else {
        intensity = static_cast<float>(v);
      }
    }
    cloud.points.push_back(p);
    if (columns[3] >= 0) cloud.intensity.push_back(intensity);
  }
  if (cloud.points.empty()) throw std::runtime_error(path + ": no points");
  return cloud;
}

PointCloud3 ReadKittiBin(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": cannot open");
  const auto bytes = std::filesystem::file_size(path);
  if (bytes == 0 || bytes % 16 != 0) {
    throw std::runtime_error(path + ": " + std::to_string(bytes) +
                             " bytes is not a whole number of KITTI points (4 float32 each)");
  }
  if (bytes > kMaxCloudFileBytes)
    throw std::runtime_error(path + ": larger than " + text::SizeText(kMaxCloudFileBytes));
  std::ifstream in(path, std::ios::binary);
  std::vector<float> raw(bytes / sizeof(float));
  in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes));
  if (!in) throw std::runtime_error(path + ": read failed");
  PointCloud3 cloud;
  const size_t n = raw.size() / 4;
  cloud.points.resize(n);
  cloud.intensity.resize(n);
  for (size_t i = 0; i < n; ++i) {
    cloud.points[i] = Eigen::Vector3d(raw[4 * i], raw[4 * i + 1], raw[4 * i + 2]);
    cloud.intensity[i] = raw[4 * i + 3];
  }
  return cloud;
}

PointCloud3 ReadPointCloud(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".pcd") return ReadPcd(path);
  if (ext == ".ply") return ReadPly(path);
  if (ext == ".vtk") return ReadVtkPoints(path);
  if (ext == ".csv") return ReadCsvPoints(path);
  if (ext == ".bin") return ReadKittiBin(path);
  throw std::runtime_error(path + ": unknown point cloud extension '" + ext +
                           "' (.pcd, .ply, .vtk, .csv or .bin expected)");
}

PointCloud3 RemoveNonFinitePoints(const PointCloud3& cloud, size_t* removed) {
  PointCloud3 out;
  out.points.reserve(cloud.points.size());
  const bool with_i = cloud.intensity.size() == cloud.points.size() && !cloud.intensity.empty();
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    if (!cloud.points[i].allFinite()) continue;
    out.points.push_back(cloud.points[i]);
    if (with_i) out.intensity.push_back(cloud.intensity[i]);
  }
  if (removed != nullptr) *removed = cloud.points.size() - out.points.size();
  return out;
}

}  // namespace strnav::estimation
