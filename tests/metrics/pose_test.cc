#include "metrics/pose.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "metrics/trajectory.h"

namespace vo {
namespace {

Rigid3d RandomPose(std::uint32_t seed) {
  std::srand(seed);
  const Eigen::Quaterniond q = Eigen::Quaterniond::UnitRandom();
  return Rigid3d::FromQuaternion(q, Eigen::Vector3d::Random() * 10.0);
}

TEST(Rigid3d, InverseComposesToIdentity) {
  const Rigid3d pose = RandomPose(1);
  const Rigid3d identity = pose * pose.Inverse();
  EXPECT_LT((identity.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT(identity.translation.norm(), 1e-12);
}

TEST(Rigid3d, RotationAngleOfAxisAngle) {
  for (double angle : {0.0, 1e-3, 0.5, 2.0, std::numbers::pi}) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    EXPECT_NEAR(RotationAngle(r), angle, 1e-7) << angle;
  }
}

TEST(Rigid3d, IsRotationRejectsReflectionAndShear) {
  EXPECT_TRUE(IsRotation(Eigen::Matrix3d::Identity(), 1e-6));
  Eigen::Matrix3d reflection = Eigen::Matrix3d::Identity();
  reflection(2, 2) = -1;
  EXPECT_FALSE(IsRotation(reflection, 1e-6));
  Eigen::Matrix3d shear = Eigen::Matrix3d::Identity();
  shear(0, 1) = 0.1;
  EXPECT_FALSE(IsRotation(shear, 1e-3));
}

// The six dot products give max |R^T R - I| and the triple product det R: the
// same as the full 3x3 product and Eigen's determinant.
TEST(Rigid3d, OrthonormalityErrorIsTheFullProducts) {
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d axis(noise(rng), noise(rng), noise(rng));
    Eigen::Matrix3d r = Eigen::AngleAxisd(axis.norm(), axis.normalized()).toRotationMatrix();
    const double size = std::pow(10.0, -1.0 - k % 8);  // perturbations from 1e-1 down to 1e-8
    for (int i = 0; i < 9; ++i) r(i / 3, i % 3) += size * noise(rng);
    if (k % 5 == 0) r.col(k % 3) *= -1.0;  // reflections
    const double full = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    EXPECT_NEAR(OrthonormalityError(r), full, 1e-15 * std::max(1.0, full)) << r;
    const double tolerance = 3e-8;
    EXPECT_EQ(IsRotation(r, tolerance), full <= tolerance && r.determinant() > 0.0) << r;
  }
}

TEST(Sim3d, InverseUndoesApplication) {
  const Sim3d sim(2.5, Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d(1, 2, 3));
  const Eigen::Vector3d p(4, -5, 6);
  EXPECT_LT((sim.Inverse() * (sim * p) - p).norm(), 1e-12);
}

TEST(Trajectory, ChainingRelativePosesRebuildsRebasedTrajectory) {
  Trajectory trajectory;
  for (std::uint32_t i = 0; i < 20; ++i) trajectory.poses.push_back(RandomPose(i + 10));
  const Trajectory rebased = RebasedOnFirstFrame(trajectory);
  const Trajectory chained = ChainRelativePoses(RelativePoses(trajectory));
  ASSERT_EQ(chained.size(), rebased.size());
  for (std::size_t i = 0; i < rebased.size(); ++i) {
    EXPECT_LT((chained.poses[i].rotation - rebased.poses[i].rotation).norm(), 1e-9);
    EXPECT_LT((chained.poses[i].translation - rebased.poses[i].translation).norm(), 1e-9);
  }
}

// A backend answering in single precision gives relative rotations
// orthonormal to ~1e-7 only. Chained as they are, 100,000 of them drift off
// SO(3) (the determinant shrinks ~1e-7 a step) and every rotation metric read
// through the trace drifts with it; ChainRelativePoses projects each factor.
TEST(Trajectory, ChainingSinglePrecisionRotationsStaysOnSo3) {
  std::vector<Rigid3d> steps;
  for (std::uint32_t i = 0; i < 100000; ++i) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(1e-3 * std::sin(0.001 * i), Eigen::Vector3d(0.1, 1.0, 0.05).normalized()).toRotationMatrix();
    steps.emplace_back(r.cast<float>().cast<double>(), Eigen::Vector3d(0, 0, 1));
  }
  const Trajectory chained = ChainRelativePoses(steps);
  double worst = 0;
  for (const Rigid3d& pose : chained.poses) worst = std::max(worst, OrthonormalityError(pose.rotation));
  EXPECT_LT(worst, 1e-10);  // rounding of 100,000 exact products
  // The same product without the projection, for contrast.
  Eigen::Matrix3d product = Eigen::Matrix3d::Identity();
  for (const Rigid3d& step : steps) product = product * step.rotation;
  EXPECT_GT(OrthonormalityError(product), 1e-6);
}

TEST(Rigid3d, NearestRotationIsTheOrthogonalPolarFactor) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  // Symmetric perturbation: the polar factor of r (I + S) is r itself.
  Eigen::Matrix3d s;
  s << 2e-4, 1e-4, -3e-4, 1e-4, -1e-4, 2e-4, -3e-4, 2e-4, 5e-5;
  const Eigen::Matrix3d nearest = NearestRotation(r * (Eigen::Matrix3d::Identity() + s));
  EXPECT_LT((nearest - r).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT(OrthonormalityError(nearest), 1e-15);
}

TEST(Rigid3d, ConventionsAgreeOnExactRotations) {
  const Rigid3d pose = RandomPose(5);
  const Rigid3d a = Inverse(pose, PoseInverse::kMatrix), b = Inverse(pose, PoseInverse::kTranspose);
  EXPECT_LT((a.rotation - b.rotation).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((a.translation - b.translation).norm(), 1e-12);
  for (double angle : {1e-6, 1e-3, 0.5, 2.0, 3.1}) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, Eigen::Vector3d(3, 1, -2).normalized()).toRotationMatrix();
    EXPECT_NEAR(RotationAngle(r, RotationAngleMethod::kQuaternion), angle, 1e-12) << angle;
    EXPECT_NEAR(RotationAngle(r, RotationAngleMethod::kTrace), angle, 1e-7) << angle;
  }
}

TEST(Trajectory, PathDistancesAccumulateStepLengths) {
  Trajectory trajectory;
  for (int i = 0; i < 4; ++i) trajectory.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(3.0 * i, 4.0 * i, 0));
  const std::vector<double> d = PathDistances(trajectory);
  ASSERT_EQ(d.size(), 4u);
  EXPECT_DOUBLE_EQ(d[0], 0.0);
  EXPECT_DOUBLE_EQ(d[3], 15.0);
}

}  // namespace
}  // namespace vo
