// PCD reading by hand (PCL's PCDReader trusts the file: it crashed on malformed headers
// and ASCII data; only its LZF decompression is used), PLY reading and PCD writing
// through PCL's io on pcl::PCLPointCloud2 (no point-type templates are instantiated
// here, which keeps this file's compile time down). The only estimation file that
// includes PCL headers.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "strnav/common/atomic_file.h"
#include "strnav/common/text_lines.h"
#include "strnav/estimation/point_cloud_io.h"

namespace strnav::estimation {
namespace {

// One FIELDS entry of a PCD header: its SIZE (bytes), TYPE (F, I or U) and COUNT, where
// it sits in a binary point (bytes) and in an ASCII line (values).
struct PcdField {
  std::string name;
  long size = 0;
  char type = 0;
  long count = 1;
  long offset = 0;
  long value_index = 0;
};

// A parsed PCD header and where its data starts.
struct PcdHeader {
  std::vector<PcdField> fields;
  long points = 0;       // WIDTH * HEIGHT
  long point_bytes = 0;  // a binary point
  long values = 0;       // an ASCII line
  std::string data;      // ascii, binary or binary_compressed
  size_t data_start = 0;
  int lines = 0;  // the header's lines, DATA included
  const PcdField* Find(const std::string& name) const {
    for (const PcdField& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  }
};

// The tokens of a line: separated by spaces, tabs and carriage returns.
std::vector<std::string> PcdTokens(const std::string& line) {
  std::vector<std::string> t;
  for (size_t from = line.find_first_not_of(" \t\r"); from != std::string::npos;) {
    const size_t to = line.find_first_of(" \t\r", from);
    t.push_back(line.substr(from, to == std::string::npos ? to : to - from));
    from = to == std::string::npos ? to : line.find_first_not_of(" \t\r", to);
  }
  return t;
}

// The line of `bytes` that starts at `*at` (without its '\n'); moves `*at` past it.
std::string NextLine(const std::string& bytes, size_t* at) {
  const size_t eol = std::min(bytes.find('\n', *at), bytes.size());
  std::string line = bytes.substr(*at, eol - *at);
  *at = eol + 1;
  return line;
}

// Parses the header of a PCD file (the bytes of the whole file) line by line; every error
// names the line and the keyword. Any control byte other than a tab or a carriage return
// in the header is an error.
PcdHeader ParsePcdHeader(const std::string& path, const std::string& bytes) {
  PcdHeader h;
  std::vector<std::string> names;
  std::vector<long> sizes, counts;
  std::vector<char> types;
  long width = -1, height = -1, points = -1;
  std::set<std::string> seen;  // header keywords
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(h.lines) + ": " + what);
  };
  auto integer = [&](const std::vector<std::string>& t, const char* key) {
    if (t.size() != 2) fail(std::string(key) + " expects one integer");
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(t[1].c_str(), &end, 10);
    if (end == t[1].c_str() || *end != '\0' || v < 0 || errno == ERANGE)
      fail(std::string(key) + " is not a non-negative integer: '" + t[1] + "'");
    return v;
  };
  for (size_t at = 0; at < bytes.size();) {
    const std::vector<std::string> t = PcdTokens(NextLine(bytes, &at));
    ++h.lines;
    if (t.empty() || t[0][0] == '#') continue;
    for (const std::string& token : t) {
      for (const char c : token) {
        if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
          fail("byte " + std::to_string(static_cast<unsigned char>(c)) +
               " in the header (not a PCD file?)");
        }
      }
    }
    const std::string& key = t[0];
    // A keyword twice: which one would hold?
    if (!seen.insert(key).second) fail(key + " repeated");
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      names.assign(t.begin() + 1, t.end());
      for (const std::string& name : names) {
        if (name != "_" && std::count(names.begin(), names.end(), name) > 1)
          fail("field '" + name + "' repeated");
      }
    } else if (key == "TYPE") {
      if (names.empty()) fail(key + " before FIELDS");
      if (t.size() != names.size() + 1) {
        fail(key + " has " + std::to_string(t.size() - 1) + " entries for " +
             std::to_string(names.size()) + " FIELDS");
      }
      types.clear();
      for (size_t k = 1; k < t.size(); ++k) {
        if (t[k] != "F" && t[k] != "I" && t[k] != "U")
          fail("TYPE entry '" + t[k] + "' is not F, I or U");
        types.push_back(t[k][0]);
      }
    } else if (key == "SIZE" || key == "COUNT") {
      if (names.empty()) fail(key + " before FIELDS");
      if (t.size() != names.size() + 1) {
        fail(key + " has " + std::to_string(t.size() - 1) + " entries for " +
             std::to_string(names.size()) + " FIELDS");
      }
      std::vector<long>& v = key == "SIZE" ? sizes : counts;
      v.clear();
      for (size_t k = 1; k < t.size(); ++k) {
        char* end = nullptr;
        const long x = std::strtol(t[k].c_str(), &end, 10);
        if (x <= 0 || *end != '\0') fail(key + " entry '" + t[k] + "' is not a positive integer");
        // Values are 1, 2, 4 or 8 bytes; descriptors have a few hundred values a point.
        if (key == "SIZE" && x != 1 && x != 2 && x != 4 && x != 8)
          fail("SIZE entry '" + t[k] + "' is not 1, 2, 4 or 8");
        if (key == "COUNT" && x > (1L << 20)) fail("COUNT entry '" + t[k] + "' is above 2^20");
        v.push_back(x);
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
      h.data = t[1];
      h.data_start = std::min(at, bytes.size());
      for (const char* axis : {"x", "y", "z"}) {
        if (std::find(names.begin(), names.end(), axis) == names.end())
          fail(std::string("FIELDS lacks '") + axis + "' (the header ends here)");
      }
      if (width < 0 || height < 0) fail("WIDTH or HEIGHT missing before DATA");
      if (sizes.size() != names.size()) fail("SIZE missing before DATA");
      if (types.size() != names.size()) fail("TYPE missing before DATA");
      const long data_bytes = static_cast<long>(bytes.size() - h.data_start);
      // Every point takes at least one byte of the file, or of what its compressed block
      // unpacks to (at most 4 GiB), so WIDTH * HEIGHT is bounded before it is multiplied
      // out (large values overflow) and before the points are allocated.
      const long max_points = h.data == "binary_compressed" ? (1L << 32) : data_bytes;
      if (width > 0 && height > max_points / width) {
        fail("WIDTH " + std::to_string(width) + " x HEIGHT " + std::to_string(height) +
             " points cannot be in the " + std::to_string(data_bytes) + " bytes after the header");
      }
      h.points = width * height;
      if (points >= 0 && points != h.points) {
        fail("POINTS " + std::to_string(points) +
             " != WIDTH * HEIGHT = " + std::to_string(h.points));
      }
      for (size_t k = 0; k < names.size(); ++k) {
        PcdField f;
        f.name = names[k];
        f.size = sizes[k];
        f.type = types[k];
        f.count = counts.size() == names.size() ? counts[k] : 1;
        f.offset = h.point_bytes;
        f.value_index = h.values;
        if (f.type == 'F' && f.size != 4 && f.size != 8)
          fail("field '" + f.name + "' has TYPE F and SIZE " + std::to_string(f.size) +
               " (4 or 8)");
        const bool xyz = f.name == "x" || f.name == "y" || f.name == "z";
        if (xyz && f.type != 'F')
          fail("field '" + f.name + "' has TYPE " + std::string(1, f.type) +
               " (x, y, z must be floating point, F)");
        if ((xyz || f.name == "intensity") && f.count != 1)
          fail("field '" + f.name + "' has COUNT " + std::to_string(f.count) + " (1 expected)");
        h.point_bytes += f.size * f.count;  // at most 8 * 2^20 a field: no overflow
        h.values += f.count;
        h.fields.push_back(f);
      }
      return h;
    } else {
      fail("unknown header keyword '" + key + "'");
    }
  }
  ++h.lines;
  fail("no DATA line (not a PCD file?)");
  return h;
}

