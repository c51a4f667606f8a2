#include "metrics/trajectory_errors.h"

#include <cmath>

#include <gtest/gtest.h>

#include "metrics/synthetic_drive.h"

namespace vo {
namespace {


TEST(Ate, ScaleBiasOnStraightDrive) {
  // |p_G - p_E| = 0.05 i at frame i, so ATE = 0.05 sqrt(sum i^2 / N).
  const std::size_t n = 101;
  const Trajectory gt = StraightDrive(n, 1.0);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation *= 1.05;
  const double sum_sq = (n - 1.0) * n * (2.0 * n - 1.0) / 6.0;
  EXPECT_NEAR(AbsoluteTrajectoryError(gt, est), 0.05 * std::sqrt(sum_sq / n), 1e-12);
}

TEST(ScaleError, ReferenceFormUsesEpsAndSkipsStandstill) {
  // Steps: GT 1 m, 1 m, 0 (stop, skipped), 2 m; estimate 1.05, 0.5, 0.3, 2.
  Trajectory gt, est;
  const double gt_z[] = {0, 1, 2, 2, 4};
  const double est_z[] = {0, 1.05, 1.55, 1.85, 3.85};
  for (int i = 0; i < 5; ++i) {
    gt.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, gt_z[i]));
    est.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, est_z[i]));
  }
  const double eps = 1e-4;
  const double e1 = 1 - (1 + eps) / (1.05 + eps);
  const double e2 = 1 - (0.5 + eps) / (1 + eps);
  const double e4 = 1 - (2 + eps) / (2 + eps);
  EXPECT_NEAR(ScaleErrorReference(gt, est), (e1 + e2 + e4) / 3.0, 1e-12);
  // Printed form: every pair, max(., eps) denominators; the stop step costs 1.
  const double p1 = 1 - 1 / 1.05, p2 = 1 - 0.5 / 1.0, p3 = 1.0, p4 = 0.0;
  EXPECT_NEAR(*ScaleErrorPrinted(gt, est), (p1 + p2 + p3 + p4) / 4.0, 1e-12);
}

TEST(ScaleError, NoMovingStepScoresZeroInTheReferenceForm) {
  const Trajectory still = StraightDrive(10, 0.0);
  EXPECT_EQ(ScaleErrorReference(still, still), 0.0);
  EXPECT_FALSE(ScaleErrorPrinted(StraightDrive(1, 1.0), StraightDrive(1, 1.0)).has_value());
}

TEST(Rpe, FrameDeltaOnScaleBias) {
  // Each 2-frame pair: GT moves 2 m, estimate 2.1 m: translation error 0.1 m.
  const Trajectory gt = StraightDrive(50, 1.0);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation *= 1.05;
  const RpeResult rpe = RelativePoseErrorFrames(gt, est, 2);
  EXPECT_EQ(rpe.translation_m.count, 48u);
  EXPECT_NEAR(rpe.translation_m.rmse, 0.1, 1e-12);
  EXPECT_NEAR(rpe.translation_m.max, 0.1, 1e-12);
  EXPECT_NEAR(rpe.rotation_deg.max, 0.0, 1e-9);
}

TEST(Rpe, DistanceDeltaPicksClosestGtFrameWithinTolerance) {
  // 1 m steps, delta 10 m: starts 0..19 pair with i + 10 (error 1 m); start
  // 20 pairs with the last frame, 9 m away, inside the 1 m tolerance (0.9 m).
  const Trajectory gt = StraightDrive(30, 1.0);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation *= 1.1;
  const RpeResult rpe = RelativePoseErrorDistance(gt, est, 10.0);
  EXPECT_EQ(rpe.translation_m.count, 21u);
  EXPECT_NEAR(rpe.translation_m.mean, (20 * 1.0 + 0.9) / 21.0, 1e-12);
  // Steps of 3 m: a 10 m delta finds 9 m or 12 m, both outside a 5 % tolerance.
  const Trajectory coarse = StraightDrive(30, 3.0);
  EXPECT_EQ(RelativePoseErrorDistance(coarse, coarse, 10.0, 0.05).translation_m.count, 0u);
}

TEST(Rpe, PairsAndSeriesAreWhatTheStatisticsUse) {
  EXPECT_EQ(RpePairsByFrames(5, 2), (IndexPairs{{0, 2}, {1, 3}, {2, 4}}));
  EXPECT_TRUE(RpePairsByFrames(5, 5).empty());
  EXPECT_TRUE(RpePairsByFrames(5, 0).empty());
  const Trajectory gt = StraightDrive(30, 1.0);
  // Start 20 pairs with the last frame (9 m, inside 10 % of 10 m); later starts have no partner.
  const IndexPairs by_distance = RpePairsByDistance(PathDistances(gt), 10.0);
  ASSERT_EQ(by_distance.size(), 21u);
  EXPECT_EQ(by_distance.front(), std::make_pair(std::size_t{0}, std::size_t{10}));
  EXPECT_EQ(by_distance.back(), std::make_pair(std::size_t{20}, std::size_t{29}));
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation *= 1.1;
  RpeSeries series;
  const RpeResult rpe = RelativePoseErrorDistance(gt, est, PathDistances(gt), 10.0, kRpeDistanceTolerance, &series);
  EXPECT_EQ(series.pairs, by_distance);
  ASSERT_EQ(series.translation_m.size(), 21u);
  EXPECT_NEAR(series.translation_m.front(), 1.0, 1e-12);
  EXPECT_NEAR(series.translation_m.back(), 0.9, 1e-12);
  EXPECT_EQ(ComputeStatistics(series.translation_m).mean, rpe.translation_m.mean);
  std::vector<double> t, r;
  RelativePoseErrors(gt, est, by_distance, t, r);
  EXPECT_EQ(t, series.translation_m);
  EXPECT_EQ(r, series.rotation_deg);
}

TEST(Statistics, MatchNumpyDefinitions) {
  const ErrorStatistics s = ComputeStatistics({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_EQ(ComputeStatistics({}).count, 0u);
}

}  // namespace
}  // namespace vo
