#include "metrics/rpe.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "util/input_error.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

constexpr double kPi = std::numbers::pi;

Trajectory AlongZ(const std::vector<double>& z) {
  Trajectory t;
  for (double v : z) t.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, v));
  return t;
}

Rigid3d RotX(double angle, const Eigen::Vector3d& p = Eigen::Vector3d::Zero()) {
  return Rigid3d(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitX()).toRotationMatrix(), p);
}

RpeOptions Options(double delta, RpeUnit unit, RpePairs pairs, double tolerance = 0.1) {
  RpeOptions o;
  o.delta = delta;
  o.unit = unit;
  o.pairs = pairs;
  o.tolerance = tolerance;
  return o;
}

IndexPairs Pairs(const Trajectory& t, const RpeOptions& o) {
  return RpePairIndices(t, o, PoseInverse::kTranspose, RotationAngleMethod::kQuaternion);
}

// The cases and expected pairs of evo's own filter tests (MichaelGrupp/evo
// test/test_filters.py @3e69be4, poses_1..poses_6). evo passes an absolute
// tolerance; vo-bench's is relative to delta.
TEST(RpePairs, EvoFilterTestCasesByPath) {
  EXPECT_EQ(Pairs(AlongZ({0, 0.5, 0, 1}), Options(1.0, RpeUnit::kMeters, RpePairs::kAll, 0.0)),
            (IndexPairs{{0, 2}, {2, 3}}));
  EXPECT_TRUE(Pairs(AlongZ({0, 0.5, 0, 1}), Options(2.5, RpeUnit::kMeters, RpePairs::kAll, 0.0)).empty());
  EXPECT_EQ(Pairs(AlongZ({0, 0.5, 0.99, 1.0}), Options(1.0, RpeUnit::kMeters, RpePairs::kAll, 0.001)),
            (IndexPairs{{0, 3}}));
  EXPECT_EQ(Pairs(AlongZ({0, 0.9, 0.99, 0.999, 0.9999, 0.99999, 0.999999, 0.9999999}),
                  Options(1.0, RpeUnit::kMeters, RpePairs::kAll, 0.2)),
            (IndexPairs{{0, 7}}));
}

TEST(RpePairs, EvoFilterTestCasesByAngle) {
  Trajectory five;
  for (double a : {0.0, kPi, 0.0, kPi / 3, kPi}) five.poses.push_back(RotX(a));
  const double tol = 0.001;
  EXPECT_EQ(Pairs(five, Options(kPi - tol, RpeUnit::kRadians, RpePairs::kConsecutive)),
            (IndexPairs{{0, 1}, {1, 2}, {2, 4}}));
  EXPECT_EQ(Pairs(five, Options(kPi, RpeUnit::kRadians, RpePairs::kAll, 0.01 / kPi)),
            (IndexPairs{{0, 1}, {0, 4}, {1, 2}, {2, 4}}));
  // Degrees: the same pairs.
  EXPECT_EQ(Pairs(five, Options(180.0, RpeUnit::kDegrees, RpePairs::kAll, 0.01 / kPi)),
            (IndexPairs{{0, 1}, {0, 4}, {1, 2}, {2, 4}}));

  // A left-multiplied world transform changes nothing.
  const Rigid3d world(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix(),
                      Eigen::Vector3d(3, -1, 2));
  Trajectory moved = five;
  for (Rigid3d& p : moved.poses) p = world * p;
  EXPECT_EQ(Pairs(moved, Options(kPi - tol, RpeUnit::kRadians, RpePairs::kConsecutive)),
            (IndexPairs{{0, 1}, {1, 2}, {2, 4}}));

  Trajectory six;
  const Rigid3d step = RotX(kPi / 3, Eigen::Vector3d(1, 2, 3));
  six.poses.emplace_back();
  for (int i = 0; i < 3; ++i) six.poses.push_back(six.poses.back() * step);
  six.poses.push_back(six.poses.back());
  EXPECT_EQ(Pairs(six, Options(kPi - tol, RpeUnit::kRadians, RpePairs::kConsecutive)), (IndexPairs{{0, 3}}));
  EXPECT_EQ(Pairs(six, Options(kPi, RpeUnit::kRadians, RpePairs::kAll, tol / kPi)), (IndexPairs{{0, 3}, {0, 4}}));
}

TEST(RpePairs, FramesConsecutiveAndAll) {
  const Trajectory t = StraightDrive(7, 1.0);
  EXPECT_EQ(Pairs(t, Options(3, RpeUnit::kFrames, RpePairs::kConsecutive)), (IndexPairs{{0, 3}, {3, 6}}));
  EXPECT_EQ(Pairs(t, Options(3, RpeUnit::kFrames, RpePairs::kAll)),
            (IndexPairs{{0, 3}, {1, 4}, {2, 5}, {3, 6}}));
  EXPECT_TRUE(Pairs(t, Options(7, RpeUnit::kFrames, RpePairs::kAll)).empty());
}