// The value of field `f` (any TYPE and SIZE) at `p`, as a double.
double BinaryValue(const PcdField& f, const uint8_t* p) {
  auto read = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (f.type == 'F') return f.size == 8 ? read(double{}) : read(float{});
  if (f.type == 'I') {
    if (f.size == 1) return read(int8_t{});
    if (f.size == 2) return read(int16_t{});
    return f.size == 4 ? read(int32_t{}) : read(int64_t{});
  }
  if (f.size == 1) return read(uint8_t{});
  if (f.size == 2) return read(uint16_t{});
  return f.size == 4 ? read(uint32_t{}) : read(uint64_t{});
}

// The points of unpacked binary data. By point (DATA binary), point i's field f is at
// base + i * point_bytes + f.offset; by field (the unpacked compressed block, each field
// for every point, one field after another), at base + f.offset * points + i * f.size.
PointCloud3 DecodeBinary(const PcdHeader& h, const uint8_t* base, bool by_field) {
  const PcdField* axes[3] = {h.Find("x"), h.Find("y"), h.Find("z")};
  const PcdField* intensity = h.Find("intensity");
  const auto n = static_cast<size_t>(h.points);
  auto at = [&](const PcdField& f, size_t i) {
    const auto offset = static_cast<size_t>(f.offset);
    return by_field ? base + offset * n + i * static_cast<size_t>(f.size)
                    : base + i * static_cast<size_t>(h.point_bytes) + offset;
  };
  PointCloud3 out;
  out.points.resize(n);
  for (size_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a) out.points[i][a] = BinaryValue(*axes[a], at(*axes[a], i));
  if (intensity != nullptr) {
    out.intensity.resize(n);
    for (size_t i = 0; i < n; ++i)
      out.intensity[i] = static_cast<float>(BinaryValue(*intensity, at(*intensity, i)));
  }
  return out;
}

