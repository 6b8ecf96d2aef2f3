#include "strnav/planning/map_render.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "image_io.h"
#include "strnav/common/atomic_file.h"

namespace strnav::planning {

void RenderMapPng(const std::string& png_path, const OccupancyGrid& grid,
                  const std::vector<MapPolyline>& lines, const OccupancyGrid* inflated, int scale) {
  scale = std::max(1, scale);
  cv::Mat img(grid.height(), grid.width(), CV_8UC3);
  for (int r = 0; r < grid.height(); ++r) {
    cv::Vec3b* px = img.ptr<cv::Vec3b>(grid.height() - 1 - r);
    for (int c = 0; c < grid.width(); ++c) {
      const Cell v = grid.at({c, r});
      unsigned char g = v == Cell::kFree ? 255 : v == Cell::kOccupied ? 0 : 160;
      if (v == Cell::kFree && inflated && inflated->at({c, r}) != Cell::kFree) g = 215;
      px[c] = cv::Vec3b(g, g, g);
    }
  }
  if (scale > 1) cv::resize(img, img, cv::Size(), scale, scale, cv::INTER_NEAREST);
  // World -> pixel: through the grid frame (handles the origin yaw).
  const double c0 = std::cos(grid.origin_yaw_rad()), s0 = std::sin(grid.origin_yaw_rad());
  auto pixel = [&](const Eigen::Vector2d& p) {
    const double dx = p.x() - grid.origin_x_m(), dy = p.y() - grid.origin_y_m();
    const double gx = (c0 * dx + s0 * dy) / grid.resolution_m();
    const double gy = (-s0 * dx + c0 * dy) / grid.resolution_m();
    return cv::Point(static_cast<int>(gx * scale), static_cast<int>((grid.height() - gy) * scale));
  };
  for (const MapPolyline& l : lines) {
    const cv::Scalar color(l.rgb[2], l.rgb[1], l.rgb[0]);
    std::vector<cv::Point> pts;
    for (const auto& p : l.points_m) pts.push_back(pixel(p));
    if (pts.size() >= 2) cv::polylines(img, pts, false, color, l.thickness_px, cv::LINE_AA);
    if (!pts.empty()) {
      cv::circle(img, pts.front(), 3 + l.thickness_px, color, cv::FILLED, cv::LINE_AA);
      cv::drawMarker(img, pts.back(), color, cv::MARKER_CROSS, 10 + 2 * l.thickness_px, 2);
    }
  }
  // The legend on top of the lines, in a white box as wide as its longest label.
  constexpr double kFontScale = 0.45;
  constexpr int kRow = 18, kSwatch = 32, kPad = 8;
  int labelled = 0, text_width = 0;
  for (const MapPolyline& l : lines) {
    if (l.label.empty()) continue;
    ++labelled;
    int baseline = 0;
    text_width = std::max(
        text_width,
        cv::getTextSize(l.label, cv::FONT_HERSHEY_SIMPLEX, kFontScale, 1, &baseline).width);
  }
  if (labelled > 0) {
    const cv::Point corner(kSwatch + text_width + kPad, kPad + kRow * labelled);
    cv::rectangle(img, cv::Point(2, 2), corner, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, cv::Point(2, 2), corner, cv::Scalar(0, 0, 0), 1);
  }
  int legend_y = 20;
  for (const MapPolyline& l : lines) {
    if (l.label.empty()) continue;
    const cv::Scalar color(l.rgb[2], l.rgb[1], l.rgb[0]);
    cv::rectangle(img, cv::Point(6, legend_y - 12), cv::Point(26, legend_y - 2), color, cv::FILLED);
    cv::putText(img, l.label, cv::Point(kSwatch, legend_y - 2), cv::FONT_HERSHEY_SIMPLEX,
                kFontScale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    legend_y += kRow;
  }
  std::string encoded;
  try {
    encoded = image::EncodePng(img.data, img.cols, img.rows, 3, img.step, /*bgr=*/true);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(png_path + ": " + e.what());
  }
  WriteFileAtomic(png_path, encoded);
}

}  // namespace strnav::planning
