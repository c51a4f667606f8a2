#include "metrics/alignment.h"

#include <random>

#include <gtest/gtest.h>

#include "util/input_error.h"
#include "metrics/synthetic_drive.h"

namespace vo {
namespace {

TEST(Umeyama, RecoversRandomSimilarity) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix3Xd src(3, 200);
    for (Eigen::Index i = 0; i < src.cols(); ++i) src.col(i) = Eigen::Vector3d(u(rng), u(rng), u(rng));
    std::srand(static_cast<unsigned>(trial + 1));
    const Sim3d truth(0.1 + std::abs(u(rng)) / 10.0, Eigen::Quaterniond::UnitRandom().toRotationMatrix(),
                      Eigen::Vector3d(u(rng), u(rng), u(rng)));
    Eigen::Matrix3Xd dst(3, src.cols());
    for (Eigen::Index i = 0; i < src.cols(); ++i) dst.col(i) = truth * Eigen::Vector3d(src.col(i));
    const Sim3d found = UmeyamaAlignment(src, dst, /*with_scale=*/true);
    EXPECT_NEAR(found.scale, truth.scale, 1e-9 * truth.scale);
    EXPECT_LT((found.rotation - truth.rotation).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((found.translation - truth.translation).norm(), 1e-9 * (1.0 + truth.translation.norm()));
  }
}

TEST(Umeyama, RigidModeKeepsUnitScale) {
  Eigen::Matrix3Xd src(3, 4);
  src << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  const Sim3d truth(1.0, Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d(1, 2, 3));
  Eigen::Matrix3Xd dst(3, 4);
  for (Eigen::Index i = 0; i < 4; ++i) dst.col(i) = truth * Eigen::Vector3d(src.col(i)) * 1.0;
  const Sim3d found = UmeyamaAlignment(src, 2.0 * dst, /*with_scale=*/false);
  EXPECT_EQ(found.scale, 1.0);
  EXPECT_LT((found.rotation - truth.rotation).norm(), 1e-9);
}

TEST(Umeyama, RejectsDegeneratePoints) {
  Eigen::Matrix3Xd line(3, 5);
  for (Eigen::Index i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(0, 0, static_cast<double>(i));
  EXPECT_THROW(UmeyamaAlignment(line, line, true), InputError);
  EXPECT_THROW(UmeyamaAlignment(Eigen::Matrix3Xd::Zero(3, 5), line, true), InputError);
}

TEST(LeastSquaresScale, RecoversUniformScale) {
  const Trajectory gt = RandomDrive(500, 3);
  Trajectory est = RebasedOnFirstFrame(gt);
  for (Rigid3d& pose : est.poses) pose.translation *= 0.25;
  EXPECT_NEAR(LeastSquaresScale(RebasedOnFirstFrame(gt), est), 4.0, 1e-12);
  const AlignmentResult aligned = AlignEstimate(RebasedOnFirstFrame(gt), est, Alignment::kScale);
  EXPECT_TRUE(aligned.privileged);
  EXPECT_NEAR(est.poses[100].translation.x(), RebasedOnFirstFrame(gt).poses[100].translation.x(), 1e-9);
}

TEST(PerFrameScale, StepLengthsEqualGtAndRotationsAreExactlyTheEstimates) {
  const Trajectory gt = RandomDrive(300, 5);
  const Trajectory est = NoisyEstimate(gt, 6);
  Trajectory shrunk = est;
  for (Rigid3d& pose : shrunk.poses) pose.translation *= 0.1;
  const Trajectory aligned = PerFrameScaleAligned(gt, shrunk);
  for (std::size_t i = 1; i < gt.size(); ++i) {
    const double gt_step = (gt.poses[i].translation - gt.poses[i - 1].translation).norm();
    const double step = (aligned.poses[i].translation - aligned.poses[i - 1].translation).norm();
    const Eigen::Vector3d est_step = shrunk.poses[i].translation - shrunk.poses[i - 1].translation;
    if (est_step.norm() > 0) {
      EXPECT_NEAR(step, gt_step, 1e-9);
      // The direction of every step is the estimate's.
      EXPECT_LT((aligned.poses[i].translation - aligned.poses[i - 1].translation).normalized().cross(est_step.normalized()).norm(), 1e-9);
    }
    EXPECT_EQ(aligned.poses[i].rotation, shrunk.poses[i].rotation);  // bit for bit
  }
  EXPECT_TRUE(IsPrivileged(Alignment::kPerFrameScale));
  EXPECT_FALSE(IsPrivileged(Alignment::kNone));
}

// A trajectory moved by a known similarity (or rigid, 4-DoF, scale-only)
// transform must come back onto the original, and the transform found must
// be the inverse of the one applied.
struct Moved {
  Trajectory gt;
  Trajectory est;
  Sim3d applied;
};

Moved MovedBy(const Sim3d& applied, std::size_t frames = 600) {
  Moved m;
  m.gt = RandomDrive(frames, 17);
  m.est = m.gt;
  for (Rigid3d& pose : m.est.poses) pose = applied.Apply(pose);
  m.applied = applied;
  return m;
}

void ExpectBackOnGt(const Trajectory& gt, const Trajectory& est, double tolerance) {
  for (std::size_t i = 0; i < gt.size(); ++i) {
    ASSERT_LT((est.poses[i].translation - gt.poses[i].translation).norm(), tolerance) << i;
    ASSERT_LT((est.poses[i].rotation - gt.poses[i].rotation).cwiseAbs().maxCoeff(), 1e-12) << i;
  }
}

const Sim3d kSimilarity(0.37, Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1.0, 0.5).normalized()).toRotationMatrix(),
                        Eigen::Vector3d(12.0, -4.0, 7.5));