// A value of an ASCII line: a decimal number (digits, sign, point, exponent) that strtod
// reads whole and finite, or "nan" (an invalid point); false for anything else.
bool AsciiValue(const std::string& token, double* v) {
  if (token == "nan") {
    *v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (token.find_first_not_of("0123456789+-.eE") != std::string::npos) return false;
  char* end = nullptr;
  *v = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && std::isfinite(*v);
}

// The points of ASCII data: exactly h.points lines (empty lines skipped) of h.values
// values each.
PointCloud3 DecodeAscii(const std::string& path, const PcdHeader& h, const std::string& bytes) {
  const auto data_bytes = static_cast<long>(bytes.size() - h.data_start);
  const long n = h.points;
  // A value takes at least two bytes (a digit and a separator): checked before the
  // points are allocated.
  if (n > 0 && h.values > (data_bytes + 1) / (2 * n)) {
    throw std::runtime_error(path + ": ascii point data truncated: " + std::to_string(data_bytes) +
                             " bytes for " + std::to_string(n) + " points of " +
                             std::to_string(h.values) + " values");
  }
  const PcdField* axes[3] = {h.Find("x"), h.Find("y"), h.Find("z")};
  const PcdField* intensity = h.Find("intensity");
  PointCloud3 out;
  out.points.resize(static_cast<size_t>(n));
  if (intensity != nullptr) out.intensity.resize(static_cast<size_t>(n));
  int line_no = h.lines;
  long count = 0;
  std::vector<double> values(static_cast<size_t>(h.values));
  for (size_t at = h.data_start; at < bytes.size();) {
    const std::vector<std::string> t = PcdTokens(NextLine(bytes, &at));
    ++line_no;
    if (t.empty()) continue;  // a blank line
    auto fail = [&](const std::string& what) {
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " + what);
    };
    if (count == n)
      fail("more point lines than the " + std::to_string(n) + " points of the header");
    if (static_cast<long>(t.size()) != h.values) {
      fail("point " + std::to_string(count) + " has " + std::to_string(t.size()) + " values, " +
           std::to_string(h.values) + " expected");
    }
    for (size_t k = 0; k < t.size(); ++k) {
      if (!AsciiValue(t[k], &values[k])) {
        std::string shown = t[k].substr(0, 40);  // other bytes shown as '?'
        for (char& c : shown)
          if (c < 0x20 || c > 0x7e) c = '?';
        fail("value " + std::to_string(k + 1) + " of point " + std::to_string(count) +
             " is not a finite decimal number or nan: '" + shown + "'");
      }
    }
    const auto i = static_cast<size_t>(count++);
    for (int a = 0; a < 3; ++a)
      out.points[i][a] = values[static_cast<size_t>(axes[a]->value_index)];
    if (intensity != nullptr)
      out.intensity[i] = static_cast<float>(values[static_cast<size_t>(intensity->value_index)]);
  }
  if (count != n) {
    throw std::runtime_error(path + ": ascii point data has " + std::to_string(count) +
                             " point lines, the header declares " + std::to_string(n));
  }
  return out;
}

// The points of binary or binary_compressed data, which must hold every point. A
// compressed block is two uint32 (its size and the size it unpacks to), then the LZF
// data: the fields one after another, each for every point.
PointCloud3 DecodeBinaryData(const std::string& path, const PcdHeader& h,
                             const std::string& bytes) {
  const auto data_bytes = static_cast<long>(bytes.size() - h.data_start);
  long need = 0;
  if (__builtin_mul_overflow(h.point_bytes, h.points, &need)) {
    throw std::runtime_error(path + ": " + std::to_string(h.points) + " points of " +
                             std::to_string(h.point_bytes) + " bytes overflow");
  }
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data()) + h.data_start;
  if (h.data == "binary") {
    if (data_bytes < need) {
      throw std::runtime_error(
          path + ": binary point data truncated: " + std::to_string(data_bytes) + " bytes for " +
          std::to_string(h.points) + " points of " + std::to_string(h.point_bytes) + " bytes (" +
          std::to_string(need) + " needed)");
    }
    return DecodeBinary(h, data, false);
  }
  uint32_t block[2] = {0, 0};
  if (data_bytes >= 8) std::memcpy(block, data, sizeof block);
  if (data_bytes < 8 || data_bytes - 8 < static_cast<long>(block[0])) {
    throw std::runtime_error(path + ": compressed point data truncated (" +
                             std::to_string(data_bytes) + " bytes after the header, block of " +
                             std::to_string(block[0]) + " + 8)");
  }
  if (static_cast<long>(block[1]) != need) {
    throw std::runtime_error(path + ": compressed block unpacks to " + std::to_string(block[1]) +
                             " bytes, " + std::to_string(need) + " expected");
  }
  // LZF expands at most about 90-fold (a 3-byte back reference copies up to 264 bytes):
  // a larger claim is corrupt, and is refused before it is allocated.
  if (need > 128L * block[0] + 64) {
    throw std::runtime_error(path + ": a compressed block of " + std::to_string(block[0]) +
                             " bytes cannot unpack to " + std::to_string(need) + " bytes");
  }
  std::vector<uint8_t> raw(static_cast<size_t>(need));
  if (need > 0 && pcl::lzfDecompress(data + 8, block[0], raw.data(), static_cast<unsigned>(need)) !=
                      static_cast<unsigned>(need)) {
    throw std::runtime_error(path + ": compressed point data corrupt (LZF)");
  }
  return DecodeBinary(h, raw.data(), true);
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
  const std::string bytes = text::ReadFileBytes(path, kMaxCloudFileBytes);
  const PcdHeader h = ParsePcdHeader(path, bytes);
  return h.data == "ascii" ? DecodeAscii(path, h, bytes) : DecodeBinaryData(path, h, bytes);
}

