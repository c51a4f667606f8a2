#include <filesystem>
#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "metrics/axes.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::Quoted;
using testing::RunVoBench;

double MaxPositionDifference(const Trajectory& a, const Trajectory& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a.poses[i].translation - b.poses[i].translation).norm());
  return worst;
}

// KITTI 00 GT with its times.txt to TUM and back: the same poses and stamps.
TEST(TrajCommand, KittiWithTimesToTumAndBack) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const fs::path dir = testing::MakeTempDir("traj_convert");
  const testing::CommandResult to_tum = RunVoBench("traj " + Quoted(kitti / "poses" / "00.txt") + " --times " +
                                                   Quoted(kitti / "times" / "00.txt") + " --out " + Quoted(dir / "00.tum"));
  ASSERT_EQ(to_tum.exit_code, 0) << to_tum.output;
  EXPECT_THAT(to_tum.output, HasSubstr("4541 poses"));
  EXPECT_THAT(to_tum.output, HasSubstr("wrote"));
  const Trajectory tum = ReadTrajectory(dir / "00.tum", TrajectoryFormat::kTum);
  const Trajectory gt = ReadTrajectory(kitti / "poses" / "00.txt");
  ASSERT_EQ(tum.size(), gt.size());
  EXPECT_EQ(tum.t_ns, ReadKittiTimes(kitti / "times" / "00.txt"));
  EXPECT_LT(MaxPositionDifference(tum, gt), 1e-9);
  const testing::CommandResult back =
      RunVoBench("traj " + Quoted(dir / "00.tum") + " --out " + Quoted(dir / "00_back.txt") + " --out-format kitti");
  ASSERT_EQ(back.exit_code, 0) << back.output;
  const Trajectory again = ReadTrajectory(dir / "00_back.txt", TrajectoryFormat::kKitti);
  EXPECT_LT(MaxPositionDifference(again, gt), 1e-9);
}

double MaxRotationDifference(const Trajectory& a, const Trajectory& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a.poses[i].rotation - b.poses[i].rotation).cwiseAbs().maxCoeff());
  return worst;
}

// The real fr2_desk ORB estimate (TUM) to KITTI with its stamps in a
// times.txt, and back to TUM with --times: the same poses (1e-9) and the
// same stamps (exact nanoseconds).
TEST(TrajCommand, TumToKittiAndBackIsIdentity) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path in = testing::FixturesDir() / "tum" / "fr2_desk_ORB.txt";
  const fs::path dir = testing::MakeTempDir("traj_tum_kitti");
  const testing::CommandResult to_kitti =
      RunVoBench("traj " + Quoted(in) + " --out " + Quoted(dir / "k.txt") + " --out-format kitti --out-times " +
                 Quoted(dir / "times.txt"));
  ASSERT_EQ(to_kitti.exit_code, 0) << to_kitti.output;
  const Trajectory original = ReadTrajectory(in);
  const Trajectory kitti = ReadTrajectory(dir / "k.txt", TrajectoryFormat::kKitti);
  EXPECT_FALSE(kitti.has_stamps());
  ASSERT_EQ(kitti.size(), original.size());
  const testing::CommandResult back = RunVoBench("traj " + Quoted(dir / "k.txt") + " --times " +
                                                 Quoted(dir / "times.txt") + " --out " + Quoted(dir / "back.tum"));
  ASSERT_EQ(back.exit_code, 0) << back.output;
  const Trajectory again = ReadTrajectory(dir / "back.tum", TrajectoryFormat::kTum);
  ASSERT_EQ(again.size(), original.size());
  EXPECT_EQ(again.t_ns, original.t_ns);
  EXPECT_LT(MaxPositionDifference(again, original), 1e-9);
  EXPECT_LT(MaxRotationDifference(again, original), 1e-9);
}

