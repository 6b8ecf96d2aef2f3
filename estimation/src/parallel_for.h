// A deterministic parallel loop for the estimation sources (icp3d.cc, lio.cc).
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace strnav::estimation {

// f(i, thread) for i in [0, n) on `threads` threads (fewer for n < 256 per thread), each on
// one contiguous range, so the result does not depend on the thread count when f(i, .)
// writes only slot i; `thread` (0 .. threads - 1) indexes per-thread scratch buffers.
template <typename F>
void ParallelFor(size_t n, int threads, F&& f) {
  const size_t t = std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(threads), n / 256));
  if (t <= 1) {
    for (size_t i = 0; i < n; ++i) f(i, 0);
    return;
  }
  std::vector<std::thread> pool;
  const size_t chunk = (n + t - 1) / t;
  for (size_t k = 0; k < t; ++k) {
    const size_t b = k * chunk, e = std::min(n, b + chunk);
    pool.emplace_back([b, e, k, &f] {
      for (size_t i = b; i < e; ++i) f(i, static_cast<int>(k));
    });
  }
  for (auto& th : pool) th.join();
}

}  // namespace strnav::estimation
