#include "strnav/planning/inflation.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "strnav/common/params.h"

namespace strnav::planning {

int InflationCells(double radius_m, double resolution_m) {
  if (!(radius_m >= 0.0 && radius_m <= kMaxInflation_m)) {
    throw std::invalid_argument("inflation radius_m = " + params::Shortest(radius_m) +
                                " is not within [0, 100] m");
  }
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m)) {
    throw std::invalid_argument("inflation: resolution_m must be finite and > 0");
  }
  // Eq. (1); the small tolerance keeps 0.45 / 0.05 = 9 from rounding up to 10.
  return static_cast<int>(std::ceil(radius_m / resolution_m - 1e-9));
}

namespace {
// Distance in cells to the nearest occupied cell, via OpenCV's exact L2 transform.
cv::Mat CellDistances(const OccupancyGrid& grid) {
  cv::Mat src(grid.height(), grid.width(), CV_8U);
  for (int r = 0; r < grid.height(); ++r) {
    uint8_t* row = src.ptr<uint8_t>(r);
    for (int c = 0; c < grid.width(); ++c) row[c] = grid.at({c, r}) == Cell::kOccupied ? 0 : 255;
  }
  cv::Mat dist;
  cv::distanceTransform(src, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return dist;
}
}  // namespace

OccupancyGrid Inflate(const OccupancyGrid& grid, double radius_m) {
  const int n_ex = InflationCells(radius_m, grid.resolution_m());
  OccupancyGrid out = grid;
  if (n_ex == 0) return out;
  const cv::Mat dist = CellDistances(grid);
  const float limit = static_cast<float>(n_ex) + 1e-4f;
  for (int r = 0; r < grid.height(); ++r) {
    const float* d = dist.ptr<float>(r);
    for (int c = 0; c < grid.width(); ++c) {
      if (grid.at({c, r}) == Cell::kFree && d[c] <= limit) out.set({c, r}, Cell::kOccupied);
    }
  }
  return out;
}

std::vector<float> DistanceField(const OccupancyGrid& grid) {
  const cv::Mat dist = CellDistances(grid);
  std::vector<float> out(static_cast<size_t>(grid.width()) * grid.height());
  const float res = static_cast<float>(grid.resolution_m());
  for (int r = 0; r < grid.height(); ++r) {
    const float* d = dist.ptr<float>(r);
    for (int c = 0; c < grid.width(); ++c)
      out[static_cast<size_t>(r) * grid.width() + c] = d[c] * res;
  }
  return out;
}

}  // namespace strnav::planning
