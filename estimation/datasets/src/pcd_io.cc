// PCD and PLY reading and PCD writing through PCL's io on pcl::PCLPointCloud2 (no
// point-type templates are instantiated here, which keeps this file's compile time
// down). The only estimation file that includes PCL headers.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "strnav/common/atomic_file.h"
#include "strnav/common/text_lines.h"
#include "strnav/estimation/point_cloud_io.h"

namespace strnav::estimation {
namespace {

// Checks the header line by line before PCL reads the file, so that an error names the
// line and the keyword (PCL's reader only prints a console message and returns -1).
void CheckPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  int line_no = 0;
  std::vector<std::string> fields;
  std::vector<long> sizes, counts;
  long width = -1, height = -1, points = -1;
  bool have_type = false;
  std::set<std::string> seen;  // header keywords
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + what);
  };
  auto tokens_of = [](const std::string& l) {
    std::istringstream ss(l);
    std::vector<std::string> t;
    for (std::string s; ss >> s;) t.push_back(s);
    return t;
  };
  auto integer = [&](const std::vector<std::string>& t, const char* key) {
    if (t.size() != 2) fail(std::string(key) + " expects one integer");
    char* end = nullptr;
    const long v = std::strtol(t[1].c_str(), &end, 10);
    if (end == t[1].c_str() || *end != '\0' || v < 0)
      fail(std::string(key) + " is not a non-negative integer: '" + t[1] + "'");
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> t = tokens_of(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string& key = t[0];
    // A keyword twice: PCL's reader and this check could read different headers.
    if (!seen.insert(key).second) fail(key + " repeated");
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      fields.assign(t.begin() + 1, t.end());
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (fields.empty()) fail(key + " before FIELDS");
      if (t.size() != fields.size() + 1) {
        fail(key + " has " + std::to_string(t.size() - 1) + " entries for " +
             std::to_string(fields.size()) + " FIELDS");
      }
      if (key != "TYPE") {
        std::vector<long>& v = key == "SIZE" ? sizes : counts;
        v.clear();
        for (size_t k = 1; k < t.size(); ++k) {
          const long x = std::strtol(t[k].c_str(), nullptr, 10);
          if (x <= 0) fail(key + " entry '" + t[k] + "' is not a positive integer");
          // PCL's value sizes are 1, 2, 4 or 8 bytes; a count above 2^20 values per point
          // (descriptors have a few hundred) would overflow the sizes computed below.
          if (key == "SIZE" && x != 1 && x != 2 && x != 4 && x != 8)
            fail("SIZE entry '" + t[k] + "' is not 1, 2, 4 or 8");
          if (key == "COUNT" && x > (1L << 20)) fail("COUNT entry '" + t[k] + "' is above 2^20");
          v.push_back(x);
        }
      }
      if (key == "TYPE") {
        have_type = true;
        for (size_t k = 0; k < fields.size(); ++k) {
          const bool xyz = fields[k] == "x" || fields[k] == "y" || fields[k] == "z";
          if (xyz && t[k + 1] != "F")
            fail("field '" + fields[k] + "' has TYPE " + t[k + 1] +
                 " (x, y, z must be floating point, F)");
        }
      }
    } else if (key == "WIDTH") {
      width = integer(t, "WIDTH");
    } else if (key == "HEIGHT") {
      height = integer(t, "HEIGHT");
    } else if (key == "POINTS") {
      points = integer(t, "POINTS");
    } else if (key == "DATA") {
      if (t.size() != 2 || (t[1] != "ascii" && t[1] != "binary" && t[1] != "binary_compressed"))
        fail("DATA must be ascii, binary or binary_compressed");
      for (const char* axis : {"x", "y", "z"}) {
        if (std::find(fields.begin(), fields.end(), axis) == fields.end())
          fail(std::string("FIELDS lacks '") + axis + "' (the header ends here)");
      }
      if (width < 0 || height < 0) fail("WIDTH or HEIGHT missing before DATA");
      // PCL reads a header without them with fields of no size (and crashed on one).
      if (sizes.size() != fields.size()) fail("SIZE missing before DATA");
      if (!have_type) fail("TYPE missing before DATA");
      const auto header_end = static_cast<long>(in.tellg());
      in.seekg(0, std::ios::end);
      const auto file_bytes = static_cast<long>(in.tellg());
      const long data_bytes = header_end >= 0 ? file_bytes - header_end : 0;
      // Every point takes at least one byte of the file (binary_compressed: of what
      // its block unpacks to, at most 4 GiB), so WIDTH * HEIGHT is bounded before it
      // is multiplied out (large values overflowed) and before PCL allocates the points.
      const long max_points = t[1] == "binary_compressed" ? (1L << 32) : data_bytes;
      if (width > 0 && height > max_points / width) {
        fail("WIDTH " + std::to_string(width) + " x HEIGHT " + std::to_string(height) +
             " points cannot be in the " + std::to_string(data_bytes) + " bytes after the header");
      }
      const long n = width * height;
      if (points >= 0 && points != n) {
        fail("POINTS " + std::to_string(points) + " != WIDTH * HEIGHT = " + std::to_string(n));
      }
      long values = 0;  // per point
      for (size_t k = 0; k < fields.size(); ++k)
        values += counts.size() == fields.size() ? counts[k] : 1;
      if (t[1] == "ascii") {
        // ASCII points take at least two bytes a value (a digit and a separator).
        if (n > 0 && values > (data_bytes + 1) / (2 * n)) {
          throw std::runtime_error(
              path + ": ascii point data truncated: " + std::to_string(data_bytes) + " bytes for " +
              std::to_string(n) + " points of " + std::to_string(values) + " values");
        }
        return;
      }
      // Binary data must hold every point (PCL's reader does not always notice); a
      // compressed block (two uint32: compressed and raw size, then the LZF data) must
      // be complete and unpack to every point.
      if (sizes.size() == fields.size()) {
        long point_bytes = 0;
        for (size_t k = 0; k < sizes.size(); ++k)
          point_bytes += sizes[k] * (counts.size() == sizes.size() ? counts[k] : 1);
        in.clear();
        in.seekg(header_end);
        uint32_t block[2] = {0, 0};
        in.read(reinterpret_cast<char*>(block), sizeof block);
        const bool got_block = static_cast<bool>(in);
        long need = 0;
        if (__builtin_mul_overflow(point_bytes, n, &need))
          fail(std::to_string(n) + " points of " + std::to_string(point_bytes) + " bytes overflow");
        if (t[1] == "binary_compressed") {
          if (!got_block || data_bytes - 8 < static_cast<long>(block[0])) {
            throw std::runtime_error(
                path + ": compressed point data truncated (" + std::to_string(data_bytes) +
                " bytes after the header, block of " + std::to_string(block[0]) + " + 8)");
          }
          if (static_cast<long>(block[1]) != need) {
            throw std::runtime_error(path + ": compressed block unpacks to " +
                                     std::to_string(block[1]) + " bytes, " + std::to_string(need) +
                                     " expected");
          }
        } else if (data_bytes < need) {
          throw std::runtime_error(
              path + ": binary point data truncated: " + std::to_string(data_bytes) +
              " bytes for " + std::to_string(n) + " points of " + std::to_string(point_bytes) +
              " bytes (" + std::to_string(need) + " needed)");
        }
      }
      return;
    } else {
      fail("unknown header keyword '" + key + "'");
    }
  }
  ++line_no;
  fail("no DATA line (not a PCD file?)");
}

