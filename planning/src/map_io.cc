#include "strnav/planning/map_io.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "strnav/common/atomic_file.h"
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

void CheckKeys(const YAML::Node& root, const std::string& file) {
  static const std::set<std::string> kKnown = {"image",           "resolution",  "origin", "negate",
                                               "occupied_thresh", "free_thresh", "mode"};
  const auto unknown =
      yaml::UnknownKey(root, [](const std::string& k) { return kKnown.count(k) > 0; });
  if (unknown) {
    yaml::Fail(file, unknown->Mark(), unknown->Scalar() + ": unknown key");
  }
}

}  // namespace

OccupancyGrid LoadRosMap(const std::string& yaml_path) {
  const YAML::Node root = yaml::LoadFile(yaml_path);
  if (!root.IsMap()) Fail(yaml_path, "not a YAML mapping of map_server keys");
  CheckKeys(root, yaml_path);
  const std::string image = Get<std::string>(root, "image", yaml_path);
  const double resolution = Get<double>(root, "resolution", yaml_path);
  const std::vector<double> origin = Get<std::vector<double>>(root, "origin", yaml_path);
  const int negate = root["negate"] ? Get<int>(root, "negate", yaml_path) : 0;
  const double occupied = Get<double>(root, "occupied_thresh", yaml_path);
  const double free = Get<double>(root, "free_thresh", yaml_path);
  const std::string mode = root["mode"] ? Get<std::string>(root, "mode", yaml_path) : "trinary";
  if (!(resolution > 0.0) || !std::isfinite(resolution)) {
    Fail(yaml_path, "resolution = " + std::to_string(resolution) + " must be finite and > 0");
  }
  if (origin.size() != 3 || !std::isfinite(origin[0]) || !std::isfinite(origin[1]) ||
      !std::isfinite(origin[2])) {
    Fail(yaml_path, "origin must be 3 finite numbers [x, y, yaw]");
  }
  if (negate != 0 && negate != 1) Fail(yaml_path, "negate must be 0 or 1");
  if (!(free >= 0.0 && free <= occupied && occupied <= 1.0)) {
    Fail(yaml_path, "need 0 <= free_thresh <= occupied_thresh <= 1, got free_thresh = " +
                        std::to_string(free) + ", occupied_thresh = " + std::to_string(occupied));
  }
  if (mode != "trinary" && mode != "scale" && mode != "raw") {
    Fail(yaml_path, "mode = '" + mode + "' (expected trinary, scale or raw)");
  }

  fs::path image_path(image);
  if (image_path.is_relative()) image_path = fs::path(yaml_path).parent_path() / image_path;
  if (!fs::exists(image_path)) Fail(yaml_path, "image '" + image_path.string() + "' not found");
  const cv::Mat img = cv::imread(image_path.string(), cv::IMREAD_UNCHANGED);
  if (img.empty()) Fail(image_path.string(), "cannot decode the image");
  if (img.depth() != CV_8U) Fail(image_path.string(), "only 8-bit images are supported");
  const int channels = img.channels();
  const int color_channels = channels == 4 ? 3 : (channels == 2 ? 1 : channels);

  OccupancyGrid grid(img.cols, img.rows, resolution, origin[0], origin[1], Cell::kUnknown,
                     origin[2]);
  for (int r = 0; r < img.rows; ++r) {
    const uint8_t* px = img.ptr<uint8_t>(r);
    const int row = img.rows - 1 - r;  // image top = grid top
    for (int c = 0; c < img.cols; ++c) {
      int sum = 0;
      for (int k = 0; k < color_channels; ++k) sum += px[c * channels + k];
      const double p = static_cast<double>(sum) / color_channels;
      const double occ = negate ? p / 255.0 : (255.0 - p) / 255.0;
      Cell v = Cell::kUnknown;
      if (occ > occupied) {
        v = Cell::kOccupied;
      } else if (occ < free) {
        v = Cell::kFree;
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
  cv::Mat img(grid.height(), grid.width(), CV_8U);
  for (int r = 0; r < grid.height(); ++r) {
    uint8_t* px = img.ptr<uint8_t>(grid.height() - 1 - r);
    for (int c = 0; c < grid.width(); ++c) {
      const Cell v = grid.at({c, r});
      px[c] = v == Cell::kFree ? 254 : v == Cell::kOccupied ? 0 : 205;
    }
  }
  std::vector<uint8_t> encoded;
  if (!cv::imencode("." + image_format, img, encoded)) Fail(image.string(), "cannot encode");
  std::ostringstream y;
  y.precision(17);
  y << "image: " << image.filename().string()
    << "\nmode: trinary\nresolution: " << grid.resolution_m() << "\norigin: [" << grid.origin_x_m()
    << ", " << grid.origin_y_m() << ", " << grid.origin_yaw_rad()
    << "]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.19\n";
  WriteFileAtomic(image.string(), std::string(encoded.begin(), encoded.end()));
  WriteFileAtomic(yaml_path, y.str());
}

OccupancyGrid LoadMovingAiMap(const std::string& path) {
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
      grid.set({x, y}, (ch == '.' || ch == 'G' || ch == 'S') ? Cell::kFree : Cell::kOccupied);
    }
  }
  return grid;
}

std::vector<MovingAiScenario> LoadMovingAiScenarios(const std::string& path) {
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
    out.push_back(s);
  }
  return out;
}

}  // namespace strnav::planning