TEST(AlignmentModes, Sim3RecoversAKnownSimilarity) {
  Moved m = MovedBy(kSimilarity);
  const AlignmentResult r = AlignEstimate(m.gt, m.est, Alignment::kSim3);
  EXPECT_NEAR(r.transform.scale, 1.0 / kSimilarity.scale, 1e-12);
  EXPECT_TRUE(r.privileged);
  EXPECT_EQ(r.frames_used, 600u);
  ExpectBackOnGt(m.gt, m.est, 1e-9);
}

TEST(AlignmentModes, Se3RecoversAKnownRigidTransform) {
  Sim3d rigid = kSimilarity;
  rigid.scale = 1.0;
  Moved m = MovedBy(rigid);
  const AlignmentResult r = AlignEstimate(m.gt, m.est, Alignment::kSe3);
  EXPECT_EQ(r.transform.scale, 1.0);
  EXPECT_LT((r.transform.rotation - rigid.rotation.transpose()).cwiseAbs().maxCoeff(), 1e-12);
  ExpectBackOnGt(m.gt, m.est, 1e-9);
}

TEST(AlignmentModes, ScaleRecoversAUniformScaleAboutTheOrigin) {
  Moved m = MovedBy(Sim3d(0.25, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero()));
  const AlignmentResult r = AlignEstimate(m.gt, m.est, Alignment::kScale);
  EXPECT_NEAR(r.transform.scale, 4.0, 1e-12);
  ExpectBackOnGt(m.gt, m.est, 1e-9);
}

// kitti-odom-eval scale_7dof / evo -s: the Umeyama scale alone. A rigid part
// of the applied transform stays; distances become GT's.
TEST(AlignmentModes, Scale7DofAppliesOnlyTheSimilarityScale) {
  Moved m = MovedBy(kSimilarity);
  const Trajectory before = m.est;
  const AlignmentResult r = AlignEstimate(m.gt, m.est, Alignment::kScale7Dof);
  EXPECT_NEAR(r.transform.scale, 1.0 / kSimilarity.scale, 1e-12);
  EXPECT_EQ(r.transform.rotation, Eigen::Matrix3d::Identity());
  for (std::size_t i = 0; i < m.gt.size(); i += 50) {
    EXPECT_NEAR((m.est.poses[i].translation - m.est.poses[0].translation).norm(),
                (m.gt.poses[i].translation - m.gt.poses[0].translation).norm(), 1e-9);
    EXPECT_EQ(m.est.poses[i].rotation, before.poses[i].rotation);
  }
}

