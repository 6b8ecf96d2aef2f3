#include "strnav/estimation/voxel_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "k_nearest.h"
#include "voxel_key.h"

namespace strnav::estimation {

VoxelHashMap3::VoxelHashMap3(double point_voxel_m, double cell_m) {
  for (const auto& [name, v] : {std::pair{"point_voxel_m", point_voxel_m}, {"cell_m", cell_m}}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw std::invalid_argument(std::string("VoxelHashMap3: ") + name + " = " +
                                  std::to_string(v) + " must be finite and > 0");
    }
  }
  inv_point_ = 1.0 / point_voxel_m;
  cell_m_ = cell_m;
  inv_cell_ = 1.0 / cell_m;
}

bool VoxelHashMap3::Insert(const Eigen::Vector3d& p) {
  if (!occupied_.insert(detail::VoxelKey(p, inv_point_)).second) return false;
  cells_[detail::VoxelKey(p, inv_cell_)].push_back(p);
  ++size_;
  return true;
}

void VoxelHashMap3::Crop(const Eigen::Vector3d& c, double radius) {
  const double r2 = radius * radius;
  for (auto it = cells_.begin(); it != cells_.end();) {
    std::vector<Eigen::Vector3d>& pts = it->second;
    const auto far = std::stable_partition(pts.begin(), pts.end(), [&](const Eigen::Vector3d& p) {
      return (p - c).squaredNorm() <= r2;
    });
    for (auto p = far; p != pts.end(); ++p) occupied_.erase(detail::VoxelKey(*p, inv_point_));
    size_ -= static_cast<size_t>(pts.end() - far);
    pts.erase(far, pts.end());
    it = pts.empty() ? cells_.erase(it) : std::next(it);
  }
}

void VoxelHashMap3::KNearest(const Eigen::Vector3d& q, int k, double max_distance_m,
                             std::vector<Eigen::Vector3d>* points, std::vector<double>* d2) const {
  points->clear();
  d2->clear();
  if (k <= 0 || !(max_distance_m >= 0.0)) return;
  // The cells the box [q - r, q + r] overlaps, with the squared distance from q to each.
  std::array<std::int64_t, 3> lo{}, hi{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = static_cast<std::int64_t>(std::floor((q[a] - max_distance_m) * inv_cell_));
    hi[a] = static_cast<std::int64_t>(std::floor((q[a] + max_distance_m) * inv_cell_));
  }
  const double r2 = max_distance_m * max_distance_m;
  struct Candidate {
    double d2;
    const std::vector<Eigen::Vector3d>* points;
  };
  thread_local std::vector<Candidate> cand;
  cand.clear();
  for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
      for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
        const std::array<std::int64_t, 3> cell{x, y, z};
        double box2 = 0.0;  // from q to the cell's box
        for (int a = 0; a < 3; ++a) {
          const double b0 = static_cast<double>(cell[a]) * cell_m_, b1 = b0 + cell_m_;
          const double d = q[a] < b0 ? b0 - q[a] : (q[a] > b1 ? q[a] - b1 : 0.0);
          box2 += d * d;
        }
        if (box2 > r2) continue;
        const auto it = cells_.find(detail::VoxelKeyOfCell(x, y, z));
        if (it != cells_.end()) cand.push_back({box2, &it->second});
      }
    }
  }
  std::sort(cand.begin(), cand.end(),
            [](const Candidate& a, const Candidate& b) { return a.d2 < b.d2; });
  double bound = r2;  // a point enters when d2 <= bound; once k are held, when < the k-th
  for (const Candidate& c : cand) {
    if (c.d2 > bound) break;
    for (const Eigen::Vector3d& p : *c.points) {
      const double dist2 = (p - q).squaredNorm();
      const bool full = static_cast<int>(d2->size()) == k;
      if (full ? !(dist2 < bound) : !(dist2 <= bound)) continue;
      if (detail::InsertNearest(k, dist2, p, d2, points)) bound = d2->back();
    }
  }
}

std::vector<Eigen::Vector3d> VoxelHashMap3::Points() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(size_);
  for (const auto& [key, pts] : cells_) out.insert(out.end(), pts.begin(), pts.end());
  return out;
}

}  // namespace strnav::estimation