// NED to FLU by hand: both are x forward; FLU's y (left) and z (up) are
// NED's -y (right) and -z (down). A body at NED (1, 2, 3) yawed 90 deg to
// the right (about NED's down axis) is at FLU (1, -2, -3), yawed -90 deg
// about FLU's up axis: the same turn to the right.
TEST(TrajCommand, NedToFluOfAConstructedTrajectory) {
  const fs::path dir = testing::MakeTempDir("traj_ned_flu");
  Trajectory ned;
  const Eigen::Matrix3d yaw_right_ned = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ned.poses = {Rigid3d(), Rigid3d(yaw_right_ned, Eigen::Vector3d(1, 2, 3))};
  WriteTrajectory(dir / "ned.txt", ned, TrajectoryFormat::kKitti);
  const testing::CommandResult r = RunVoBench("traj " + Quoted(dir / "ned.txt") +
                                              " --axes-from ned --axes-to flu --out " + Quoted(dir / "flu.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Trajectory flu = ReadTrajectory(dir / "flu.txt");
  ASSERT_EQ(flu.size(), 2u);
  EXPECT_LT((flu.poses[0].translation).norm(), 1e-15);
  EXPECT_LT((flu.poses[0].rotation - Eigen::Matrix3d::Identity()).norm(), 1e-15);
  EXPECT_LT((flu.poses[1].translation - Eigen::Vector3d(1, -2, -3)).norm(), 1e-12);
  const Eigen::Matrix3d yaw_right_flu = Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((flu.poses[1].rotation - yaw_right_flu).norm(), 1e-12);
  // The body's forward axis (x) points to the right in both: NED +y, FLU -y.
  EXPECT_LT((flu.poses[1].rotation.col(0) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
}

// Axis changes are the library's ChangeAxes (world and body axes both);
// transforms multiply as P := L P R.
TEST(TrajCommand, AxesAndTransformsMatchTheLibrary) {
  const fs::path dir = testing::MakeTempDir("traj_axes");
  const Trajectory t = RandomDrive(200, 9);
  WriteTrajectory(dir / "in.txt", t, TrajectoryFormat::kKitti);
  const testing::CommandResult r =
      RunVoBench("traj " + Quoted(dir / "in.txt") + " --axes-from rdf --axes-to ned --out " + Quoted(dir / "ned.txt"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Trajectory ned = ReadTrajectory(dir / "ned.txt");
  const Trajectory expected = ChangeAxes(t, Axes::kRdf, Axes::kNed);
  EXPECT_LT(MaxPositionDifference(ned, expected), 1e-12);
  // Right transform from a file, left inline: P := L P R.
  std::ofstream(dir / "right.txt") << "0 -1 0 0.5\n1 0 0 0\n0 0 1 0\n";
  const testing::CommandResult r2 = RunVoBench("traj " + Quoted(dir / "in.txt") + " --transform-right " +
                                               Quoted(dir / "right.txt") + " --transform-left '1 0 0 10 0 1 0 0 0 0 1 0'" +
                                               " --out " + Quoted(dir / "moved.txt"));
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  const Trajectory moved = ReadTrajectory(dir / "moved.txt");
  Rigid3d right(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.5, 0, 0));
  right.rotation << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  for (std::size_t i = 0; i < t.size(); i += 37) {
    const Rigid3d want = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(10, 0, 0)) * t.poses[i] * right;
    EXPECT_LT((moved.poses[i].translation - want.translation).norm(), 1e-9) << i;
    EXPECT_LT((moved.poses[i].rotation - want.rotation).norm(), 1e-9) << i;
  }
}

// fr2_desk GT (300 Hz) and the ORB estimate (30 Hz): associated as eval pairs
// them, both written with the same count; the info names rate and gaps.
TEST(TrajCommand, AssociateAndDescribeRealTumFiles) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path tum = testing::FixturesDir() / "tum";
  const fs::path dir = testing::MakeTempDir("traj_assoc");
  const testing::CommandResult r = RunVoBench("traj " + Quoted(tum / "fr2_desk_groundtruth.txt") + " " +
                                              Quoted(tum / "fr2_desk_ORB.txt") + " --associate --out " +
                                              Quoted(dir / "gt.tum") + " " + Quoted(dir / "est.tum"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 2,174 pairs within 0.01 s, as eval and evo pair them (docs/metrics.md).
  EXPECT_THAT(r.output, HasSubstr("associated by timestamps: 2174 pairs"));
  EXPECT_EQ(ReadTrajectory(dir / "gt.tum").size(), 2174u);
  EXPECT_EQ(ReadTrajectory(dir / "est.tum").size(), 2174u);
  const testing::CommandResult info =
      RunVoBench("traj " + Quoted(tum / "fr2_desk_groundtruth.txt") + " --info-format json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const nlohmann::json j = nlohmann::json::parse(info.output.substr(info.output.find('{')));
  const nlohmann::json& f = j["files"][0];
  EXPECT_EQ(f["format"], "tum");
  EXPECT_GT(f["rate_hz"].get<double>(), 250);
  EXPECT_GT(f["gaps"].size(), 0u);
  // The GT's longest dropout: 1311868195.6079 -> 1311868207.5951 in the file.
  EXPECT_NEAR(f["longest_step_s"].get<double>(), 11.9872, 1e-9);
  EXPECT_THAT(info.output, Not(HasSubstr("longest first")));  // json only
  EXPECT_GT(f["path_length_m"].get<double>(), 10);
}

TEST(TrajCommand, CropKeepsTheRange) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path tum = testing::FixturesDir() / "tum";
  const fs::path dir = testing::MakeTempDir("traj_crop");
  const testing::CommandResult r = RunVoBench("traj " + Quoted(tum / "fr2_desk_ORB.txt") +
                                              " --t-start 1311868170 --t-end 1311868180 --out " + Quoted(dir / "c.tum"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Trajectory c = ReadTrajectory(dir / "c.tum");
  ASSERT_FALSE(c.empty());
  EXPECT_GE(c.t_ns.front(), 1311868170000000000);
  EXPECT_LE(c.t_ns.back(), 1311868180000000000);
}

TEST(TrajCommand, UsageErrorsNameTheOptionAndExit2) {
  const fs::path dir = testing::MakeTempDir("traj_errors");
  WriteTrajectory(dir / "in.txt", RandomDrive(30, 2), TrajectoryFormat::kKitti);
  const std::string in = Quoted(dir / "in.txt");
  struct Case {
    std::string arguments, expected;
  };
  const Case cases[] = {
      {in + " --axes-from ned --axes-to rfd", "--axes-to rfd: unknown axes"},
      {in + " --axes-from ned", "expected both --axes-from and --axes-to"},
      {in + " --format kiti", "--format kiti: unknown format"},
      {in + " --out-format tum2 --out x.txt", "--out-format tum2"},
      {in + " --transform-left '1 0 0'", "--transform-left 1 0 0: the value: found 3 numbers"},
      {in + " --t-start 5", "--t-start 5.000000000: " + (dir / "in.txt").string() + " has no timestamps"},
      {in + " --associate", "--associate: expected exactly two files"},
      {in + " " + in + " --out a.txt", "--out: got 1 output file(s) for 2 input(s)"},
      {in + " --gap-factor 0.5", "--gap-factor"},
      {in + " --out-times t.txt", "--out-times t.txt: " + (dir / "in.txt").string() + " has no timestamps"},
      {in + " --axes-from nde --axes-to flu", "--axes-from nde: unknown axes; expected rdf, ned, flu or enu; did you mean 'ned'?"},
  };
  for (const Case& c : cases) {
    const testing::CommandResult r = RunVoBench("traj " + c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.expected)) << c.arguments;
  }
  const testing::CommandResult missing = RunVoBench("traj " + Quoted(dir / "nope.txt"));
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_THAT(missing.output, HasSubstr("nope.txt"));
}

}  // namespace
}  // namespace vo
