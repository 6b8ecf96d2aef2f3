// The one parallel loop of strnav: the tuner's and the floor's evaluations (a few, long,
// uneven) and the ICP's and the LIO's per-point work (many, short) both run on it.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace strnav {

/// Calls f(i, worker) (or f(i)) for every i in [0, n) on up to `threads` workers, the
/// calling thread one of them. Workers take the next `grain` consecutive indices in
/// turn, so uneven work is balanced; with fewer than `grain` indices per worker fewer
/// workers start (grain 256 keeps short per-point loops on one thread for small n).
/// `worker` (0 .. workers - 1) indexes per-worker scratch buffers. When f(i, .) writes
/// only what belongs to i, the result does not depend on `threads`. The first
/// exception thrown by f stops the loop and is rethrown once every worker has stopped.
template <typename F>
void ParallelFor(size_t n, int threads, F&& f, size_t grain = 1) {
  grain = std::max<size_t>(1, grain);
  const size_t workers =
      std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(std::max(threads, 1)), n / grain));
  auto call = [&f](size_t i, int worker) {
    if constexpr (std::is_invocable_v<F&, size_t, int>) {
      f(i, worker);
    } else {
      f(i);
    }
  };
  if (workers <= 1) {
    for (size_t i = 0; i < n; ++i) call(i, 0);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](int worker) {
    while (!stop) {
      const size_t begin = next.fetch_add(grain);
      if (begin >= n) return;
      const size_t end = std::min(n, begin + grain);
      try {
        for (size_t i = begin; i < end && !stop; ++i) call(i, worker);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        stop = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (size_t k = 1; k < workers; ++k) pool.emplace_back(work, static_cast<int>(k));
  work(0);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace strnav
