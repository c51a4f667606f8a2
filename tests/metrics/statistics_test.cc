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

// matplotlib's boxplot_stats with its defaults (what rpg_trajectory_evaluation
// draws): np.percentile's linear quartiles, whiskers at the last values within
// 1.5 IQR. [1, 2, 3, 4, 100]: q1 2, median 3, q3 4, IQR 2, so the upper
// whisker stops at 4 (100 > 4 + 3 is an outlier) and the lower at 1.
TEST(BoxSummary, MatplotlibDefaults) {
  const std::optional<BoxSummary> b = ComputeBoxSummary({100.0, 3.0, 1.0, 4.0, 2.0});
  ASSERT_TRUE(b);
  EXPECT_DOUBLE_EQ(b->q1, 2.0);
  EXPECT_DOUBLE_EQ(b->median, 3.0);
  EXPECT_DOUBLE_EQ(b->q3, 4.0);
  EXPECT_DOUBLE_EQ(b->whisker_low, 1.0);
  EXPECT_DOUBLE_EQ(b->whisker_high, 4.0);
  EXPECT_EQ(b->outliers, 1u);
  EXPECT_EQ(b->count, 5u);
  // Even count: np.percentile([1, 2, 3, 4], [25, 50, 75]) = 1.75, 2.5, 3.25.
  const std::optional<BoxSummary> e = ComputeBoxSummary({4.0, 1.0, 3.0, 2.0});
  ASSERT_TRUE(e);
  EXPECT_DOUBLE_EQ(e->q1, 1.75);
  EXPECT_DOUBLE_EQ(e->median, 2.5);
  EXPECT_DOUBLE_EQ(e->q3, 3.25);
  EXPECT_DOUBLE_EQ(e->whisker_low, 1.0);
  EXPECT_DOUBLE_EQ(e->whisker_high, 4.0);
  EXPECT_EQ(e->outliers, 0u);
  // The median agrees with the Statistics median.
  EXPECT_DOUBLE_EQ(e->median, ComputeStatistics({4.0, 1.0, 3.0, 2.0}).median);
  EXPECT_FALSE(ComputeBoxSummary({}));
}

TEST(Statistics, EmptySeriesIsUndefined) {
  const Statistics s = ComputeStatistics({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_FALSE(s.defined());
}

}  // namespace
}  // namespace vo