Sim3d YawAbout(const Eigen::Vector3d& axis, double angle, const Eigen::Vector3d& t) {
  return Sim3d(1.0, Eigen::AngleAxisd(angle, axis).toRotationMatrix(), t);
}

TEST(AlignmentModes, PosYawRecoversAKnownFourDofTransform) {
  for (int axis = 0; axis < 3; ++axis) {
    for (double yaw : {-2.5, 0.3, 3.0}) {
      Moved m = MovedBy(YawAbout(Eigen::Vector3d::Unit(axis), yaw, Eigen::Vector3d(5, -3, 2)));
      AlignmentOptions o;
      o.mode = Alignment::kPosYaw;
      o.yaw_axis = axis;
      const AlignmentResult r = AlignEstimate(m.gt, m.est, o);
      EXPECT_TRUE(r.privileged);
      ExpectBackOnGt(m.gt, m.est, 1e-9);
    }
  }
}

TEST(AlignmentModes, PosYawDoesNotRemoveRollOrPitch) {
  // A tilt about a horizontal axis is not a yaw: what remains is the tilt.
  Moved m = MovedBy(YawAbout(Eigen::Vector3d::UnitX(), 0.2, Eigen::Vector3d::Zero()));
  AlignmentOptions o;
  o.mode = Alignment::kPosYaw;
  o.yaw_axis = 2;
  AlignEstimate(m.gt, m.est, o);
  double worst = 0;
  for (std::size_t i = 0; i < m.gt.size(); ++i) {
    worst = std::max(worst, RotationAngle(m.est.poses[i].rotation.transpose() * m.gt.poses[i].rotation));
  }
  EXPECT_GT(worst, 0.1);
}

// --align-frames N: the transform comes from the first N poses only, so a
// corrupted tail does not move it.
TEST(AlignmentModes, AlignFramesUsesTheFirstPosesOnly) {
  for (Alignment mode : {Alignment::kSim3, Alignment::kSe3, Alignment::kPosYaw, Alignment::kScale}) {
    const Sim3d applied = mode == Alignment::kSim3    ? kSimilarity
                          : mode == Alignment::kScale ? Sim3d(0.5, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())
                          : mode == Alignment::kSe3   ? Sim3d(1.0, kSimilarity.rotation, kSimilarity.translation)
                                                      : YawAbout(Eigen::Vector3d::UnitZ(), 0.8, Eigen::Vector3d(1, 2, 3));
    Moved m = MovedBy(applied);
    for (std::size_t i = 100; i < m.est.size(); ++i) m.est.poses[i].translation += Eigen::Vector3d(50, -20, 9);
    AlignmentOptions o;
    o.mode = mode;
    o.frames = 100;
    const AlignmentResult r = AlignEstimate(m.gt, m.est, o);
    EXPECT_EQ(r.frames_used, 100u);
    Trajectory head_gt = m.gt, head_est = m.est;
    head_gt.poses.resize(100);
    head_est.poses.resize(100);
    ExpectBackOnGt(head_gt, head_est, 1e-9);
  }
}

// rpg / ov_eval se3single and posyawsingle: the first pose alone.
TEST(AlignmentModes, SingleFrameVariantsPlaceTheFirstPose) {
  Sim3d rigid = kSimilarity;
  rigid.scale = 1.0;
  Moved m = MovedBy(rigid);
  AlignmentOptions o;
  o.mode = Alignment::kSe3;
  o.frames = 1;
  AlignEstimate(m.gt, m.est, o);
  ExpectBackOnGt(m.gt, m.est, 1e-9);

  Moved y = MovedBy(YawAbout(Eigen::Vector3d::UnitZ(), -1.3, Eigen::Vector3d(4, 4, -1)));
  o.mode = Alignment::kPosYaw;
  AlignEstimate(y.gt, y.est, o);
  ExpectBackOnGt(y.gt, y.est, 1e-9);
}

