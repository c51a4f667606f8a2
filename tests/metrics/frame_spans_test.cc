#include "metrics/frame_spans.h"

#include <gtest/gtest.h>

#include "metrics/protocol.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_errors.h"
#include "util/input_error.h"

namespace vo {
namespace {

TEST(FrameSpans, MaximalRunsOfAtLeastTheMinimum) {
  const std::vector<bool> mask = {true, false, true, true, true, false, false, true, true, true};
  EXPECT_EQ(MaskSpans(mask), (std::vector<RowSpan>{{2, 4}, {7, 9}}));
  EXPECT_EQ(MaskSpans(mask, 1), (std::vector<RowSpan>{{0, 0}, {2, 4}, {7, 9}}));
  EXPECT_EQ(MaskSpans(mask, 4), (std::vector<RowSpan>{}));
  EXPECT_TRUE(MaskSpans({}).empty());
}

TEST(FrameSpans, ASpanOverTheWholePairIsTheSequencesAte) {
  const Trajectory gt = RandomDrive(300, 1);
  const Trajectory est = NoisyEstimate(gt, 2, {0.02, 0.002, 1.05, 0.0});
  const PreparedPair pair = PrepareForScoring(gt, est, ZeroVoProtocol(), {.mode = Alignment::kNone});
  const SequenceEvaluation e = EvaluateSequence(gt, est, ZeroVoProtocol(), Alignment::kNone);
  EXPECT_DOUBLE_EQ(SpanAte(pair.gt, pair.est, {0, gt.size() - 1}), *e.scores.ate);
}

TEST(FrameSpans, ASpanIsChargedOnlyTheErrorMadeWithinIt) {
  // The estimate drifts (scale 1.5) over rows 0..99 and is exact afterwards:
  // rows 100..199 carry the offset but add no error of their own.
  const Trajectory gt = StraightDrive(200, 1.0);
  std::vector<Rigid3d> steps = RelativePoses(gt);
  for (std::size_t i = 0; i < 99; ++i) steps[i].translation *= 1.5;
  const Trajectory est = ChainRelativePoses(steps);
  EXPECT_NEAR(SpanAte(gt, est, {100, 199}), 0.0, 1e-9);
  EXPECT_GT(SpanAte(gt, est, {0, 99}), 10.0);
  // Plain per-frame APE over the same rows would be the 49.5 m offset.
  EXPECT_NEAR((gt.poses[150].translation - est.poses[150].translation).norm(), 49.5, 1e-9);
  EXPECT_THROW(SpanAte(gt, est, {150, 200}), InputError);
}

TEST(FrameSpans, SegmentSharesCountTheMaskedRows) {
  std::vector<bool> mask(100, false);
  for (std::size_t i = 40; i < 60; ++i) mask[i] = true;
  std::vector<SegmentError> segments(3);
  segments[0].first = 0, segments[0].last = 39;
  segments[1].first = 30, segments[1].last = 69;
  segments[2].first = 40, segments[2].last = 59;
  const std::vector<double> shares = SegmentShares(segments, mask);
  EXPECT_DOUBLE_EQ(shares[0], 0.0);
  EXPECT_DOUBLE_EQ(shares[1], 0.5);
  EXPECT_DOUBLE_EQ(shares[2], 1.0);
  segments[0].last = 100;
  EXPECT_THROW(SegmentShares(segments, mask), InputError);
}

}  // namespace
}  // namespace vo
