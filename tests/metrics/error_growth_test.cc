#include "metrics/error_growth.h"

#include <gtest/gtest.h>

#include "metrics/synthetic_drive.h"
#include "util/input_error.h"

namespace vo {
namespace {

// The truth with a lateral error of `lateral_m` added to the steps of rows
// first..last (the estimate drifts sideways there and is exact elsewhere).
Trajectory WithLateralBurst(const Trajectory& truth, std::size_t first, std::size_t last, double lateral_m) {
  std::vector<Rigid3d> steps = RelativePoses(truth);
  for (std::size_t i = first; i <= last && i < steps.size() + 1; ++i) {
    if (i >= 1) steps[i - 1].translation.x() += lateral_m;
  }
  return ChainRelativePoses(steps);
}

TEST(ErrorGrowth, AConstantScaleBiasGrowsAtItsRateEverywhere) {
  const Trajectory gt = StraightDrive(200, 1.0);
  EstimateNoise noise{0.0, 0.0, 1.1, 0.0};
  const ErrorGrowth g = ComputeErrorGrowth(gt, NoisyEstimate(gt, 1, noise));
  ASSERT_EQ(g.rate.size(), gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    ASSERT_TRUE(g.rate[i].has_value()) << i;
    EXPECT_NEAR(*g.rate[i], 0.1, 1e-9) << i;
  }
  EXPECT_NEAR(*g.median, 0.1, 1e-9);
  // Growing everywhere alike, it grows fastest nowhere: no worst span.
  EXPECT_TRUE(WorstSpans(gt, g, 3).empty());
  // Windows span at least half the window on each side where the sequence allows.
  EXPECT_EQ(g.first[100], 95u);
  EXPECT_EQ(g.last[100], 105u);
  EXPECT_EQ(g.first[2], 0u);
  EXPECT_EQ(g.last[199], 199u);
}

TEST(ErrorGrowth, TheWorstSpanIsWhereTheErrorWasMade) {
  const Trajectory gt = StraightDrive(400, 1.0);
  const Trajectory est = WithLateralBurst(gt, 200, 215, 0.05);
  const ErrorGrowth g = ComputeErrorGrowth(gt, est);
  EXPECT_NEAR(*g.rate[50], 0.0, 1e-12);
  EXPECT_NEAR(*g.rate[350], 0.0, 1e-12);
  EXPECT_GT(*g.rate[207], 0.01);
  const std::vector<ErrorSpan> spans = WorstSpans(gt, g, 3);
  ASSERT_FALSE(spans.empty());
  EXPECT_GE(spans[0].peak, 200u);
  EXPECT_LE(spans[0].peak, 215u);
  EXPECT_LE(spans[0].first, spans[0].peak);
  EXPECT_GE(spans[0].last, spans[0].peak);
  EXPECT_NEAR(spans[0].path_m, static_cast<double>(spans[0].last - spans[0].first), 1e-9);
  // Worst first, never overlapping, never where nothing went wrong.
  for (std::size_t k = 1; k < spans.size(); ++k) {
    EXPECT_LE(spans[k].rate, spans[k - 1].rate);
    for (std::size_t j = 0; j < k; ++j) EXPECT_TRUE(spans[k].first > spans[j].last || spans[j].first > spans[k].last);
    EXPECT_GT(spans[k].rate, kGrowthFloor);
    EXPECT_LT(spans[k].first, 226u);
    EXPECT_GT(spans[k].last, 189u);
  }
}

TEST(ErrorGrowth, WorstSpansStandOutOfTheSequencesUsualGrowth) {
  // A 2 % scale bias everywhere and a lateral burst at rows 200..215: the
  // burst is the one place where the error grows faster than usual.
  const Trajectory gt = StraightDrive(400, 1.0);
  Trajectory est = WithLateralBurst(gt, 200, 215, 0.05);
  std::vector<Rigid3d> steps = RelativePoses(est);
  for (Rigid3d& s : steps) s.translation *= 1.02;
  est = ChainRelativePoses(steps);
  const ErrorGrowth g = ComputeErrorGrowth(gt, est);
  EXPECT_NEAR(*g.median, 0.02, 1e-9);
  const std::vector<ErrorSpan> spans = WorstSpans(gt, g, 3);
  ASSERT_FALSE(spans.empty());
  for (const ErrorSpan& s : spans) {
    EXPECT_GT(s.rate, *g.median + kGrowthFloor);
    // Every span's window reaches into the burst.
    EXPECT_LE(s.first, 215u);
    EXPECT_GE(s.last, 200u);
  }
}

TEST(ErrorGrowth, AnExactEstimateHasNoWorstSpan) {
  const Trajectory gt = RandomDrive(300, 2);
  const ErrorGrowth g = ComputeErrorGrowth(gt, gt);
  EXPECT_TRUE(WorstSpans(gt, g, 5).empty());
}

TEST(ErrorGrowth, AStandingVehicleHasNoRate) {
  const Trajectory gt = StraightDrive(20, 0.0);
  const ErrorGrowth g = ComputeErrorGrowth(gt, gt);
  for (const std::optional<double>& r : g.rate) EXPECT_FALSE(r.has_value());
  EXPECT_FALSE(g.median.has_value());
  EXPECT_TRUE(WorstSpans(gt, g, 3).empty());
}

TEST(ErrorGrowth, BadInput) {
  const Trajectory gt = StraightDrive(20, 1.0);
  EXPECT_THROW(ComputeErrorGrowth(gt, StraightDrive(19, 1.0)), InputError);
  EXPECT_THROW(ComputeErrorGrowth(gt, gt, 0.0), InputError);
  EXPECT_TRUE(ComputeErrorGrowth(Trajectory{}, Trajectory{}).rate.empty());
}

}  // namespace
}  // namespace vo
