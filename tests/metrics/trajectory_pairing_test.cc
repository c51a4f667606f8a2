#include "metrics/trajectory_pairing.h"

#include <cmath>

#include <gtest/gtest.h>

#include "util/input_error.h"

namespace vo {
namespace {

// Constant velocity along a line and constant turn rate about a fixed axis:
// SE(3) interpolation (slerp + linear) reproduces it exactly between samples.
Rigid3d Analytic(double t_s) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, -0.1).normalized();
  return Rigid3d(Eigen::AngleAxisd(0.3 * t_s, axis).toRotationMatrix(), Eigen::Vector3d(2.0 * t_s, -0.5 * t_s, 10.0));
}

Trajectory Sampled(std::int64_t start_ns, std::int64_t step_ns, std::size_t count) {
  Trajectory t;
  for (std::size_t i = 0; i < count; ++i) {
    const std::int64_t stamp = start_ns + static_cast<std::int64_t>(i) * step_ns;
    t.t_ns.push_back(stamp);
    t.poses.push_back(Analytic(static_cast<double>(stamp) * 1e-9));
  }
  return t;
}

TEST(InterpolatePose, HalfwayIsHalfTheRotationAndTheMidpoint) {
  const Rigid3d a = Analytic(1.0), b = Analytic(2.0);
  const Rigid3d mid = InterpolatePose(a, 1'000'000'000, b, 2'000'000'000, 1'500'000'000);
  const Rigid3d expected = Analytic(1.5);
  EXPECT_LT((mid.rotation - expected.rotation).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((mid.translation - expected.translation).norm(), 1e-12);
  EXPECT_EQ(InterpolatePose(a, 0, b, 10, 0).translation, a.translation);
  EXPECT_EQ(InterpolatePose(a, 0, b, 10, 10).translation, b.translation);
}

// A 30 Hz estimate against 100 Hz GT, stamps never equal: every estimate pose
// gets the GT pose at its own stamp, not the nearest GT sample's.
TEST(InterpolateGt, EstimateAtAnotherRateGetsGtAtItsOwnStamps) {
  const Trajectory gt = Sampled(0, 10'000'000, 1001);            // 0 .. 10 s
  const Trajectory est = Sampled(3'333'333, 33'333'333, 290);    // 3.3 ms in, 30 Hz
  PairingOptions o;
  o.interpolate_gt = true;
  const TrajectoryPair pair = PairTrajectories(gt, est, o, "gt", "est");
  EXPECT_EQ(pair.method, PairingMethod::kInterpolated);
  EXPECT_EQ(pair.matched(), 290u);
  EXPECT_EQ(pair.not_interpolated, 0u);
  EXPECT_EQ(pair.largest_interpolation_gap_ns, 10'000'000);
  EXPECT_EQ(pair.max_interpolation_gap_ns, 20'000'000);  // twice the median GT step
  for (std::size_t i = 0; i < pair.matched(); ++i) {
    ASSERT_LT((pair.gt.poses[i].translation - pair.est.poses[i].translation).norm(), 1e-9) << i;
    ASSERT_LT((pair.gt.poses[i].rotation - pair.est.poses[i].rotation).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  // Nearest stamps would be off by up to 5 ms of motion (2 m/s: 1 cm).
  o.interpolate_gt = false;
  o.max_time_difference_ns = 6'000'000;
  const TrajectoryPair nearest = PairTrajectories(gt, est, o, "gt", "est");
  double worst = 0;
  for (std::size_t i = 0; i < nearest.matched(); ++i) {
    worst = std::max(worst, (nearest.gt.poses[i].translation - nearest.est.poses[i].translation).norm());
  }
  EXPECT_GT(worst, 5e-3);
}

TEST(InterpolateGt, GapsAndStampsOutsideGtAreNotPaired) {
  Trajectory gt = Sampled(0, 10'000'000, 301);  // 0 .. 3 s
  // A 0.5 s hole between 1.0 and 1.5 s.
  Trajectory holed;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    if (gt.t_ns[i] > 1'000'000'000 && gt.t_ns[i] < 1'500'000'000) continue;
    holed.poses.push_back(gt.poses[i]);
    holed.t_ns.push_back(gt.t_ns[i]);
  }
  const Trajectory est = Sampled(-95'000'000, 50'000'000, 70);  // -0.095 .. 3.355 s
  PairingOptions o;
  o.interpolate_gt = true;
  const TrajectoryPair pair = PairTrajectories(holed, est, o, "gt", "est");
  // Outside [0, 3] s: 2 before, 8 after; inside the hole (1.0, 1.5): 10.
  EXPECT_EQ(pair.not_interpolated, 2u + 8u + 10u);
  EXPECT_EQ(pair.matched(), 70u - 20u);
  EXPECT_EQ(pair.largest_interpolation_gap_ns, 10'000'000);
  // With the limit raised, the hole is interpolated across and reported.
  o.max_interpolation_gap_ns = 1'000'000'000;
  const TrajectoryPair across = PairTrajectories(holed, est, o, "gt", "est");
  EXPECT_EQ(across.not_interpolated, 10u);
  EXPECT_EQ(across.largest_interpolation_gap_ns, 500'000'000);
}

TEST(InterpolateGt, NeedsStampsOnBothSides) {
  Trajectory gt = Sampled(0, 10'000'000, 10);
  Trajectory est = gt;
  est.t_ns.clear();
  PairingOptions o;
  o.interpolate_gt = true;
  try {
    PairTrajectories(gt, est, o, "gt.txt", "est.txt");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--interpolate-gt: est.txt or gt.txt has no timestamps", 0), 0u) << e.what();
  }
}

TEST(TimeCrop, KeepsThePairsInsideTheRangeInclusive) {
  const Trajectory gt = Sampled(0, 100'000'000, 51);  // 0 .. 5 s
  PairingOptions o;
  o.t_start_ns = 1'000'000'000;
  o.t_end_ns = 2'000'000'000;
  const TrajectoryPair pair = PairTrajectories(gt, gt, o, "gt", "est");
  EXPECT_EQ(pair.matched(), 11u);
  EXPECT_EQ(pair.cropped, 40u);
  EXPECT_EQ(pair.gt.t_ns.front(), 1'000'000'000);
  EXPECT_EQ(pair.gt.t_ns.back(), 2'000'000'000);
}

std::string CropMessage(const Trajectory& gt, const Trajectory& est, const PairingOptions& o) {
  try {
    PairTrajectories(gt, est, o, "gt.txt", "est.txt");
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(TimeCrop, ACropThatKeepsNothingOrHasNoStampsIsAnOptionError) {
  const Trajectory gt = Sampled(0, 100'000'000, 51);
  PairingOptions o;
  o.t_start_ns = 7'000'000'000;
  EXPECT_EQ(CropMessage(gt, gt, o).rfind("--t-start 7.000000: keeps 0 of 51 pairs of est.txt; expected at least 2", 0),
            0u)
      << CropMessage(gt, gt, o);
  o.t_end_ns = 8'000'000'000;
  EXPECT_EQ(CropMessage(gt, gt, o).rfind("--t-start/--t-end 7.000000/8.000000: keeps 0", 0), 0u);
  Trajectory unstamped = gt;
  unstamped.t_ns.clear();
  EXPECT_NE(CropMessage(unstamped, unstamped, o).find("have no timestamps"), std::string::npos);
}

}  // namespace
}  // namespace vo
