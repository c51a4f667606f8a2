#include "metrics/trajectory_edit.h"

#include <algorithm>
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

using ::testing::HasSubstr;

Rigid3d Pose(double yaw, double x, double y, double z) {
  return Rigid3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(x, y, z));
}

TEST(TransformPoses, LeftChangesTheWorldRightTheBody) {
  Trajectory t;
  t.poses = {Pose(0.1, 1, 2, 3), Pose(-0.4, 4, 5, 6)};
  t.t_ns = {10, 20};
  const Rigid3d left = Pose(0.7, -1, 0.5, 2);
  const Rigid3d right = Pose(-0.2, 0.1, 0, -0.3);
  const Trajectory out = TransformPoses(t, left, right);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.t_ns, t.t_ns);
  for (std::size_t i = 0; i < 2; ++i) {
    // By hand with 4x4 matrices: L P R.
    Eigen::Matrix4d l = Eigen::Matrix4d::Identity(), p = l, r = l;
    l.topLeftCorner<3, 3>() = left.rotation;
    l.topRightCorner<3, 1>() = left.translation;
    p.topLeftCorner<3, 3>() = t.poses[i].rotation;
    p.topRightCorner<3, 1>() = t.poses[i].translation;
    r.topLeftCorner<3, 3>() = right.rotation;
    r.topRightCorner<3, 1>() = right.translation;
    const Eigen::Matrix4d expected = l * p * r;
    EXPECT_LT((out.poses[i].rotation - expected.topLeftCorner<3, 3>()).norm(), 1e-12);
    EXPECT_LT((out.poses[i].translation - expected.topRightCorner<3, 1>()).norm(), 1e-12);
  }
  // The inverse transforms bring it back.
  const Trajectory back = TransformPoses(out, left.Inverse(), right.Inverse());
  for (std::size_t i = 0; i < 2; ++i) EXPECT_LT((back.poses[i].translation - t.poses[i].translation).norm(), 1e-12);
}

TEST(ParseRigidTransform, TwelveOrSixteenNumbers) {
  std::string error;
  const std::optional<Rigid3d> a = ParseRigidTransform("0 -1 0 1\n1 0 0 2\n0 0 1 3 # a comment\n", &error);
  ASSERT_TRUE(a) << error;
  EXPECT_DOUBLE_EQ(a->rotation(0, 1), -1);
  EXPECT_DOUBLE_EQ(a->translation.z(), 3);
  const std::optional<Rigid3d> b = ParseRigidTransform("[[0,-1,0,1],[1,0,0,2],[0,0,1,3],[0,0,0,1]]", &error);
  ASSERT_TRUE(b) << error;
  EXPECT_EQ(b->rotation, a->rotation);
  EXPECT_EQ(b->translation, a->translation);
}

TEST(ParseRigidTransform, SaysWhatIsWrong) {
  std::string error;
  EXPECT_FALSE(ParseRigidTransform("1 0 0 0 0 1 0 0 0 0 1", &error));
  EXPECT_THAT(error, HasSubstr("found 11 numbers; expected 12"));
  EXPECT_FALSE(ParseRigidTransform("1 0 0 0 0 1 0 0 0 0 1 x", &error));
  EXPECT_THAT(error, HasSubstr("'x'"));
  EXPECT_FALSE(ParseRigidTransform("2 0 0 0 0 1 0 0 0 0 1 0", &error));
  EXPECT_THAT(error, HasSubstr("not a rotation"));
  EXPECT_FALSE(ParseRigidTransform("1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1", &error));
  EXPECT_THAT(error, HasSubstr("last row"));
}

