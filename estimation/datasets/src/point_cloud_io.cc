// ASCII VTK legacy reader (hand-written: the POINTS section) and the helpers of
// point_cloud_io.h that need no PCL. The VTK legacy layout: "The VTK User's Guide",
// section "VTK File Formats" (header line, title, ASCII|BINARY, DATASET, then sections).
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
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
  RawLines r(path, text::ReadFileText(path));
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

PointCloud3 ReadPointCloud(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".pcd") return ReadPcd(path);
  if (ext == ".vtk") return ReadVtkPoints(path);
  throw std::runtime_error(path + ": unknown point cloud extension '" + ext +
                           "' (.pcd or .vtk expected)");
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
