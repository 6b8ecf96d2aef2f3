// The voxel of a 3D point as one 64-bit hash key, for the voxel maps of icp3d.cc
// (VoxelDownsample) and voxel_map.cc (the LIO's local map).
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

namespace strnav::estimation::detail {

/// The key of the voxel with integer coordinates (x, y, z): 21 bits each (+-1e6 voxels),
/// packed into 64 bits.
inline std::uint64_t VoxelKeyOfCell(std::int64_t x, std::int64_t y, std::int64_t z) {
  std::uint64_t key = 0;
  for (const std::int64_t c : {x, y, z}) {
    key =
        (key << 21) | (static_cast<std::uint64_t>(c + (std::int64_t{1} << 20)) & ((1u << 21) - 1));
  }
  return key;
}

/// The key of the voxel holding p: floor(p / voxel) per axis; `inv_voxel_m` is 1 / the
/// voxel edge.
inline std::uint64_t VoxelKey(const Eigen::Vector3d& p, double inv_voxel_m) {
  return VoxelKeyOfCell(static_cast<std::int64_t>(std::floor(p.x() * inv_voxel_m)),
                        static_cast<std::int64_t>(std::floor(p.y() * inv_voxel_m)),
                        static_cast<std::int64_t>(std::floor(p.z() * inv_voxel_m)));
}

}  // namespace strnav::estimation::detail
