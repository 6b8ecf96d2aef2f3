#include "strnav/common/parallel_for.h"

#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

namespace strnav {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceOnAnyThreadCount) {
  for (int threads : {1, 2, 3, 8}) {
    for (size_t grain : {size_t{1}, size_t{7}, size_t{256}}) {
      std::vector<int> hits(1000, 0);
      ParallelFor(
          hits.size(), threads, [&](size_t i) { ++hits[i]; }, grain);
      for (size_t i = 0; i < hits.size(); ++i) ASSERT_EQ(hits[i], 1) << i << " " << threads;
    }
  }
  ParallelFor(0, 4, [](size_t) { FAIL() << "no index in an empty range"; });
}

TEST(ParallelFor, WorkersAreNumberedAndLimitedByTheGrain) {
  std::vector<int> worker_of(600, -1);
  ParallelFor(
      worker_of.size(), 4, [&](size_t i, int w) { worker_of[i] = w; }, 256);
  // 600 / 256 = 2 workers at most, numbered 0 and 1.
  for (int w : worker_of) {
    EXPECT_GE(w, 0);
    EXPECT_LE(w, 1);
  }
  std::vector<int> small(255, -1);
  ParallelFor(
      small.size(), 4, [&](size_t i, int w) { small[i] = w; }, 256);
  for (int w : small) EXPECT_EQ(w, 0);  // fewer than a grain: the calling thread alone
}

TEST(ParallelFor, RethrowsTheFirstExceptionAndStops) {
  std::atomic<int> calls{0};
  EXPECT_THROW(ParallelFor(100000, 2,
                           [&](size_t i) {
                             ++calls;
                             if (i == 4) throw std::runtime_error("x");
                           }),
               std::runtime_error);
  EXPECT_LT(calls.load(), 100000);
  EXPECT_THROW(ParallelFor(10, 1,
                           [](size_t i) {
                             if (i == 9) throw std::invalid_argument("y");
                           }),
               std::invalid_argument);
}

}  // namespace
}  // namespace strnav