TEST(IndicesInTimeRange, InclusiveBoundsEitherOptional) {
  const std::vector<std::int64_t> t = {1, 2, 3, 4, 5};
  EXPECT_EQ(IndicesInTimeRange(t, 2, 4), (std::vector<std::size_t>{1, 2, 3}));
  EXPECT_EQ(IndicesInTimeRange(t, std::nullopt, 2), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(IndicesInTimeRange(t, 5, std::nullopt), (std::vector<std::size_t>{4}));
  EXPECT_TRUE(IndicesInTimeRange(t, 6, 7).empty());
}

TEST(SummarizeTrajectory, RateDurationAndGapsOfAConstructedFile) {
  Trajectory t = RandomDrive(101, 3);
  // 10 Hz with one 0.5 s dropout after pose 40 and one 0.15 s step after 70.
  std::int64_t now = 1'000'000'000;
  for (std::size_t i = 0; i < t.size(); ++i) {
    t.t_ns.push_back(now);
    now += i == 40 ? 500'000'000 : (i == 70 ? 150'000'000 : 100'000'000);
  }
  const TrajectorySummary s = SummarizeTrajectory(t);
  EXPECT_EQ(s.poses, 101u);
  EXPECT_TRUE(s.stamped);
  EXPECT_NEAR(s.median_step_s, 0.1, 1e-12);
  EXPECT_NEAR(s.rate_hz, 10, 1e-9);
  EXPECT_NEAR(s.duration_s, 98 * 0.1 + 0.5 + 0.15, 1e-9);
  EXPECT_EQ(s.longest_step_ns, 500'000'000);
  EXPECT_EQ(s.shortest_step_ns, 100'000'000);
  ASSERT_EQ(s.gaps.size(), 1u);  // 0.15 s is below twice the median step
  EXPECT_EQ(s.gaps[0].after, 40u);
  EXPECT_EQ(s.gaps[0].length_ns, 500'000'000);
  EXPECT_EQ(SummarizeTrajectory(t, 1.4).gaps.size(), 2u);
  const std::vector<double> d = PathDistances(t);
  EXPECT_DOUBLE_EQ(s.path_length_m, d.back());
}

TEST(SummarizeTrajectory, WithoutStampsOnlyLengthAndFrameIds) {
  Trajectory t = RandomDrive(20, 4);
  t.frame_ids = {2, 3, 4, 5, 6, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 25};
  const TrajectorySummary s = SummarizeTrajectory(t);
  EXPECT_FALSE(s.stamped);
  EXPECT_EQ(s.rate_hz, 0);
  EXPECT_TRUE(s.gaps.empty());
  EXPECT_EQ(*s.first_frame_id, 2);
  EXPECT_EQ(*s.last_frame_id, 25);
  EXPECT_EQ(s.skipped_frame_ids, 1u + 3u);
}

// The real TUM fr2_desk ground truth: a 300 Hz motion-capture file with
// dropouts. The summary agrees with a direct count over its stamps.
TEST(SummarizeTrajectory, RealTumGroundTruth) {
  VO_SKIP_WITHOUT_FIXTURES();
  TrajectoryReadOptions read;
  read.duplicate_stamps = DuplicateStamps::kKeepFirst;
  const Trajectory gt = ReadTrajectory(testing::FixturesDir() / "tum" / "fr2_desk_groundtruth.txt", read);
  const TrajectorySummary s = SummarizeTrajectory(gt);
  std::vector<std::int64_t> steps;
  for (std::size_t i = 1; i < gt.size(); ++i) steps.push_back(gt.t_ns[i] - gt.t_ns[i - 1]);
  std::vector<std::int64_t> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  const double median_s = (sorted.size() % 2 == 1 ? static_cast<double>(sorted[sorted.size() / 2])
                                                 : 0.5 * static_cast<double>(sorted[sorted.size() / 2 - 1] +
                                                                              sorted[sorted.size() / 2])) * 1e-9;
  EXPECT_NEAR(s.median_step_s, median_s, 1e-15);
  EXPECT_GT(s.rate_hz, 250);  // a 300 Hz capture, stamps to 0.1 ms
  std::size_t gaps = 0;
  for (std::int64_t step : steps) gaps += static_cast<double>(step) * 1e-9 > 2 * median_s ? 1 : 0;
  EXPECT_EQ(s.gaps.size(), gaps);
  EXPECT_GT(gaps, 0u);  // it has dropouts (docs/metrics.md: gaps of 0.05-1.7 s)
  EXPECT_EQ(s.longest_step_ns, sorted.back());
}

}  // namespace
}  // namespace vo
