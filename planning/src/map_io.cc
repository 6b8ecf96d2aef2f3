#include "strnav/planning/map_io.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>

#include "image_io.h"
#include "strnav/common/atomic_file.h"
#include "strnav/common/params.h"
#include "strnav/common/text_lines.h"
#include "strnav/common/yaml_reader.h"

namespace strnav::planning {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& file, const std::string& what) {
  throw std::runtime_error(file + ": " + what);
}

template <typename T>
T Get(const YAML::Node& root, const char* key, const std::string& file) {
  const YAML::Node n = root[key];
  if (!n) Fail(file, std::string(key) + ": missing");
  std::string error;
  if (auto v = yaml::Convert<T>(n, &error)) return *v;
  yaml::Fail(file, n.Mark(), std::string(key) + ": bad value (" + error + ")");
}

// The keys map_server and Nav2 read; a warning names the others (ignored).
void CheckKeys(const YAML::Node& root, const std::string& file,
               std::vector<std::string>* warnings) {
  static const std::set<std::string> kKnown = {"image",           "resolution",  "origin", "negate",
                                               "occupied_thresh", "free_thresh", "mode"};
  std::string names;
  YAML::Mark first;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (kKnown.count(key) > 0) continue;
    if (names.empty()) first = kv.first.Mark();
    names += (names.empty() ? "" : ", ") + key;
  }
  if (names.empty()) return;
  const std::string w =
      yaml::Where(file, first) + ": ignored keys map_server does not read: " + names;
  if (warnings != nullptr) {
    warnings->push_back(w);
  } else {
    std::fprintf(stderr, "warning: %s\n", w.c_str());
  }
}

// A finite number of a known key within [lo, hi], or the file:line: key: error.
double Number(const YAML::Node& root, const char* key, const std::string& file, double lo,
              double hi) {
  const double v = Get<double>(root, key, file);
  if (!std::isfinite(v) || v < lo || v > hi) {
    yaml::Fail(file, root[key].Mark(),
               fmt::format("{}: {} is not within [{}, {}]", key, v, lo, hi));
  }
  return v;
}

}  // namespace

