// Published reference numbers on real trajectories (../shared/fixtures): the
// KITTI devkit, evo, kitti-odom-eval and TartanVO's own evaluation. Each
// expected value is compared to half a unit of its last printed digit.
#include <filesystem>

#include <gtest/gtest.h>

#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

SequenceEvaluation EvaluateFiles(const fs::path& gt_file, const fs::path& est_file, Alignment alignment,
                                 const Protocol& protocol = KittiProtocol()) {
  const Trajectory gt = ReadTrajectory(gt_file);
  const Trajectory est = ReadTrajectory(est_file);
  const TrajectoryPair pair = PairTrajectories(gt, est, PairingOptions{}, gt_file.string(), est_file.string());
  return EvaluateSequence(pair.gt, pair.est, protocol, alignment, est_file.stem().string());
}

TEST(KittiDevkitReference, OrbSlam2OnSequence00) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const SequenceEvaluation e =
      EvaluateFiles(kitti / "poses/00.txt", kitti / "estimates/00_orbslam2.txt", Alignment::kNone);
  EXPECT_EQ(e.frames, 4541u);
  EXPECT_EQ(e.segments, 3283u);
  EXPECT_NEAR(*e.scores.t_err, 0.6997, 0.5e-4);
  EXPECT_NEAR(*e.scores.r_err, 0.2533, 0.5e-4);
  EXPECT_NEAR(*e.scores.ate, 7.7903, 0.5e-4);  // both re-based on frame 0, no alignment
}

TEST(KittiDevkitReference, SptamOnSequence00) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const SequenceEvaluation e = EvaluateFiles(kitti / "poses/00.txt", kitti / "estimates/00_sptam.txt", Alignment::kNone);
  EXPECT_EQ(e.segments, 3283u);
  EXPECT_NEAR(*e.scores.t_err, 1.4870, 0.5e-4);
  EXPECT_NEAR(*e.scores.r_err, 0.5577, 0.5e-4);
}

TEST(KittiDevkitReference, PooledAndPerSequenceMeansAgreeOnOneSequence) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const SequenceEvaluation e =
      EvaluateFiles(kitti / "poses/00.txt", kitti / "estimates/00_orbslam2.txt", Alignment::kNone);
  const DatasetEvaluation pooled = AggregateDataset({e}, KittiProtocol());
  EXPECT_DOUBLE_EQ(*pooled.scores.t_err, *e.scores.t_err);
  EXPECT_EQ(pooled.segments, 3283u);
}

TEST(SimilarityAlignmentReference, OrbSlam2Sim3Ate) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const SequenceEvaluation e =
      EvaluateFiles(kitti / "poses/00.txt", kitti / "estimates/00_orbslam2.txt", Alignment::kSim3);
  EXPECT_TRUE(e.privileged);
  EXPECT_NEAR(*e.scores.ate, 0.9377, 0.5e-4);
  EXPECT_NEAR(e.alignment_transform.scale, 1.0047, 0.5e-4);
}

TEST(EvoReference, Se3ApeRmse) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  EXPECT_NEAR(*EvaluateFiles(kitti / "poses/00.txt", kitti / "estimates/00_orbslam2.txt", Alignment::kSe3).scores.ate, 1.30345,
              0.5e-5);
  // 3.738484 here: 1.6e-6 relative below evo. evo does not re-base on frame 0,
  // and the GT's first rotation is orthonormal only to 1e-7.
  EXPECT_NEAR(*EvaluateFiles(kitti / "poses/00.txt", kitti / "estimates/00_sptam.txt", Alignment::kSe3).scores.ate, 3.73849,
              1e-5 * 3.73849);
}

TEST(TartanVoReference, Kitti10AteAfterSe3) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  // 7-column "tx ty tz qx qy qz qw" in TartanAir (NED) axes: the SE3
  // alignment absorbs the axis change, pairing is by row.
  const SequenceEvaluation e =
      EvaluateFiles(kitti / "poses/10.txt", kitti / "estimates/10_tartanvo_tum.txt", Alignment::kSe3);
  EXPECT_NEAR(*e.scores.ate, 11.8605, 0.5e-4);
}

// kitti-odom-eval example_0: monocular estimates in the 13-column form that
// start at frame 2 (09) and 4 (10), scored after a 7-DoF alignment.
TEST(KittiOdomEvalReference, Example0With7DofAlignment) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const fs::path dir = kitti / "estimates/kitti-odom-eval_example_0";
  const SequenceEvaluation e09 = EvaluateFiles(kitti / "poses/09.txt", dir / "09.txt", Alignment::kSim3);
  EXPECT_NEAR(*e09.scores.t_err, 2.884, 0.5e-3);
  EXPECT_NEAR(*e09.scores.r_err, 0.249, 0.5e-3);
  EXPECT_NEAR(*e09.scores.ate, 8.387, 0.5e-3);
  const SequenceEvaluation e10 = EvaluateFiles(kitti / "poses/10.txt", dir / "10.txt", Alignment::kSim3);
  EXPECT_NEAR(*e10.scores.t_err, 3.298, 0.5e-3);
  EXPECT_NEAR(*e10.scores.r_err, 0.305, 0.5e-3);
  EXPECT_NEAR(*e10.scores.ate, 6.630, 0.5e-3);
}

}  // namespace
}  // namespace vo
