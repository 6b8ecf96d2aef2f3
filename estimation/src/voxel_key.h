// The voxel of a 3D point as one 64-bit hash key, for the voxel maps of icp3d.cc
// (VoxelDownsample) and lio.cc (the LIO's local map).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace strnav::estimation::detail {

/// floor(p / voxel) per axis, 21 bits each (+-1e6 voxels), packed into 64 bits;
/// `inv_voxel_m` is 1 / the voxel edge.
inline std::uint64_t VoxelKey(const Eigen::Vector3d& p, double inv_voxel_m) {
  std::uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const auto c = static_cast<std::int64_t>(std::floor(p[a] * inv_voxel_m));
    key =
        (key << 21) | (static_cast<std::uint64_t>(c + (std::int64_t{1} << 20)) & ((1u << 21) - 1));
  }
  return key;
}

}  // namespace strnav::estimation::detail
