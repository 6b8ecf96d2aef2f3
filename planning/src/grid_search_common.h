// What the grid planner's two search cores (A* in grid_planner.cc, Jump Point Search in
// jump_point_search.cc) share: the eight directions, the heuristics in cells and the
// fixed-point open-list keys, the radix heap.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "strnav/planning/grid_planner.h"

namespace strnav::planning::grid_search {

using Clock = std::chrono::steady_clock;
constexpr double kSqrt2 = 1.4142135623730951;
constexpr int32_t kNoDirection = 8;
// Directions 0..7 counter-clockwise from +x; odd ones are diagonal.
constexpr int kDc[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDr[8] = {0, 1, 1, 1, 0, -1, -1, -1};
constexpr double kStep[8] = {1, kSqrt2, 1, kSqrt2, 1, kSqrt2, 1, kSqrt2};

inline double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// The heuristic in cells from (col, row) to the goal.
template <Heuristic kHeuristic>
inline double HeuristicCells(int col, int row, const CellIndex& goal) {
  const double dx = std::abs(col - goal.col), dy = std::abs(row - goal.row);
  if constexpr (kHeuristic == Heuristic::kOctile) {
    return std::max(dx, dy) + (kSqrt2 - 1.0) * std::min(dx, dy);
  } else {
    return std::sqrt(dx * dx + dy * dy);
  }
}

/// f >= 0 in cells as fixed point with 16 fractional bits (see grid_planner.h).
inline uint64_t FixedKey(double f) { return static_cast<uint64_t>(f * 65536.0 + 0.5); }

}  // namespace strnav::planning::grid_search

namespace strnav::planning {

// The open list of both search cores (grid_planner.h describes it).
inline void GridPlanner::RadixHeap::Clear() {
  for (auto& b : buckets_) b.clear();
  last_ = 0;
  size_ = 0;
}

inline void GridPlanner::RadixHeap::Push(uint64_t key, int32_t index) {
  key = std::max(key, last_);  // rounding in f could put a tie an ulp below
  buckets_[Bucket(key, last_)].push_back({key, index});
  ++size_;
}

inline GridPlanner::RadixHeap::Item GridPlanner::RadixHeap::Pop() {
  if (buckets_[0].empty()) {
    // Move the first non-empty bucket down: its smallest key becomes the new last
    // key, and each of its items lands in a lower bucket (at most 64 moves per item).
    int b = 1;
    while (buckets_[b].empty()) ++b;
    std::vector<Item>& from = buckets_[b];
    uint64_t smallest = from.front().key;
    for (const Item& it : from) smallest = std::min(smallest, it.key);
    last_ = smallest;
    for (const Item& it : from) buckets_[Bucket(it.key, last_)].push_back(it);
    from.clear();
  }
  const Item it = buckets_[0].back();
  buckets_[0].pop_back();
  --size_;
  return it;
}

}  // namespace strnav::planning
