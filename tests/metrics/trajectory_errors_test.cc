#include "metrics/trajectory_errors.h"

#include <cmath>
#include <numbers>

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

// APE rotation: angle(inverse(R_E) R_G), per frame, in degrees.
TEST(Ape, RotationErrorOfAConstantTilt) {
  const Trajectory gt = RandomDrive(200, 4);
  Trajectory est = gt;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (Rigid3d& pose : est.poses) {
    pose.rotation = pose.rotation * tilt;
    pose.translation += Eigen::Vector3d(0.3, 0.4, 0.0);  // 0.5 m everywhere
  }
  for (PoseInverse inverse : {PoseInverse::kMatrix, PoseInverse::kTranspose}) {
    for (RotationAngleMethod angle : {RotationAngleMethod::kTrace, RotationAngleMethod::kQuaternion}) {
      const ApeResult ape = AbsolutePoseError(gt, est, inverse, angle);
      EXPECT_EQ(ape.rotation_deg.count, 200u);
      EXPECT_NEAR(ape.rotation_deg.mean, 0.01 * 180 / std::numbers::pi, 1e-9);
      EXPECT_NEAR(ape.rotation_deg.std, 0.0, 1e-9);
      EXPECT_NEAR(ape.translation_m.rmse, 0.5, 1e-12);
      EXPECT_NEAR(ape.translation_m.sse, 200 * 0.25, 1e-9);
      EXPECT_DOUBLE_EQ(ape.translation_m.rmse, AbsoluteTrajectoryError(gt, est));
    }
  }
}

}  // namespace
}  // namespace vo
