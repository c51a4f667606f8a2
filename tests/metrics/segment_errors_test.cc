#include "metrics/segment_errors.h"

#include <cmath>

#include <gtest/gtest.h>

#include "metrics/protocol.h"
#include "metrics/synthetic_drive.h"

namespace vo {
namespace {


// Scales every estimated position by s: on a segment the error pose is
// [I | (1 - s) R_gt^T t_gt], so t_err = |1 - s| |t_gt| / L with no rotation error.
TEST(SegmentErrors, ConstantScaleBiasGivesScaledTranslationError) {
  const Trajectory gt = StraightDrive(1000, 1.0);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation *= 1.05;
  const std::vector<SegmentError> segments = ComputeSegmentErrors(gt, est);
  ASSERT_FALSE(segments.empty());
  for (const SegmentError& s : segments) {
    // End = first frame strictly beyond L metres: L + 1 frames at 1 m/frame.
    EXPECT_EQ(s.last - s.first, static_cast<std::size_t>(s.length_m) + 1);
    EXPECT_NEAR(s.t_err, 0.05 * (s.length_m + 1.0) / s.length_m, 1e-12);
    EXPECT_NEAR(s.r_err, 0.0, 1e-12);
  }
  // Starts 0, 10, ..., 990; a start f has a segment of length L when f + L + 1 <= 999.
  std::size_t expected = 0;
  for (std::size_t f = 0; f < 1000; f += 10) {
    for (double length : SegmentOptions{}.lengths_m) {
      if (f + static_cast<std::size_t>(length) + 1 <= 999) ++expected;
    }
  }
  EXPECT_EQ(segments.size(), expected);
}

// Every estimated step turns by an extra yaw delta: after n steps the estimate
// has rotated by n delta and its position is sum_k Ry(k delta) e_z.
TEST(SegmentErrors, ConstantYawDriftGivesClosedFormErrors) {
  const double delta = 1e-3;
  const Trajectory gt = StraightDrive(400, 1.0);
  std::vector<Rigid3d> steps(399, Rigid3d(Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                          Eigen::Vector3d(0, 0, 1)));
  const Trajectory est = ChainRelativePoses(steps);
  SegmentOptions options;
  options.lengths_m = {100};
  const std::vector<SegmentError> segments = ComputeSegmentErrors(gt, est, options);
  ASSERT_EQ(segments.size(), 30u);  // starts 0..290 have frame f + 101 <= 399
  const double n = 101;
  const double sum_cos = std::sin(n * delta / 2) * std::cos((n - 1) * delta / 2) / std::sin(delta / 2);
  const double sum_sin = std::sin(n * delta / 2) * std::sin((n - 1) * delta / 2) / std::sin(delta / 2);
  const double expected_translation = std::hypot(sum_sin, n - sum_cos);
  for (const SegmentError& s : segments) {
    EXPECT_NEAR(s.r_err, n * delta / 100.0, 1e-10);
    EXPECT_NEAR(s.t_err, expected_translation / 100.0, 1e-10);
  }
}

// A sideways jump of c metres at one frame: segments spanning it see an error
// of exactly c (the error pose is [I | t_gt - t_est]); the others see none.
TEST(SegmentErrors, LateralJumpCostsOnlySpanningSegments) {
  const double c = 2.0;
  const std::size_t jump = 250;
  const Trajectory gt = StraightDrive(600, 1.0);
  Trajectory est = gt;
  for (std::size_t i = jump; i < est.size(); ++i) est.poses[i].translation.x() += c;
  for (const SegmentError& s : ComputeSegmentErrors(gt, est)) {
    const bool spans = s.first < jump && s.last >= jump;
    EXPECT_NEAR(s.t_err, spans ? c / s.length_m : 0.0, 1e-12);
    EXPECT_NEAR(s.r_err, 0.0, 1e-12);
  }
}

// A constant lateral offset of the whole estimate disappears with the
// first-frame re-basing every protocol applies.
TEST(SegmentErrors, ConstantLateralOffsetIsRemovedByRebasing) {
  const Trajectory gt = StraightDrive(300, 1.0);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation.x() += 3.0;
  const SequenceEvaluation eval = EvaluateSequence(gt, est, ZeroVoProtocol(), Alignment::kNone);
  EXPECT_NEAR(*eval.scores.ate, 0.0, 1e-12);
  EXPECT_NEAR(*eval.scores.t_err, 0.0, 1e-12);
}

TEST(SegmentErrors, NoSegmentWhenShorterThanShortestLength) {
  const Trajectory gt = StraightDrive(100, 1.0);  // 99 m
  EXPECT_TRUE(ComputeSegmentErrors(gt, gt).empty());
}

TEST(SegmentErrors, EndIsStrictlyBeyondTheLength) {
  // Frame 100 is exactly 100 m from frame 0: not beyond, so the end is 101.
  const Trajectory gt = StraightDrive(102, 1.0);
  SegmentOptions options;
  options.lengths_m = {100};
  const std::vector<SegmentError> segments = ComputeSegmentErrors(gt, gt, options);
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_EQ(segments[0].first, 0u);
  EXPECT_EQ(segments[0].last, 101u);
}

TEST(SegmentErrors, StartsFollowFrameIdsWhenGiven) {
  EXPECT_EQ(SegmentStarts(25, 10), (std::vector<std::size_t>{0, 10, 20}));
  // An estimate that starts at frame 2 (kitti-odom-eval example files).
  std::vector<std::int64_t> ids;
  for (std::int64_t i = 2; i < 27; ++i) ids.push_back(i);
  EXPECT_EQ(SegmentStarts(25, 10, ids), (std::vector<std::size_t>{8, 18}));
}

class FastSegmentSearch : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(FastSegmentSearch, EqualsBruteForceScanWithStopsAndReversals) {
  const Trajectory gt = RandomDrive(3000, GetParam());
  const Trajectory est = NoisyEstimate(gt, GetParam() + 1000);
  SegmentOptions options;
  options.lengths_m = {10, 50, 100, 200, 400, 800};
  const std::vector<SegmentError> fast = ComputeSegmentErrors(gt, est, options);
  const std::vector<SegmentError> brute = ComputeSegmentErrorsBruteForce(gt, est, options);
  ASSERT_EQ(fast.size(), brute.size());
  ASSERT_FALSE(fast.empty());
  for (std::size_t i = 0; i < fast.size(); ++i) {
    EXPECT_EQ(fast[i].first, brute[i].first);
    EXPECT_EQ(fast[i].last, brute[i].last);
    EXPECT_EQ(fast[i].length_m, brute[i].length_m);
    EXPECT_EQ(fast[i].t_err, brute[i].t_err);
    EXPECT_EQ(fast[i].r_err, brute[i].r_err);
  }
}

INSTANTIATE_TEST_SUITE_P(RandomDrives, FastSegmentSearch, ::testing::Values(1u, 2u, 3u, 4u, 5u, 6u, 7u, 8u));

TEST(ErrorsPerLength, AveragesEachLengthBucket) {
  std::vector<SegmentError> segments(3);
  segments[0].length_m = 100;
  segments[0].t_err = 0.01;
  segments[1].length_m = 100;
  segments[1].t_err = 0.03;
  segments[2].length_m = 200;
  segments[2].t_err = 0.05;
  SegmentOptions options;
  options.lengths_m = {100, 200, 300};
  const std::vector<LengthErrors> buckets = ErrorsPerLength(segments, options);
  ASSERT_EQ(buckets.size(), 3u);
  EXPECT_EQ(buckets[0].segments, 2u);
  EXPECT_DOUBLE_EQ(buckets[0].t_err, 0.02);
  EXPECT_EQ(buckets[1].segments, 1u);
  EXPECT_EQ(buckets[2].segments, 0u);
}

}  // namespace
}  // namespace vo
