// An incremental voxel-hash point map with k-nearest-neighbour queries within a radius,
// for the LIO's local map (lio.h): points are inserted and cropped in place, so there is
// no KD-tree to rebuild, and every inserted point is found by the next query.
//
// One point is kept per point voxel (edge point_voxel_m; the first inserted). The points
// are bucketed in cells (edge cell_m) of a hash map. KNearest(q, k, r) visits the cells
// that the box [q - r, q + r] overlaps (at most 2 per axis when cell_m >= 2 r), nearest
// first, and stops at the first cell farther than the current k-th distance: it returns
// exactly the k nearest points within r, i.e. what KdTree3::KNearest (icp3d.h) returns
// on the same points when its k-th is within r.
#pragma once

#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

namespace strnav::estimation {

class VoxelHashMap3 {
 public:
  /// Throws std::invalid_argument unless both edges are finite and > 0.
  VoxelHashMap3(double point_voxel_m, double cell_m);

  /// Adds p unless its point voxel already holds a point (then false). p must be finite.
  bool Insert(const Eigen::Vector3d& p);
  /// Drops the points farther than radius from c (their voxels can be filled again).
  void Crop(const Eigen::Vector3d& c, double radius);

  /// The min(k, number within max_distance_m) nearest points to q among those within
  /// max_distance_m, nearest first, with their squared distances.
  void KNearest(const Eigen::Vector3d& q, int k, double max_distance_m,
                std::vector<Eigen::Vector3d>* points, std::vector<double>* d2) const;

  size_t size() const { return size_; }
  /// Every point (cell by cell; the order is not meaningful).
  std::vector<Eigen::Vector3d> Points() const;

 private:
  double inv_point_, cell_m_, inv_cell_;
  std::unordered_set<std::uint64_t> occupied_;  ///< the point voxels that hold a point
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> cells_;
  size_t size_ = 0;
};

}  // namespace strnav::estimation