OccupancyGrid LoadRosMap(const std::string& yaml_path, std::vector<std::string>* warnings) {
  const YAML::Node root = yaml::LoadFile(yaml_path);
  if (!root.IsMap()) Fail(yaml_path, "not a YAML mapping of map_server keys");
  CheckKeys(root, yaml_path, warnings);
  const std::string image = Get<std::string>(root, "image", yaml_path);
  const double resolution = Number(root, "resolution", yaml_path, 1e-4, 1000.0);
  const std::vector<double> origin = Get<std::vector<double>>(root, "origin", yaml_path);
  if (origin.size() != 3 || !std::isfinite(origin[0]) || !std::isfinite(origin[1]) ||
      !std::isfinite(origin[2]) || std::abs(origin[0]) > 1e7 || std::abs(origin[1]) > 1e7) {
    yaml::Fail(yaml_path, root["origin"].Mark(),
               "origin: must be 3 finite numbers [x, y, yaw], |x|, |y| <= 1e7 m");
  }
  bool negate = false;
  if (const YAML::Node n = root["negate"]) {
    // map_server writes 0 or 1; Nav2 also reads true and false.
    std::string error;
    if (auto i = yaml::Convert<int>(n, &error); i && (*i == 0 || *i == 1)) {
      negate = *i == 1;
    } else if (auto b = yaml::Convert<bool>(n, &error)) {
      negate = *b;
    } else {
      yaml::Fail(yaml_path, n.Mark(), "negate: must be 0, 1, true or false");
    }
  }
  const double occupied = Number(root, "occupied_thresh", yaml_path, 0.0, 1.0);
  const double free = Number(root, "free_thresh", yaml_path, 0.0, 1.0);
  if (free > occupied) {
    yaml::Fail(yaml_path, root["free_thresh"].Mark(),
               fmt::format("free_thresh: {} is above occupied_thresh {}", free, occupied));
  }
  const std::string mode = root["mode"] ? Get<std::string>(root, "mode", yaml_path) : "trinary";
  if (mode != "trinary" && mode != "scale" && mode != "raw") {
    yaml::Fail(yaml_path, root["mode"].Mark(),
               "mode: '" + mode + "' is not one of trinary, scale, raw");
  }

  fs::path image_path(image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  if (!fs::exists(image_path)) {
    yaml::Fail(yaml_path, root["image"].Mark(),
               "image: '" + image_path.string() + "' not found (no such file)");
  }
  if (!fs::is_regular_file(image_path)) {
    yaml::Fail(yaml_path, root["image"].Mark(),
               "image: '" + image_path.string() + "': not a regular file");
  }
  const image::Image8 img = image::Decode(image_path.string(), kMaxMapCells);
  const int channels = img.channels;
  const bool has_alpha = channels == 4 || channels == 2;
  const int color_channels = has_alpha ? channels - 1 : channels;
  const bool scale = mode == "scale", raw = mode == "raw";

  OccupancyGrid grid(img.width, img.height, resolution, origin[0], origin[1], Cell::kUnknown,
                     origin[2]);
  for (int r = 0; r < img.height; ++r) {
    const uint8_t* px = img.Row(r);
    const int row = img.height - 1 - r;  // image top = grid top
    for (int c = 0; c < img.width; ++c) {
      int sum = 0;
      for (int k = 0; k < color_channels; ++k) sum += px[c * channels + k];
      const double p = static_cast<double>(sum) / color_channels;
      Cell v = Cell::kUnknown;
      if (scale && has_alpha && px[c * channels + channels - 1] == 0) {
        v = Cell::kUnknown;
      } else {
        const double occ =
            raw ? (p <= 100.0 ? p / 100.0 : -1.0) : (negate ? p / 255.0 : (255.0 - p) / 255.0);
        if (occ < 0.0) {
          v = Cell::kUnknown;  // raw: above 100
        } else if (occ > occupied) {
          v = Cell::kOccupied;
        } else if (occ < free) {
          v = Cell::kFree;
        }
      }
      grid.set({c, row}, v);
    }
  }
  return grid;
}

void SaveRosMap(const std::string& yaml_path, const OccupancyGrid& grid,
                const std::string& image_format) {
  if (image_format != "pgm" && image_format != "png") {
    Fail(yaml_path, "image_format = '" + image_format + "' (expected pgm or png)");
  }
  const fs::path image = fs::path(yaml_path).replace_extension("." + image_format);
  std::vector<uint8_t> img(static_cast<size_t>(grid.width()) * grid.height());
  for (int r = 0; r < grid.height(); ++r) {
    uint8_t* px = img.data() + static_cast<size_t>(grid.height() - 1 - r) * grid.width();
    for (int c = 0; c < grid.width(); ++c) {
      const Cell v = grid.at({c, r});
      px[c] = v == Cell::kFree ? 254 : v == Cell::kOccupied ? 0 : 205;
    }
  }
  std::string encoded;
  try {
    encoded = image_format == "png"
                  ? image::EncodePng(img.data(), grid.width(), grid.height(), 1, grid.width())
                  : image::EncodePgm(img.data(), grid.width(), grid.height(), grid.width());
  } catch (const std::runtime_error& e) {
    Fail(image.string(), e.what());
  }
  std::ostringstream y;
  y.precision(17);
  y << "image: " << image.filename().string()
    << "\nmode: trinary\nresolution: " << grid.resolution_m() << "\norigin: [" << grid.origin_x_m()
    << ", " << grid.origin_y_m() << ", " << grid.origin_yaw_rad()
    << "]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.19\n";
  WriteFileAtomic(image.string(), encoded);
  WriteFileAtomic(yaml_path, y.str());
}

OccupancyGrid LoadMovingAiMap(const std::string& path) {
  text::RequireRegularFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) Fail(path, "cannot open");
  std::string line;
  int line_no = 0;
  auto next = [&]() {
    if (!std::getline(in, line)) return false;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  };
  auto fail_line = [&](const std::string& what) {
    Fail(path, "line " + std::to_string(line_no) + ": " + what);
  };
  int width = -1, height = -1;
  bool type_ok = false;
  while (next()) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "type") {
      std::string t;
      ss >> t;
      if (t != "octile") fail_line("type '" + t + "' (expected octile)");
      type_ok = true;
    } else if (key == "height") {
      if (!(ss >> height) || height <= 0) fail_line("bad height");
    } else if (key == "width") {
      if (!(ss >> width) || width <= 0) fail_line("bad width");
    } else if (key == "map") {
      break;
    } else {
      fail_line("unexpected header line '" + line + "'");
    }
  }
  if (!type_ok || width <= 0 || height <= 0) {
    Fail(path, "missing header (type octile, height, width, map)");
  }
  // The declared size against the file's before anything is allocated.
  const long long cells = static_cast<long long>(width) * height;
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (cells > kMaxMapCells || ec || static_cast<unsigned long long>(cells) > bytes) {
    Fail(path, "truncated or oversized: width " + std::to_string(width) + " x height " +
                   std::to_string(height) + " cells, the file has " + std::to_string(bytes) +
                   " bytes (at most " + std::to_string(kMaxMapCells) + " cells are read)");
  }
  OccupancyGrid grid(width, height, 1.0, 0.0, 0.0, Cell::kOccupied);
  for (int y = 0; y < height; ++y) {
    if (!next())
      Fail(path, "truncated: " + std::to_string(y) + " of " + std::to_string(height) + " map rows");
    if (static_cast<int>(line.size()) != width) {
      fail_line("row has " + std::to_string(line.size()) + " characters, expected " +
                std::to_string(width));
    }
    for (int x = 0; x < width; ++x) {
      const char ch = line[x];
      // Sturtevant 2012: . G passable, S swamp (passable), @ O out of bounds, T trees,
      // W water.
      if (std::strchr(".GS@OTW", ch) == nullptr || ch == '\0') {
        fail_line(std::string("column ") + std::to_string(x) + ": '" + ch +
                  "' is not a map character (. G S @ O T W)");
      }
      grid.set({x, y}, (ch == '.' || ch == 'G' || ch == 'S') ? Cell::kFree : Cell::kOccupied);
    }
  }
  while (next()) {
    if (line.find_first_not_of(" \t") != std::string::npos)
      fail_line("more map rows than height " + std::to_string(height));
  }
  return grid;
}

