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

TEST(PerFrameScale, StepLengthsEqualGtAndRotationsAreKept) {
  const Trajectory gt = RandomDrive(300, 5);
  const Trajectory est = NoisyEstimate(gt, 6);
  Trajectory shrunk = est;
  for (Rigid3d& pose : shrunk.poses) pose.translation *= 0.1;
  const Trajectory aligned = PerFrameScaleAligned(gt, shrunk);
  for (std::size_t i = 1; i < gt.size(); ++i) {
    const double gt_step = (gt.poses[i].translation - gt.poses[i - 1].translation).norm();
    const Rigid3d step = RelativePose(aligned.poses[i - 1], aligned.poses[i]);
    const Rigid3d est_step = RelativePose(shrunk.poses[i - 1], shrunk.poses[i]);
    if (est_step.translation.norm() > 0) {
      EXPECT_NEAR(step.translation.norm(), gt_step, 1e-9);
    }
    EXPECT_LT((step.rotation - est_step.rotation).norm(), 1e-9);  // re-chaining rounds
  }
  EXPECT_TRUE(IsPrivileged(Alignment::kPerFrameScale));
  EXPECT_FALSE(IsPrivileged(Alignment::kNone));
}

TEST(Alignment, NamesRoundTrip) {
  for (Alignment a : {Alignment::kNone, Alignment::kScale, Alignment::kPerFrameScale, Alignment::kSe3, Alignment::kSim3}) {
    EXPECT_EQ(ParseAlignment(ToString(a)), a);
  }
  EXPECT_FALSE(ParseAlignment("7dof").has_value());
}

}  // namespace
}  // namespace vo
