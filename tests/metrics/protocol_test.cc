#include "metrics/protocol.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "metrics/evaluation_json.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_errors.h"
#include "metrics/trajectory_pairing.h"
#include "util/input_error.h"

namespace vo {
namespace {

SequenceEvaluation Fake(std::optional<double> t, std::optional<double> r, double ate, double s_err,
                        std::vector<double> segment_t) {
  SequenceEvaluation e;
  e.scores.t_err = t;
  e.scores.r_err = r;
  e.scores.ate = ate;
  e.scores.s_err = s_err;
  for (double v : segment_t) {
    SegmentError s;
    s.t_err = v / 100.0;
    s.r_err = 0;
    e.segment_errors.push_back(s);
  }
  e.segments = e.segment_errors.size();
  return e;
}

TEST(Protocol, ZerovoAveragesSequencesAndSkipsThoseWithoutSegments) {
  // Sequence 2 is shorter than 100 m: no t_err/r_err, but its ATE and s_err count.
  const std::vector<SequenceEvaluation> sequences = {Fake(2.0, 1.0, 4.0, 0.1, {2.0}),
                                                     Fake(std::nullopt, std::nullopt, 1.0, 0.3, {}),
                                                     Fake(4.0, 3.0, 7.0, 0.2, {3.0, 5.0})};
  const DatasetEvaluation d = AggregateDataset(sequences, ZeroVoProtocol());
  EXPECT_EQ(d.sequences, 3u);
  EXPECT_EQ(d.sequences_with_segments, 2u);
  EXPECT_DOUBLE_EQ(*d.scores.t_err, 3.0);
  EXPECT_DOUBLE_EQ(*d.scores.r_err, 2.0);
  EXPECT_DOUBLE_EQ(*d.scores.ate, 4.0);
  EXPECT_DOUBLE_EQ(*d.scores.s_err, 0.2);
}

TEST(Protocol, KittiPoolsAllSegments) {
  const std::vector<SequenceEvaluation> sequences = {Fake(2.0, 0.0, 4.0, 0.1, {2.0}),
                                                     Fake(4.0, 0.0, 7.0, 0.2, {3.0, 5.0})};
  const DatasetEvaluation d = AggregateDataset(sequences, KittiProtocol());
  EXPECT_EQ(d.segments, 3u);
  EXPECT_NEAR(*d.scores.t_err, (2.0 + 3.0 + 5.0) / 3.0, 1e-12);  // not (2 + 4) / 2
}

TEST(Protocol, UndefinedStaysUndefined) {
  const DatasetEvaluation d =
      AggregateDataset({Fake(std::nullopt, std::nullopt, 1.0, 0.0, {})}, ZeroVoProtocol());
  EXPECT_FALSE(d.scores.t_err.has_value());
  EXPECT_FALSE(d.scores.r_err.has_value());
  EXPECT_TRUE(d.scores.ate.has_value());
}

TEST(Protocol, NamedAndVersioned) {
  EXPECT_EQ(ZeroVoProtocol().Id(), "zerovo/v1");
  EXPECT_EQ(FindProtocol("kitti"), &KittiProtocol());
  EXPECT_EQ(FindProtocol("zerovo/v1"), &ZeroVoProtocol());
  EXPECT_EQ(FindProtocol("tartanair"), nullptr);
}

TEST(EvaluateSequence, PerFrameScaleIsPrivilegedAndHasNoScaleError) {
  const Trajectory gt = RandomDrive(500, 9);
  Trajectory est = NoisyEstimate(gt, 10);
  for (Rigid3d& pose : est.poses) pose.translation *= 0.3;
  const SequenceEvaluation e = EvaluateSequence(gt, est, ZeroVoProtocol(), Alignment::kPerFrameScale);
  EXPECT_TRUE(e.privileged);
  EXPECT_FALSE(e.scores.s_err.has_value());
  const SequenceEvaluation plain = EvaluateSequence(gt, est, ZeroVoProtocol(), Alignment::kNone);
  EXPECT_FALSE(plain.privileged);
  EXPECT_GT(*plain.scores.s_err, 0.5);
}

// The pose-error metrics are the RMSEs of the series they summarise; the
// prepared pair is what EvaluateSequence scores; the statistics read back
// from their JSON exactly; the dataset mean averages each sequence's RMSE.
TEST(EvaluateSequence, PoseErrorMetricsAreTheSeriesRmsesAndRoundTripThroughJson) {
  const Trajectory gt = RandomDrive(900, 21);
  const Trajectory est = NoisyEstimate(gt, 22);
  EvaluationOptions options;
  options.alignment.mode = Alignment::kSe3;
  RpeOptions rpe;
  rpe.delta = 10;
  rpe.unit = RpeUnit::kMeters;
  options.rpe = rpe;
  const SequenceEvaluation e = EvaluateSequence(gt, est, ZeroVoProtocol(), options, "a");
  EXPECT_EQ(*e.scores.ate, e.ape.translation_m.rmse);
  EXPECT_EQ(*e.scores.ape_rot, e.ape.rotation_deg.rmse);
  EXPECT_EQ(*e.scores.rpe_trans, e.rpe.translation_m.rmse);
  EXPECT_EQ(*e.scores.rpe_rot, e.rpe.rotation_deg.rmse);
  EXPECT_EQ(e.rpe.options.unit, RpeUnit::kMeters);
  ErrorSeries series;
  const SequenceEvaluation again = EvaluateSequence(gt, est, ZeroVoProtocol(), options, "a", &series);
  EXPECT_EQ(again.scores, e.scores);
  EXPECT_EQ(ComputeStatistics(series.ape.rotation_deg).rmse, e.ape.rotation_deg.rmse);
  EXPECT_EQ(ComputeStatistics(series.rpe.translation_m).rmse, e.rpe.translation_m.rmse);

  const RpeResult back = RpeFromJson(ToJson(e.rpe), "test");
  EXPECT_EQ(back.translation_m.median, e.rpe.translation_m.median);
  EXPECT_EQ(back.rotation_deg.sse, e.rpe.rotation_deg.sse);
  EXPECT_EQ(back.translation_m.count, e.rpe.translation_m.count);
  EXPECT_EQ(back.options.delta, 10);
  const ApeResult ape = ApeFromJson(ToJson(e.ape), "test");
  EXPECT_EQ(ape.rotation_deg.max, e.ape.rotation_deg.max);
  EXPECT_EQ(StatisticsFromJson(ToJson(Statistics{}), "empty").count, 0u);
  try {
    StatisticsFromJson({{"count", 3}, {"rmse", 1}}, "stored");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("stored.mean"), std::string::npos) << error.what();
  }
  try {
    StatisticsFromJson({{"count", 3}, {"rmse", 1}, {"mean", -1}, {"median", 1}, {"std", 0}, {"min", 1}, {"max", 1}, {"sse", 3}},
                       "stored");
    FAIL() << "expected InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("stored.mean: found -1; expected a finite number >= 0"), std::string::npos)
        << error.what();
  }