std::vector<MovingAiScenario> LoadMovingAiScenarios(const std::string& path) {
  text::RequireRegularFile(path);
  std::ifstream in(path);
  if (!in) Fail(path, "cannot open");
  std::string line;
  int line_no = 0;
  std::vector<MovingAiScenario> out;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    if (line_no == 1) {
      if (line.rfind("version", 0) != 0) Fail(path, "line 1: expected 'version 1'");
      continue;
    }
    std::istringstream ss(line);
    MovingAiScenario s;
    if (!(ss >> s.bucket >> s.map >> s.width >> s.height >> s.start_x >> s.start_y >> s.goal_x >>
          s.goal_y >> s.optimal_length)) {
      Fail(path, "line " + std::to_string(line_no) +
                     ": expected 'bucket map W H sx sy gx gy "
                     "optimal_length', got '" +
                     line + "'");
    }
    // The map's size as MovingAI's maps have it (up to a few thousand cells a side), the
    // cells on it, and a length a path on it can have (each cell once: W H sqrt 2).
    const std::string at = "line " + std::to_string(line_no) + ": ";
    if (s.width < 1 || s.height < 1 || s.width > 100000 || s.height > 100000) {
      Fail(path, at + "map size " + std::to_string(s.width) + " x " + std::to_string(s.height) +
                     " is not within 1 to 100000 a side");
    }
    for (const auto& [what, x, y] :
         {std::tuple{"start", s.start_x, s.start_y}, std::tuple{"goal", s.goal_x, s.goal_y}}) {
      if (x < 0 || y < 0 || x >= s.width || y >= s.height) {
        Fail(path, at + what + " (" + std::to_string(x) + ", " + std::to_string(y) +
                       ") lies outside the " + std::to_string(s.width) + " x " +
                       std::to_string(s.height) + " map");
      }
    }
    const double longest = std::sqrt(2.0) * s.width * static_cast<double>(s.height);
    if (!(s.optimal_length >= 0.0 && s.optimal_length <= longest)) {
      Fail(path, at + "optimal length " + params::Shortest(s.optimal_length) +
                     " is not within [0, " + params::Shortest(longest) + "]");
    }
    out.push_back(s);
  }
  if (out.empty()) Fail(path, "no scenario (an empty .scen file)");
  return out;
}

}  // namespace strnav::planning