// evo --align_origin: T = G_0 inverse(E_0) on the left; after a scale it
// undoes any rigid motion of a correctly scaled estimate.
TEST(AlignmentModes, OriginAlignmentMovesTheFirstPoseOntoGt) {
  Moved m = MovedBy(kSimilarity);
  AlignmentOptions o;
  o.mode = Alignment::kScale7Dof;
  o.origin = true;
  const AlignmentResult r = AlignEstimate(m.gt, m.est, o);
  EXPECT_TRUE(r.origin);
  ExpectBackOnGt(m.gt, m.est, 1e-9);
  // The reported transform is the whole one applied.
  Moved again = MovedBy(kSimilarity);
  for (std::size_t i = 0; i < again.est.size(); i += 97) {
    EXPECT_LT((r.transform * again.est.poses[i].translation - again.gt.poses[i].translation).norm(), 1e-9);
  }
  AlignmentOptions none;
  none.origin = true;
  EXPECT_TRUE(IsPrivileged(none));
}

std::string OptionMessage(const Trajectory& gt, Trajectory est, const AlignmentOptions& o) {
  try {
    AlignEstimate(gt, est, o);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(AlignmentModes, TooFewOrUnusablePosesAreOptionErrors) {
  const Trajectory gt = RandomDrive(50, 3);
  AlignmentOptions o;
  o.mode = Alignment::kSim3;
  o.frames = 2;
  EXPECT_EQ(OptionMessage(gt, gt, o).rfind("--align sim3: alignment: Umeyama needs at least 3 poses, got 2", 0), 0u);
  o.frames = 51;
  EXPECT_EQ(OptionMessage(gt, gt, o).rfind("--align-frames 51: the estimate has 50 paired poses", 0), 0u);
  o.mode = Alignment::kPerFrameScale;
  o.frames = 10;
  EXPECT_EQ(OptionMessage(gt, gt, o).rfind("--align-frames 10: --align per-frame-scale estimates nothing", 0), 0u);
  o = AlignmentOptions{};
  o.mode = Alignment::kSe3;
  o.origin = true;
  EXPECT_EQ(OptionMessage(gt, gt, o).rfind("--align-origin with --align se3: expected --align none, scale or", 0), 0u);
  // A straight drive: the rotation about the direction of travel is undetermined.
  o = AlignmentOptions{};
  o.mode = Alignment::kSe3;
  const Trajectory line = StraightDrive(20, 1.0);
  EXPECT_NE(OptionMessage(line, line, o).find("collinear"), std::string::npos);
  o.mode = Alignment::kScale;
  o.frames = 1;  // the first pose sits at the origin after re-basing
  EXPECT_NE(OptionMessage(RebasedOnFirstFrame(gt), RebasedOnFirstFrame(gt), o).find("does not move"), std::string::npos);
}

TEST(Alignment, NamesRoundTrip) {
  for (Alignment a : AllAlignments()) EXPECT_EQ(ParseAlignment(ToString(a)), a);
  EXPECT_EQ(AllAlignments().size(), 7u);
  // Case-insensitive, '_' for '-', and the peers' names (issue 11).
  EXPECT_EQ(ParseAlignment("Sim3"), Alignment::kSim3);
  EXPECT_EQ(ParseAlignment("7dof"), Alignment::kSim3);
  EXPECT_EQ(ParseAlignment("6DoF"), Alignment::kSe3);
  EXPECT_EQ(ParseAlignment("scale_7dof"), Alignment::kScale7Dof);
  EXPECT_EQ(ParseAlignment("PER_FRAME_SCALE"), Alignment::kPerFrameScale);
  EXPECT_FALSE(ParseAlignment("sim4").has_value());
  EXPECT_FALSE(ParseAlignment("").has_value());
}

}  // namespace
}  // namespace vo
