// The running list of the k nearest candidates, for the k-NN searches of icp3d.cc
// (KdTree3) and voxel_map.cc (VoxelHashMap3).
#pragma once

#include <cstddef>
#include <vector>

namespace strnav::estimation::detail {

/// Inserts (dist2, value) into the lists (*d2, *values), sorted by ascending d2, of at
/// most k entries, dropping the farthest when k are held (the caller checked that the
/// candidate belongs: fewer than k held, or dist2 below the k-th); among equal distances
/// the first inserted stays first. True when k are held: d2->back() then bounds the search.
template <typename T>
bool InsertNearest(int k, double dist2, const T& value, std::vector<double>* d2,
                   std::vector<T>* values) {
  size_t pos = d2->size();
  if (static_cast<int>(pos) == k) {
    d2->pop_back();
    values->pop_back();
    --pos;
  }
  while (pos > 0 && (*d2)[pos - 1] > dist2) --pos;
  d2->insert(d2->begin() + static_cast<long>(pos), dist2);
  values->insert(values->begin() + static_cast<long>(pos), value);
  return static_cast<int>(d2->size()) == k;
}

}  // namespace strnav::estimation::detail
