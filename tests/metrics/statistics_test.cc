#include "metrics/statistics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vo {
namespace {

// evo's PE.get_statistic over numpy: np.std is the population deviation
// (ddof 0), np.median averages the two middle values of an even count.
TEST(Statistics, EvoDefinitionsOnAnEvenSeries) {
  const Statistics s = ComputeStatistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // sample (n - 1) would be sqrt(5 / 3)
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_TRUE(s.defined());
}

TEST(Statistics, OddSeriesMedianIsTheMiddleValue) {
  const Statistics s = ComputeStatistics({5.0, 1.0, 9.0, 2.0, 7.0});
  EXPECT_DOUBLE_EQ(s.median, 5.0);
  EXPECT_DOUBLE_EQ(s.mean, 4.8);
}

TEST(Statistics, StdIsStableForLargeNearlyEqualErrors) {
  // sum_sq / n - mean^2 would lose every digit here.
  const Statistics s = ComputeStatistics({1e8 + 1.0, 1e8 - 1.0, 1e8 + 1.0, 1e8 - 1.0});
  EXPECT_DOUBLE_EQ(s.std, 1.0);
}

TEST(Statistics, EmptySeriesIsUndefined) {
  const Statistics s = ComputeStatistics({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_FALSE(s.defined());
}

}  // namespace
}  // namespace vo