// The element counts of a PLY header against the bytes after it, before PCL's PLYReader
// allocates what they say (a 200-byte file declaring 1e9 vertices asked for 12 GB). Each
// element needs at least its properties' sizes (binary; a list its count's) or two
// bytes a property (ASCII: a digit and a separator).
void CheckPlyCounts(const std::string& path) {
  text::RequireRegularFile(path, kMaxCloudFileBytes);
  const uint64_t file_bytes = std::filesystem::file_size(path);
  std::ifstream in(path, std::ios::binary);
  struct Element {
    std::string name;
    uint64_t count = 0, least_bytes = 0;
  };
  std::vector<Element> elements;
  bool ascii = false, ended = false;
  uint64_t header_bytes = 0;
  std::string line;
  for (int n = 0; !ended && n < 100000 && std::getline(in, line); ++n) {
    header_bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (n == 0 && key != "ply") throw std::runtime_error(path + ": not a PLY file (no 'ply' line)");
    if (key == "format") {
      std::string format;
      ss >> format;
      ascii = format == "ascii";
    } else if (key == "element") {
      Element e;
      std::string count;
      ss >> e.name >> count;
      char* end = nullptr;
      errno = 0;
      e.count = std::strtoull(count.c_str(), &end, 10);
      if (count.empty() || *end != '\0' || count[0] == '-' || errno == ERANGE) {
        throw std::runtime_error(path + ":" + std::to_string(n + 1) + ": element '" + e.name +
                                 "': count '" + count + "' is not a non-negative integer");
      }
      elements.push_back(e);
    } else if (key == "property" && !elements.empty()) {
      std::string type;
      ss >> type;
      if (type == "list") ss >> type;  // the count's type: a list holds at least its count
      static const std::pair<const char*, int> kSizes[] = {
          {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
          {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
          {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
      int size = 1;
      for (const auto& [name, bytes] : kSizes) size = type == name ? bytes : size;
      elements.back().least_bytes += ascii ? 2 : static_cast<uint64_t>(size);
    } else if (key == "end_header") {
      ended = true;
    }
  }
  if (!ended) throw std::runtime_error(path + ": the PLY header has no end_header line");
  const uint64_t after = file_bytes - std::min(file_bytes, header_bytes);
  for (const Element& e : elements) {
    if (e.least_bytes > 0 && e.count > after / e.least_bytes) {
      throw std::runtime_error(path + ": element '" + e.name + "' of " + std::to_string(e.count) +
                               " cannot be in the " + std::to_string(after) +
                               " bytes after the header");
    }
  }
}

PointCloud3 ReadPly(const std::string& path) {
  CheckPlyCounts(path);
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
