// Issue 11: per-frame scale must leave every rotation as the estimate gave it.
// The ORB-SLAM2 file prints rotations in single precision (0.999999940 on the
// diagonal of the first pose); re-chaining rescaled relative poses multiplied
// those rotations and moved r_err from 0.2533 to 0.1326 deg/100m and the
// 1-frame RPE rotation RMSE from 0.12 to 2.34 deg.
#include <gtest/gtest.h>

#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

void ExpectRelativelyEqual(double a, double b, const char* what) {
  EXPECT_NEAR(a, b, 1e-9 * std::abs(b)) << what;
}

void ExpectSameStatistics(const Statistics& a, const Statistics& b, const char* what) {
  ASSERT_EQ(a.count, b.count) << what;
  ExpectRelativelyEqual(a.rmse, b.rmse, what);
  ExpectRelativelyEqual(a.mean, b.mean, what);
  ExpectRelativelyEqual(a.median, b.median, what);
  ExpectRelativelyEqual(a.std, b.std, what);
  ExpectRelativelyEqual(a.min, b.min, what);
  ExpectRelativelyEqual(a.max, b.max, what);
  ExpectRelativelyEqual(a.sse, b.sse, what);
}

class PerFrameScaleOnSinglePrecisionFile : public ::testing::TestWithParam<const Protocol*> {};

TEST_P(PerFrameScaleOnSinglePrecisionFile, EveryRotationMetricEqualsTheUnalignedOne) {
  VO_SKIP_WITHOUT_FIXTURES();
  const auto kitti = testing::FixturesDir() / "kitti";
  const Trajectory gt = ReadTrajectory(kitti / "poses/00.txt");
  const Trajectory est = ReadTrajectory(kitti / "estimates/00_orbslam2.txt");
  const Protocol& protocol = *GetParam();
  EvaluationOptions options;
  options.rpe = RpeOptions{};  // 1 frame
  const SequenceEvaluation plain = EvaluateSequence(gt, est, protocol, options, "orb");
  options.alignment.mode = Alignment::kPerFrameScale;
  const SequenceEvaluation scaled = EvaluateSequence(gt, est, protocol, options, "orb");
  ExpectRelativelyEqual(*scaled.scores.r_err, *plain.scores.r_err, "r_err");
  EXPECT_NEAR(*plain.scores.r_err, 0.2533, 0.5e-4);
  ExpectSameStatistics(scaled.ape.rotation_deg, plain.ape.rotation_deg, "APE rotation");
  ExpectSameStatistics(scaled.rpe.rotation_deg, plain.rpe.rotation_deg, "RPE rotation, 1 frame");
  for (RpeUnit unit : {RpeUnit::kMeters, RpeUnit::kDegrees}) {
    RpeOptions rpe;
    rpe.unit = unit;
    rpe.delta = unit == RpeUnit::kMeters ? 100.0 : 5.0;
    rpe.pairs = RpePairs::kAll;
    rpe.pairs_from = RpePairsFrom::kGroundTruth;  // the same pairs for both
    options.rpe = rpe;
    options.alignment.mode = Alignment::kNone;
    const SequenceEvaluation a = EvaluateSequence(gt, est, protocol, options, "orb");
    options.alignment.mode = Alignment::kPerFrameScale;
    const SequenceEvaluation b = EvaluateSequence(gt, est, protocol, options, "orb");
    ExpectSameStatistics(b.rpe.rotation_deg, a.rpe.rotation_deg, "RPE rotation over distance / angle");
  }
  // The per-segment rotation errors, not just their mean.
  ASSERT_EQ(scaled.segment_errors.size(), plain.segment_errors.size());
  for (std::size_t i = 0; i < plain.segment_errors.size(); ++i) {
    ASSERT_NEAR(scaled.segment_errors[i].r_err, plain.segment_errors[i].r_err,
                1e-9 * plain.segment_errors[i].r_err + 1e-15);
  }
}

INSTANTIATE_TEST_SUITE_P(Protocols, PerFrameScaleOnSinglePrecisionFile,
                         ::testing::Values(&ZeroVoProtocol(), &KittiProtocol(), &EvoProtocol()),
                         [](const ::testing::TestParamInfo<const Protocol*>& case_info) { return case_info.param->name; });

}  // namespace
}  // namespace vo
