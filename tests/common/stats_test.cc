#include "strnav/common/stats.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace strnav {
namespace {

TEST(Percentile, InterpolatesBetweenOrderStatistics) {
  const std::vector<double> v = {4, 1, 3, 2};  // unsorted: sorted 1 2 3 4
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.25), 1.75);  // pos 0.75 between 1 and 2
  EXPECT_DOUBLE_EQ(Percentile({7, 5, 9}, 0.5), 7.0);
  std::vector<double> hundred;
  for (int i = 100; i >= 0; --i) hundred.push_back(i);
  EXPECT_DOUBLE_EQ(Percentile(hundred, 0.99), 99.0);
  EXPECT_DOUBLE_EQ(Percentile({3.0}, 0.99), 3.0);
  EXPECT_TRUE(std::isnan(Percentile({}, 0.5)));
  EXPECT_EQ(Percentile({}, 0.5, 0.0), 0.0);  // the closed loop's metrics without solves
}

}  // namespace
}  // namespace strnav