  const SequenceEvaluation f = EvaluateSequence(gt, NoisyEstimate(gt, 23), ZeroVoProtocol(), options, "b");
  const DatasetEvaluation d = AggregateDataset({e, f}, ZeroVoProtocol());
  EXPECT_DOUBLE_EQ(*d.scores.rpe_trans, (*e.scores.rpe_trans + *f.scores.rpe_trans) / 2);
  EXPECT_DOUBLE_EQ(*d.scores.ape_rot, (*e.scores.ape_rot + *f.scores.ape_rot) / 2);
}

TEST(EvaluateSequence, PerfectEstimateScoresZero) {
  const Trajectory gt = RandomDrive(2000, 11);
  const SequenceEvaluation e = EvaluateSequence(gt, gt, ZeroVoProtocol(), Alignment::kNone, "perfect");
  ASSERT_GT(e.segments, 0u);
  EXPECT_NEAR(*e.scores.t_err, 0.0, 1e-9);
  EXPECT_NEAR(*e.scores.r_err, 0.0, 1e-4);  // acos near 1 resolves ~1e-8 rad
  EXPECT_NEAR(*e.scores.ate, 0.0, 1e-9);
  EXPECT_NEAR(*e.scores.s_err, 0.0, 1e-12);
}

TEST(EvaluateSequence, SeriesHoldWhatTheStatisticsSummarise) {
  const Trajectory gt = RandomDrive(1500, 3);
  EstimateNoise noise;
  noise.scale = 0.98;
  const Trajectory est = NoisyEstimate(gt, 4, noise);
  ErrorSeries series;
  EvaluationOptions options;
  options.alignment.mode = Alignment::kSim3;
  const SequenceEvaluation e = EvaluateSequence(gt, est, ZeroVoProtocol(), options, "s", &series);
  // The same numbers with and without the series.
  const SequenceEvaluation plain = EvaluateSequence(gt, est, ZeroVoProtocol(), Alignment::kSim3, "s");
  EXPECT_EQ(e.scores, plain.scores);
  ASSERT_EQ(series.ape.translation_m.size(), gt.size());
  ASSERT_EQ(series.ape.rotation_deg.size(), gt.size());
  ASSERT_EQ(series.gt.size(), gt.size());
  ASSERT_EQ(series.estimate.size(), gt.size());
  double sum_sq = 0;
  for (double v : series.ape.translation_m) sum_sq += v * v;
  EXPECT_NEAR(std::sqrt(sum_sq / static_cast<double>(gt.size())), *e.scores.ate, 1e-12);
  EXPECT_EQ(series.gt.poses.front().translation.norm(), 0.0);  // re-based
  // The aligned estimate is the one the ATE was measured on.
  EXPECT_NEAR((series.gt.poses[700].translation - series.estimate.poses[700].translation).norm(),
              series.ape.translation_m[700], 1e-12);
  EXPECT_EQ(ComputeStatistics(series.ape.rotation_deg).median, e.ape.rotation_deg.median);
  // The protocol's RPE: consecutive 1-frame pairs.
  ASSERT_EQ(series.rpe.pairs.size(), e.rpe.translation_m.count);
  EXPECT_EQ(series.rpe.pairs.front(), std::make_pair(std::size_t{0}, std::size_t{1}));
  EXPECT_EQ(*std::max_element(series.rpe.translation_m.begin(), series.rpe.translation_m.end()),
            e.rpe.translation_m.max);
  // A run's own RPE (all pairs 10 m apart on GT) fills the series with its pairs.
  RpeOptions rpe;
  rpe.delta = 10;
  rpe.unit = RpeUnit::kMeters;
  rpe.pairs = RpePairs::kAll;
  options.rpe = rpe;
  ErrorSeries by_distance;
  const SequenceEvaluation d = EvaluateSequence(gt, est, ZeroVoProtocol(), options, "s", &by_distance);
  ASSERT_EQ(by_distance.rpe.pairs.size(), d.rpe.translation_m.count);
  ASSERT_EQ(by_distance.rpe.rotation_deg.size(), by_distance.rpe.pairs.size());
  EXPECT_EQ(ComputeStatistics(by_distance.rpe.rotation_deg).median, d.rpe.rotation_deg.median);
}

TEST(PairTrajectories, MovedTrajectoriesPairAsCopiedOnes) {
  const Trajectory gt = RandomDrive(200, 5);
  const Trajectory est = NoisyEstimate(gt, 6);
  const TrajectoryPair copied = PairTrajectories(gt, est, PairingOptions{}, "gt", "est");
  Trajectory g = gt, e = est;
  const TrajectoryPair moved = PairTrajectories(std::move(g), std::move(e), PairingOptions{}, "gt", "est");
  EXPECT_EQ(moved.method, PairingMethod::kRows);
  ASSERT_EQ(moved.matched(), copied.matched());
  for (std::size_t i = 0; i < moved.matched(); ++i) {
    EXPECT_EQ(moved.est.poses[i].translation, copied.est.poses[i].translation);
    EXPECT_EQ(moved.gt.poses[i].rotation, copied.gt.poses[i].rotation);
  }
  Trajectory short_est = est;
  short_est.poses.pop_back();
  EXPECT_THROW(PairTrajectories(Trajectory(gt), std::move(short_est), PairingOptions{}, "gt", "est"), InputError);
}

}  // namespace
}  // namespace vo