// evo's consecutive pairs by path restart the count at each pair end, and the
// first pair starts where the path first reaches delta, not at pose 0.
TEST(RpePairs, ConsecutiveByPathStartsDeltaMetresIn) {
  const Trajectory t = StraightDrive(10, 1.0);  // poses at 0, 1, ..., 9 m
  EXPECT_EQ(Pairs(t, Options(3.0, RpeUnit::kMeters, RpePairs::kConsecutive)), (IndexPairs{{3, 6}, {6, 9}}));
}

// The two-pointer sweep against evo's search from every start, on drives
// with stops (runs of equal distances: ties go to the earliest pose) and
// reversals, for several deltas and tolerances.
class RpeAllPairsByPath : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(RpeAllPairsByPath, SweepEqualsSearchFromEveryStart) {
  const Trajectory drive = RandomDrive(2500, GetParam());
  const std::vector<double> d = PathDistances(drive);
  for (double delta : {0.5, 1.0, 7.3, 10.0, 100.0}) {
    for (double tolerance : {0.0, 0.1, 0.5, 2.0}) {
      RpeOptions o = Options(delta, RpeUnit::kMeters, RpePairs::kAll, tolerance);
      const IndexPairs fast = Pairs(drive, o);
      const IndexPairs slow = RpePairsByDistanceReference(d, delta, delta * tolerance);
      ASSERT_EQ(fast, slow) << "delta " << delta << " tolerance " << tolerance;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(RandomDrives, RpeAllPairsByPath, ::testing::Values(1u, 2u, 3u, 4u, 5u, 6u));

// Constructed distances where rounding, ties and plateaus meet: several
// equal values before and after the target, a tie between both sides.
TEST(RpeAllPairsByPathTies, EarliestOfEqualCandidates) {
  const Trajectory t = AlongZ({0, 1, 1, 1, 2, 3, 3, 3, 3, 5});
  for (double delta : {1.0, 1.5, 2.0, 2.5}) {
    for (double tolerance : {0.0, 0.5, 1.0}) {
      EXPECT_EQ(Pairs(t, Options(delta, RpeUnit::kMeters, RpePairs::kAll, tolerance)),
                RpePairsByDistanceReference(PathDistances(t), delta, delta * tolerance))
          << delta << " " << tolerance;
    }
  }
}

TEST(RpePairs, KittiFixtureSweepEqualsSearch) {
  VO_SKIP_WITHOUT_FIXTURES();
  const Trajectory gt = ReadTrajectory(testing::FixturesDir() / "kitti/poses/00.txt");
  const std::vector<double> d = PathDistances(gt);
  for (double delta : {1.0, 10.0, 100.0}) {
    EXPECT_EQ(Pairs(gt, Options(delta, RpeUnit::kMeters, RpePairs::kAll)), RpePairsByDistanceReference(d, delta, 0.1 * delta));
  }
}

TEST(Rpe, ScaleBiasOnStraightDrive) {
  // Each 2-frame pair: GT moves 2 m, the estimate 2.1 m: 0.1 m, no rotation.
  const Trajectory gt = StraightDrive(50, 1.0);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.translation *= 1.05;
  const RpeResult rpe = RelativePoseError(gt, est, Options(2, RpeUnit::kFrames, RpePairs::kAll), PoseInverse::kMatrix,
                                          RotationAngleMethod::kTrace);
  EXPECT_EQ(rpe.pairs(), 48u);
  EXPECT_NEAR(rpe.translation_m.rmse, 0.1, 1e-12);
  EXPECT_NEAR(rpe.translation_m.max, 0.1, 1e-12);
  EXPECT_NEAR(rpe.rotation_deg.max, 0.0, 1e-6);
}

TEST(Rpe, ExtraYawPerStepIsTheOneFrameRotationError) {
  const double delta = 2e-3;
  const Trajectory gt = StraightDrive(200, 1.0);
  std::vector<Rigid3d> steps(199, Rigid3d(Eigen::AngleAxisd(delta, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                                          Eigen::Vector3d(0, 0, 1)));
  const Trajectory est = ChainRelativePoses(steps);
  for (PoseInverse inverse : {PoseInverse::kMatrix, PoseInverse::kTranspose}) {
    for (RotationAngleMethod angle : {RotationAngleMethod::kTrace, RotationAngleMethod::kQuaternion}) {
      const RpeResult rpe = RelativePoseError(gt, est, RpeOptions{}, inverse, angle);
      EXPECT_EQ(rpe.pairs(), 199u);
      EXPECT_NEAR(rpe.rotation_deg.mean, delta * 180 / kPi, 1e-9);
      EXPECT_NEAR(rpe.rotation_deg.std, 0.0, 1e-9);
      EXPECT_NEAR(rpe.translation_m.max, 0.0, 1e-12);
    }
  }
}

// Rotations printed to ~7 digits (R^T R = I + S, |S| ~ 1e-7): with R^T and the
// trace the symmetric part S reaches acos near 1 and swamps a small rotation
// error; the matrix inverse cancels it for identical poses and the
// quaternion angle reads the antisymmetric part only.
TEST(Rpe, SinglePrecisionRotationsNeedTheMatrixInverseOrTheQuaternionAngle) {
  const Trajectory gt = RandomDrive(400, 21);
  Trajectory est = gt;
  for (Rigid3d& pose : est.poses) pose.rotation = pose.rotation.cast<float>().cast<double>();
  const RpeOptions one_frame;
  const double transpose_trace =
      RelativePoseError(gt, est, one_frame, PoseInverse::kTranspose, RotationAngleMethod::kTrace).rotation_deg.rmse;
  const double transpose_quaternion =
      RelativePoseError(gt, est, one_frame, PoseInverse::kTranspose, RotationAngleMethod::kQuaternion).rotation_deg.rmse;
  const double matrix_quaternion =
      RelativePoseError(gt, est, one_frame, PoseInverse::kMatrix, RotationAngleMethod::kQuaternion).rotation_deg.rmse;
  EXPECT_LT(transpose_quaternion, 2e-5);  // float rounding of the entries: ~6e-8 rad
  EXPECT_LT(matrix_quaternion, 2e-5);
  EXPECT_GT(transpose_trace, 1e-3);  // sqrt(|S|) ~ 3e-4 rad: a phantom error
}

TEST(Rpe, NoPairLeavesTheStatisticsUndefined) {
  const Trajectory t = StraightDrive(20, 1.0);
  const RpeResult rpe = RelativePoseError(t, t, Options(100.0, RpeUnit::kMeters, RpePairs::kAll), PoseInverse::kMatrix,
                                          RotationAngleMethod::kTrace);
  EXPECT_EQ(rpe.pairs(), 0u);
  EXPECT_FALSE(rpe.translation_m.defined());
}

TEST(RpeOptionsValidation, ImpossibleValuesNameTheOption) {
  auto message = [](const RpeOptions& o) -> std::string {
    try {
      ValidateRpeOptions(o);
    } catch (const OptionError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(message(Options(1.5, RpeUnit::kFrames, RpePairs::kAll)).rfind("--rpe-delta 1.5: expected a whole", 0), 0u);
  EXPECT_EQ(message(Options(0, RpeUnit::kMeters, RpePairs::kAll)).rfind("--rpe-delta 0: expected a positive", 0), 0u);
  EXPECT_EQ(message(Options(-2, RpeUnit::kMeters, RpePairs::kAll)).rfind("--rpe-delta -2:", 0), 0u);
  EXPECT_EQ(message(Options(200, RpeUnit::kDegrees, RpePairs::kAll)).rfind("--rpe-delta 200: expected at most 180", 0),
            0u);
  EXPECT_EQ(message(Options(4, RpeUnit::kRadians, RpePairs::kAll)).rfind("--rpe-delta 4: expected at most 3.14159", 0),
            0u);
  EXPECT_EQ(message(Options(1, RpeUnit::kMeters, RpePairs::kAll, -0.1)).rfind("--rpe-delta-tol -0.1:", 0), 0u);
  EXPECT_EQ(message(Options(1, RpeUnit::kMeters, RpePairs::kAll)), "");
}

TEST(RpeNames, RoundTripAndEvoAliases) {
  for (RpeUnit u : {RpeUnit::kFrames, RpeUnit::kMeters, RpeUnit::kDegrees, RpeUnit::kRadians}) {
    EXPECT_EQ(ParseRpeUnit(ToString(u)), u);
  }
  EXPECT_EQ(ParseRpeUnit("f"), RpeUnit::kFrames);
  EXPECT_EQ(ParseRpeUnit("d"), RpeUnit::kDegrees);
  EXPECT_EQ(ParseRpeUnit("r"), RpeUnit::kRadians);
  EXPECT_FALSE(ParseRpeUnit("km").has_value());
  EXPECT_EQ(ParseRpePairs("all"), RpePairs::kAll);
  EXPECT_EQ(ParseRpePairsFrom("est"), RpePairsFrom::kEstimate);
  EXPECT_FALSE(ParseRpePairsFrom("reference").has_value());
}

}  // namespace
}  // namespace vo