// The value of field `f` (FLOAT32 or FLOAT64) of point `i`.
double FieldValue(const pcl::PCLPointCloud2& c, const pcl::PCLPointField& f, size_t i) {
  const uint8_t* p = c.data.data() + i * c.point_step + f.offset;
  if (f.datatype == pcl::PCLPointField::FLOAT64) {
    double v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  float v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields)
    if (f.name == name) return &f;
  return nullptr;
}

// Mutes PCL's console messages for the lifetime of the object (the errors are ours).
class QuietPcl {
 public:
  QuietPcl() : level_(pcl::console::getVerbosityLevel()) {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  }
  ~QuietPcl() { pcl::console::setVerbosityLevel(level_); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;

 private:
  pcl::console::VERBOSITY_LEVEL level_;
};

// The file read by one of PCL's readers (PCDReader, PLYReader), quietly; `what` says
// what went wrong when it fails.
template <typename Reader>
pcl::PCLPointCloud2 ReadCloud2(const std::string& path, const char* what) {
  pcl::PCLPointCloud2 cloud;
  QuietPcl quiet;
  Reader reader;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int version = 0;
  if (reader.read(path, cloud, origin, orientation, version) < 0)
    throw std::runtime_error(path + ": PCL " + what);
  return cloud;
}

// The x, y, z (and intensity, if any) of a cloud PCL has read.
PointCloud3 FromCloud2(const std::string& path, const pcl::PCLPointCloud2& cloud) {
  const size_t n = static_cast<size_t>(cloud.width) * cloud.height;
  if (cloud.data.size() < n * cloud.point_step)
    throw std::runtime_error(path + ": point data shorter than WIDTH * HEIGHT points");
  const pcl::PCLPointField* axes[3] = {FindField(cloud, "x"), FindField(cloud, "y"),
                                       FindField(cloud, "z")};
  const pcl::PCLPointField* intensity = FindField(cloud, "intensity");
  for (int a = 0; a < 3; ++a) {
    if (axes[a] == nullptr)
      throw std::runtime_error(path + ": no field '" + std::string(1, "xyz"[a]) + "'");
  }
  for (const auto* f : {axes[0], axes[1], axes[2], intensity}) {
    if (f != nullptr && f->datatype != pcl::PCLPointField::FLOAT32 &&
        f->datatype != pcl::PCLPointField::FLOAT64) {
      throw std::runtime_error(path + ": field '" + f->name + "' is not float or double");
    }
    // The field within its point (an offset past point_step read beyond the data).
    const size_t size = f != nullptr && f->datatype == pcl::PCLPointField::FLOAT64 ? 8 : 4;
    if (f != nullptr && static_cast<size_t>(f->offset) + size > cloud.point_step) {
      throw std::runtime_error(path + ": field '" + f->name + "' lies outside the point (offset " +
                               std::to_string(f->offset) + ", " + std::to_string(cloud.point_step) +
                               " bytes a point)");
    }
  }
  PointCloud3 out;
  out.points.resize(n);
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) out.points[i][a] = FieldValue(cloud, *axes[a], i);
  }
  if (intensity != nullptr) {
    out.intensity.resize(n);
    for (size_t i = 0; i < n; ++i)
      out.intensity[i] = static_cast<float>(FieldValue(cloud, *intensity, i));
  }
  return out;
}

}  // namespace

PointCloud3 ReadPcd(const std::string& path) {
  CheckPcdHeader(path);
  return FromCloud2(path, ReadCloud2<pcl::PCDReader>(
                              path, "could not read the point data (truncated or corrupt)"));
}

PointCloud3 ReadPly(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": cannot open");
  const pcl::PCLPointCloud2 cloud =
      ReadCloud2<pcl::PLYReader>(path, "could not read the PLY file (bad header or data)");
  for (const char* axis : {"x", "y", "z"}) {
    if (FindField(cloud, axis) == nullptr)
      throw std::runtime_error(path + ": the PLY vertices have no property '" + axis + "'");
  }
  return FromCloud2(path, cloud);
}

void WritePcd(const std::string& path, const PointCloud3& cloud, PcdEncoding encoding) {
  if (!cloud.intensity.empty() && cloud.intensity.size() != cloud.points.size()) {
    throw std::invalid_argument("WritePcd: " + std::to_string(cloud.intensity.size()) +
                                " intensities for " + std::to_string(cloud.points.size()) +
                                " points");
  }
  pcl::PCLPointCloud2 c;
  const bool with_i = !cloud.intensity.empty();
  const char* names[4] = {"x", "y", "z", "intensity"};
  for (int k = 0; k < (with_i ? 4 : 3); ++k) {
    pcl::PCLPointField f;
    f.name = names[k];
    f.offset = static_cast<uint32_t>(4 * k);
    f.datatype = pcl::PCLPointField::FLOAT32;
    f.count = 1;
    c.fields.push_back(f);
  }
  c.point_step = with_i ? 16 : 12;
  c.width = static_cast<uint32_t>(cloud.points.size());
  c.height = 1;
  c.row_step = c.point_step * c.width;
  c.is_dense = true;
  c.data.resize(static_cast<size_t>(c.row_step));
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    float v[4];
    for (int a = 0; a < 3; ++a) v[a] = static_cast<float>(cloud.points[i][a]);
    v[3] = with_i ? cloud.intensity[i] : 0.0f;
    std::memcpy(c.data.data() + i * c.point_step, v, c.point_step);
  }
  TempFile temp(path);  // removed unless committed
  const std::string& tmp = temp.Path();
  pcl::PCDWriter writer;
  int rc = 0;
  {
    QuietPcl quiet;
    switch (encoding) {
      case PcdEncoding::kAscii:
        rc = writer.writeASCII(tmp, c, Eigen::Vector4f::Zero(), Eigen::Quaternionf::Identity(), 8);
        break;
      case PcdEncoding::kBinary:
        rc = writer.writeBinary(tmp, c);
        break;
      case PcdEncoding::kBinaryCompressed:
        rc = writer.writeBinaryCompressed(tmp, c);
        break;
    }
  }
  if (rc != 0) throw std::runtime_error(path + ": cannot write the PCD file");
  temp.Commit();
}

}  // namespace strnav::estimation
