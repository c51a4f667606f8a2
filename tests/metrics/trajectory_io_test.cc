#include "metrics/trajectory_io.h"

#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "metrics/synthetic_drive.h"
#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path WriteText(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path path = dir / name;
  std::ofstream out(path, std::ios::binary);
  out << text;
  return path;
}

// The InputError message `read` throws; a test failure when it throws nothing.
template <typename Read>
std::string ErrorOf(Read&& read) {
  try {
    read();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

std::string ReadError(const fs::path& path, TrajectoryFormat format = TrajectoryFormat::kAuto) {
  return ErrorOf([&] { ReadTrajectory(path, format); });
}

const char* const kIdentityKitti = "1 0 0 0 0 1 0 0 0 0 1 0\n";
const char* const kIdentityTum = " 0 0 0 0 0 0 1\n";  // after a stamp

Eigen::Quaterniond TumQuaternion(double x, double y, double z, double w) {
  return Eigen::Quaterniond(w, x, y, z).normalized();
}

// ---- Real fixtures -------------------------------------------------------------------------

TEST(ReadTrajectory, KittiGroundTruth00) {
  VO_SKIP_WITHOUT_FIXTURES();
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(vo::testing::FixturesDir() / "kitti/poses/00.txt", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kKitti);
  EXPECT_EQ(info.columns, 12);
  EXPECT_EQ(info.lines, 4541u);
  ASSERT_EQ(t.size(), 4541u);
  EXPECT_FALSE(t.has_stamps());
  EXPECT_FALSE(t.has_frame_ids());
  // Line 1: 1.000000e+00 9.043680e-12 2.326809e-11 5.551115e-17 9.043683e-12 1.000000e+00 2.392370e-10
  //         3.330669e-16 2.326810e-11 2.392370e-10 9.999999e-01 -4.440892e-16  (kept exactly as written)
  EXPECT_EQ(t.poses[0].rotation(0, 0), 1.0);
  EXPECT_EQ(t.poses[0].rotation(0, 1), 9.043680e-12);
  EXPECT_EQ(t.poses[0].rotation(1, 0), 9.043683e-12);
  EXPECT_EQ(t.poses[0].rotation(2, 2), 9.999999e-01);
  EXPECT_EQ(t.poses[0].translation, Eigen::Vector3d(5.551115e-17, 3.330669e-16, -4.440892e-16));
  // Last line.
  const Rigid3d& last = t.poses.back();
  EXPECT_EQ(last.rotation(0, 0), 9.989093e-01);
  EXPECT_EQ(last.rotation(0, 2), -4.575093e-02);
  EXPECT_EQ(last.rotation(2, 1), 1.502136e-02);
  EXPECT_EQ(last.translation, Eigen::Vector3d(-5.583931e+00, -3.562758e+00, 9.696153e+01));
}

TEST(ReadTrajectory, KittiThirteenColumnsStartAtFrame2) {
  VO_SKIP_WITHOUT_FIXTURES();
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(vo::testing::FixturesDir() / "kitti/estimates/kitti-odom-eval_example_0/09.txt",
                                      TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kKitti);
  EXPECT_EQ(info.columns, 13);
  ASSERT_EQ(t.size(), 1589u);
  ASSERT_EQ(t.frame_ids.size(), 1589u);
  EXPECT_EQ(t.frame_ids.front(), 2);
  EXPECT_EQ(t.frame_ids[1], 3);
  EXPECT_EQ(t.frame_ids.back(), 1590);
  EXPECT_EQ(t.poses[0].rotation(0, 0), 0.9999999999999999);
  EXPECT_EQ(t.poses[0].rotation(2, 2), 0.9999999999999998);
  EXPECT_EQ(t.poses[0].translation.z(), -6.938893903907228e-18);
  EXPECT_EQ(t.poses.back().rotation(2, 0), 0.32092845930045283);
  EXPECT_EQ(t.poses.back().translation, Eigen::Vector3d(-0.046567291485409154, -0.006739727036692789,
                                                        0.41446543767012983));
}

TEST(ReadTrajectory, TartanVoSevenColumnTum) {
  VO_SKIP_WITHOUT_FIXTURES();
  TrajectoryReadInfo info;
  const Trajectory t =
      ReadTrajectory(vo::testing::FixturesDir() / "kitti/estimates/10_tartanvo_tum.txt", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.columns, 7);
  ASSERT_EQ(t.size(), 1201u);
  EXPECT_FALSE(t.has_stamps());
  EXPECT_EQ(t.poses[0].translation,
            Eigen::Vector3d(5.333873574612640667e+00, 4.768043359387029945e+00, 2.643533262112653759e+01));
  const Eigen::Matrix3d r0 = TumQuaternion(-9.157779459785996001e-02, -6.265371249763036776e-02,
                                           3.024157120674464405e-02, 9.933647201394882886e-01)
                                 .toRotationMatrix();
  EXPECT_LT((t.poses[0].rotation - r0).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(t.poses.back().translation,
            Eigen::Vector3d(-1.988600483269772212e+01, 5.460176788022290566e+02, -1.625239881429670064e+01));
  const Eigen::Matrix3d rn = TumQuaternion(-7.479438925056788867e-02, 1.844712590257552884e-04,
                                           9.470257805649596738e-01, -3.123266499233099958e-01)
                                 .toRotationMatrix();
  EXPECT_LT((t.poses.back().rotation - rn).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(ReadTrajectory, TumFixtures) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path dir = vo::testing::FixturesDir() / "tum";
  TrajectoryReadInfo info;
  const Trajectory orb = ReadTrajectory(dir / "fr2_desk_ORB.txt", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.columns, 8);
  ASSERT_EQ(orb.size(), 2893u);
  ASSERT_EQ(orb.t_ns.size(), 2893u);
  EXPECT_EQ(orb.t_ns.front(), 1311868164363181000);  // "1311868164.363181", no double rounding
  EXPECT_EQ(orb.t_ns.back(), 1311868263185529000);
  EXPECT_EQ(orb.poses[0].rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(orb.poses[0].translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(orb.poses.back().translation, Eigen::Vector3d(0.947602868, -0.427447319, 0.490753531));

  // The published ground truth repeats one stamp (lines 10862 and 10863, 1311868229.5760, different poses).
  const fs::path gt_path = dir / "fr2_desk_groundtruth.txt";
  EXPECT_THAT(ErrorOf([&] { ReadTrajectory(gt_path); }),
              HasSubstr(gt_path.string() + ":10863: found a duplicate timestamp 1311868229.576000000 s after "
                                           "1311868229.576000000 s on line 10862; expected strictly increasing"));
  // Three '#' header lines, then "1311868163.8697 -0.1357 -1.4217 1.4764 0.6453 -0.5498 0.3363 -0.4101".
  const TrajectoryReadOptions keep_first{TrajectoryFormat::kAuto, DuplicateStamps::kKeepFirst};
  const Trajectory gt = ReadTrajectory(gt_path, keep_first, &info);
  EXPECT_EQ(info.lines, 20960u);
  EXPECT_EQ(info.dropped_duplicate_lines, std::vector<std::size_t>{10863});
  ASSERT_EQ(gt.size(), 20956u);
  EXPECT_EQ(gt.t_ns[10862 - 4], 1311868229576000000);
  EXPECT_EQ(gt.poses[10862 - 4].translation, Eigen::Vector3d(1.4054, 0.9615, 1.3677));  // the first of the two
  EXPECT_EQ(gt.t_ns[10864 - 5], 1311868229579400000);
  EXPECT_EQ(gt.t_ns.front(), 1311868163869700000);
  EXPECT_EQ(gt.t_ns.back(), 1311868263234200000);
  EXPECT_EQ(gt.poses[0].translation, Eigen::Vector3d(-0.1357, -1.4217, 1.4764));
  const Eigen::Matrix3d r0 = TumQuaternion(0.6453, -0.5498, 0.3363, -0.4101).toRotationMatrix();
  EXPECT_LT((gt.poses[0].rotation - r0).cwiseAbs().maxCoeff(), 1e-15);

  EXPECT_EQ(ReadTrajectory(dir / "fr2_desk_ORB_kf_mono.txt").size(), 157u);
  EXPECT_EQ(ReadTrajectory(dir / "freiburg1_xyz-groundtruth.txt").size(), 3000u);
  const Trajectory rgbdslam = ReadTrajectory(dir / "freiburg1_xyz-rgbdslam.txt");
  ASSERT_EQ(rgbdslam.size(), 788u);
  EXPECT_EQ(rgbdslam.t_ns.front(), 1305031102160407000);
}

TEST(ReadTrajectory, EurocGroundTruthCsv) {
  VO_SKIP_WITHOUT_FIXTURES();
  TrajectoryReadInfo info;
  const Trajectory t =
      ReadTrajectory(vo::testing::FixturesDir() / "euroc/V102_groundtruth.csv", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kEuroc);
  EXPECT_EQ(info.columns, 17);
  ASSERT_EQ(t.size(), 16702u);
  EXPECT_EQ(t.t_ns.front(), 1403715524907143168);
  EXPECT_EQ(t.t_ns.back(), 1403715608412143104);
  EXPECT_EQ(t.poses[0].translation, Eigen::Vector3d(0.515356, 1.996773, 0.971104));
  // Scalar first: q_RS_w = 0.161996, x 0.789985, y -0.205376, z 0.554528.
  const Eigen::Quaterniond q0 = Eigen::Quaterniond(0.161996, 0.789985, -0.205376, 0.554528).normalized();
  EXPECT_LT((t.poses[0].rotation - q0.toRotationMatrix()).cwiseAbs().maxCoeff(), 1e-15);
  const Eigen::Quaterniond read_q = t.poses[0].Quaternion();
  EXPECT_NEAR(std::abs(read_q.w()), 0.161996, 1e-6);
  EXPECT_NEAR(std::abs(read_q.x()), 0.789985, 1e-6);
  EXPECT_EQ(t.poses.back().translation, Eigen::Vector3d(0.524978, 1.987190, 0.971496));
}

TEST(ReadTrajectory, EurocEstimateInTumWithExponentStamps) {
  VO_SKIP_WITHOUT_FIXTURES();
  // evo's export repeats four stamps (e.g. lines 432/433, 1.403715572212143183e+09).
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(vo::testing::FixturesDir() / "euroc/V102.txt",
                                      {TrajectoryFormat::kTum, DuplicateStamps::kKeepFirst}, &info);
  ASSERT_EQ(info.dropped_duplicate_lines.size(), 4u);
  EXPECT_EQ(info.dropped_duplicate_lines[0], 433u);
  ASSERT_EQ(t.size(), 803u);
  EXPECT_EQ(t.t_ns.front(), 1403715529112143517);  // "1.403715529112143517e+09"
  EXPECT_EQ(t.t_ns.back(), 1403715609312143564);
  EXPECT_EQ(t.poses[0].translation.x(), -6.151000000000000217e-02);
}

TEST(ReadKittiTimes, Sequence00) {
  VO_SKIP_WITHOUT_FIXTURES();
  const std::vector<std::int64_t> t = ReadKittiTimes(vo::testing::FixturesDir() / "kitti/times/00.txt");
  ASSERT_EQ(t.size(), 4541u);
  EXPECT_EQ(t[0], 0);
  EXPECT_EQ(t[1], 103735900);      // 1.037359e-01
  EXPECT_EQ(t.back(), 470581600000);  // 4.705816e+02
}

// ---- Seconds <-> nanoseconds ---------------------------------------------------------------

TEST(ParseSecondsToNanoseconds, ExactDecimalRounding) {
  EXPECT_EQ(ParseSecondsToNanoseconds("1311868164.363181"), 1311868164363181000);
  EXPECT_EQ(ParseSecondsToNanoseconds("1.403715529112143517e+09"), 1403715529112143517);
  EXPECT_EQ(ParseSecondsToNanoseconds("1311868164.3631810004"), 1311868164363181000);
  EXPECT_EQ(ParseSecondsToNanoseconds("1311868164.3631810005"), 1311868164363181001);
  EXPECT_EQ(ParseSecondsToNanoseconds("-1311868164.3631810005"), -1311868164363181001);
  EXPECT_EQ(ParseSecondsToNanoseconds("0.000000e+00"), 0);
  EXPECT_EQ(ParseSecondsToNanoseconds("-0.0"), 0);
  EXPECT_EQ(ParseSecondsToNanoseconds("1e-9"), 1);
  EXPECT_EQ(ParseSecondsToNanoseconds("4e-10"), 0);
  EXPECT_EQ(ParseSecondsToNanoseconds("5e-10"), 1);
  EXPECT_EQ(ParseSecondsToNanoseconds("+2.5"), 2500000000);
  EXPECT_EQ(ParseSecondsToNanoseconds(".5"), 500000000);
  EXPECT_EQ(ParseSecondsToNanoseconds("7."), 7000000000);
  EXPECT_EQ(ParseSecondsToNanoseconds("12E2"), 1200000000000);
  EXPECT_EQ(ParseSecondsToNanoseconds("0e999999999999"), 0);
  EXPECT_EQ(ParseSecondsToNanoseconds("9223372036.854775807"), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(ParseSecondsToNanoseconds("9223372036.854775808"), std::nullopt);
  EXPECT_EQ(ParseSecondsToNanoseconds("1e11"), std::nullopt);
  EXPECT_EQ(ParseSecondsToNanoseconds("1e999999999999"), std::nullopt);
  for (const char* bad : {"", ".", "-", "e5", "1e", "1e+", "abc", "1.2.3", "nan", "inf", "1,5", " 1"}) {
    EXPECT_EQ(ParseSecondsToNanoseconds(bad), std::nullopt) << bad;
  }
}

TEST(FormatNanosecondsAsSeconds, IntegerSplit) {
  EXPECT_EQ(FormatNanosecondsAsSeconds(1311868164363181000), "1311868164.363181000");
  EXPECT_EQ(FormatNanosecondsAsSeconds(0), "0.000000000");
  EXPECT_EQ(FormatNanosecondsAsSeconds(-1), "-0.000000001");
  EXPECT_EQ(FormatNanosecondsAsSeconds(std::numeric_limits<std::int64_t>::min()), "-9223372036.854775808");
}

TEST(TrajectoryFormat, NamesRoundTrip) {
  for (TrajectoryFormat f :
       {TrajectoryFormat::kAuto, TrajectoryFormat::kKitti, TrajectoryFormat::kTum, TrajectoryFormat::kEuroc}) {
    EXPECT_EQ(ParseTrajectoryFormat(ToString(f)), f);
  }
  EXPECT_EQ(ToString(TrajectoryFormat::kKitti), "kitti");
  EXPECT_EQ(ParseTrajectoryFormat("TUM"), TrajectoryFormat::kTum);
  EXPECT_EQ(ParseTrajectoryFormat("csv"), std::nullopt);
}

// ---- Round trips ---------------------------------------------------------------------------

Trajectory RandomTrajectory(std::size_t n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<std::int64_t> step(1, 200000000);
  Trajectory t;
  std::int64_t stamp = 1311868164363181000;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Quaterniond q =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    t.poses.push_back(Rigid3d::FromQuaternion(q, Eigen::Vector3d(normal(rng), normal(rng), normal(rng)) * 100.0));
    t.t_ns.push_back(stamp);
    stamp += step(rng);
    t.frame_ids.push_back(static_cast<std::int64_t>(3 * i + 2));
  }
  return t;
}

// Rotation -> double quaternion -> rotation: the quaternion's own rounding (half an ulp in each of
// four components) moves the matrix by up to ~5 ulp of 1 (1.11e-15 was the worst of 200,000 random
// poses); translations and stamps come back bit-exact.
constexpr double kQuaternionRoundTrip = 1.5e-15;

void ExpectSamePoses(const Trajectory& a, const Trajectory& b, double tolerance) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_LE((a.poses[i].rotation - b.poses[i].rotation).cwiseAbs().maxCoeff(), tolerance) << i;
    EXPECT_EQ(a.poses[i].translation, b.poses[i].translation) << i;
  }
}

TEST(WriteTrajectory, KittiRoundTripIsExact) {
  const fs::path dir = vo::testing::MakeTempDir("io_kitti_rt");
  Trajectory t = RandomTrajectory(200, 1);
  const std::vector<std::int64_t> ids = t.frame_ids;
  t.t_ns.clear();
  WriteTrajectory(dir / "with_ids.txt", t, TrajectoryFormat::kKitti);
  TrajectoryReadInfo info;
  const Trajectory with_ids = ReadTrajectory(dir / "with_ids.txt", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.columns, 13);
  EXPECT_EQ(with_ids.frame_ids, ids);
  ExpectSamePoses(t, with_ids, 0.0);

  t.frame_ids.clear();
  WriteTrajectory(dir / "plain.txt", t, TrajectoryFormat::kKitti);
  const Trajectory plain = ReadTrajectory(dir / "plain.txt", TrajectoryFormat::kKitti, &info);
  EXPECT_EQ(info.columns, 12);
  EXPECT_FALSE(plain.has_frame_ids());
  ExpectSamePoses(t, plain, 0.0);
}

TEST(WriteTrajectory, TumRoundTripKeepsStampsExactly) {
  const fs::path dir = vo::testing::MakeTempDir("io_tum_rt");
  Trajectory t = RandomTrajectory(2000, 2);
  t.frame_ids.clear();
  t.t_ns[0] = -1500000001;  // negative stamps print as "-1.500000001"
  t.t_ns[1] = -1;
  t.t_ns[2] = 0;
  WriteTrajectory(dir / "stamped.txt", t, TrajectoryFormat::kTum);
  TrajectoryReadInfo info;
  const Trajectory stamped = ReadTrajectory(dir / "stamped.txt", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.columns, 8);
  EXPECT_EQ(stamped.t_ns, t.t_ns);
  ExpectSamePoses(t, stamped, kQuaternionRoundTrip);

  t.t_ns.clear();
  WriteTrajectory(dir / "unstamped.txt", t, TrajectoryFormat::kTum);
  const Trajectory unstamped = ReadTrajectory(dir / "unstamped.txt", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kTum);
  EXPECT_EQ(info.columns, 7);
  EXPECT_FALSE(unstamped.has_stamps());
  ExpectSamePoses(t, unstamped, kQuaternionRoundTrip);
}

TEST(WriteTrajectory, EurocRoundTripAndAutoByExtension) {
  const fs::path dir = vo::testing::MakeTempDir("io_euroc_rt");
  Trajectory t = RandomTrajectory(2000, 3);
  t.frame_ids.clear();
  WriteTrajectory(dir / "data.csv", t, TrajectoryFormat::kAuto);  // .csv -> EuRoC
  TrajectoryReadInfo info;
  const Trajectory back = ReadTrajectory(dir / "data.csv", TrajectoryFormat::kAuto, &info);
  EXPECT_EQ(info.format, TrajectoryFormat::kEuroc);
  EXPECT_EQ(info.columns, 8);
  EXPECT_EQ(back.t_ns, t.t_ns);
  ExpectSamePoses(t, back, kQuaternionRoundTrip);
  // Same content under another name: found by the "p_RS_R_x" header.
  fs::copy_file(dir / "data.csv", dir / "data.txt");
  EXPECT_EQ(ReadTrajectory(dir / "data.txt").t_ns, t.t_ns);
}

TEST(WriteTrajectory, RefusesWhatTheFormatCannotHold) {
  const fs::path dir = vo::testing::MakeTempDir("io_write_bad");
  Trajectory t = RandomTrajectory(3, 4);
  t.t_ns.clear();
  EXPECT_THAT(ErrorOf([&] { WriteTrajectory(dir / "a.csv", t, TrajectoryFormat::kEuroc); }),
              HasSubstr("no timestamps"));
  t.t_ns = {5, 5, 6};
  EXPECT_THAT(ErrorOf([&] { WriteTrajectory(dir / "b.txt", t, TrajectoryFormat::kTum); }),
              HasSubstr("expected strictly increasing timestamps"));
  t.t_ns = {1, 2};
  EXPECT_THAT(ErrorOf([&] { WriteTrajectory(dir / "c.txt", t, TrajectoryFormat::kTum); }),
              HasSubstr("2 timestamps for 3 poses"));
  t.t_ns.clear();
  EXPECT_THAT(ErrorOf([&] { WriteTrajectory(dir / "missing_dir" / "d.txt", t, TrajectoryFormat::kKitti); }),
              HasSubstr("No such file or directory"));
}

// ---- Layout tolerance ----------------------------------------------------------------------

TEST(ReadTrajectory, BlankLinesCrLfTabsCommasAndNoTrailingNewline) {
  const fs::path dir = vo::testing::MakeTempDir("io_layout");
  const fs::path kitti = WriteText(dir, "k.txt",
                                   std::string("\n") + "1 0 0 1\t0 1 0 2 0 0 1 3\r\n" + "\n  \n" +
                                       "1 0 0 4 0 1 0 5 0 0 1 6");  // no trailing newline
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(kitti, TrajectoryFormat::kAuto, &info);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(info.lines, 5u);
  EXPECT_EQ(t.poses[1].translation, Eigen::Vector3d(4, 5, 6));

  const fs::path tum = WriteText(dir, "t.txt", "# comment\n1.5, 1, 2, 3, 0, 0, 0, 1,\n2.5,4,5,6,0,0,0,1\n\n\n");
  const Trajectory u = ReadTrajectory(tum);
  ASSERT_EQ(u.size(), 2u);
  EXPECT_EQ(u.t_ns, (std::vector<std::int64_t>{1500000000, 2500000000}));
  EXPECT_EQ(u.poses[1].translation, Eigen::Vector3d(4, 5, 6));

  // A quaternion off unit norm by less than the tolerance is normalised.
  const fs::path q = WriteText(dir, "q.txt", "1 0 0 0 0 0 0 1.005\n");
  EXPECT_LT((ReadTrajectory(q).poses[0].rotation - Eigen::Matrix3d::Identity()).norm(), 1e-15);
}

// ---- Bad input: every message names the file, the line and what was expected ----------------

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = vo::testing::MakeTempDir("io_bad"); }
  fs::path File(const std::string& name, const std::string& text) { return WriteText(dir_, name, text); }
  fs::path dir_;
};

TEST_F(BadInput, KittiWrongColumnCount) {
  const fs::path p = File("cols.txt", std::string(kIdentityKitti) + kIdentityKitti + "1 0 0 0 0 1 0 0 0 0 1\n");
  const std::string m = ReadError(p);
  EXPECT_THAT(m, HasSubstr(p.string() + ":3: found 11 numbers; expected 12 (kitti"));
}

TEST_F(BadInput, KittiMixedTwelveAndThirteen) {
  const fs::path p = File("mixed.txt", std::string(kIdentityKitti) + "5 " + kIdentityKitti);
  EXPECT_THAT(ReadError(p), HasSubstr(p.string() + ":2: found 13 numbers; expected 12"));
}

TEST_F(BadInput, ExplicitFormatDoesNotFitColumns) {
  const fs::path p = File("fmt.txt", kIdentityKitti);
  const std::string m = ReadError(p, TrajectoryFormat::kTum);
  EXPECT_THAT(m, HasSubstr(p.string() + ":1: found 12 numbers; expected 8 (TUM"));
}

TEST_F(BadInput, AutoDetectionListsAcceptedCounts) {
  const fs::path p = File("five.txt", "# header\n1 2 3 4 5\n");
  const std::string m = ReadError(p);
  EXPECT_THAT(m, HasSubstr(p.string() + ":2: found 5 numbers; expected 12 or 13 (KITTI), 8 (TUM), 7"));
  EXPECT_THAT(m, HasSubstr("EuRoC"));
}

TEST_F(BadInput, TokenThatIsNotANumber) {
  const fs::path p = File("token.txt", std::string(kIdentityKitti) + "\n" + "1 0 0 0 0 1 0 0 0 0 1 0.5x\n");
  EXPECT_THAT(ReadError(p), HasSubstr(p.string() + ":3: found \"0.5x\" in column 12; expected a number"));
}

TEST_F(BadInput, NanAndInfinity) {
  const fs::path nan = File("nan.txt", "1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(ReadError(nan), HasSubstr(nan.string() + ":1: found \"nan\" in column 4; expected a finite number"));
  const fs::path inf = File("inf.txt", std::string("1") + kIdentityTum + "2 0 -inf 0 0 0 0 1\n");
  EXPECT_THAT(ReadError(inf), HasSubstr(inf.string() + ":2: found \"-inf\" in column 3; expected a finite number"));
  const fs::path huge = File("huge.txt", "1 0 0 1e999 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(ReadError(huge), HasSubstr(huge.string() + ":1: found \"1e999\" in column 4; expected a finite number"));
}

TEST_F(BadInput, RotationThatIsNotOrthonormal) {
  const fs::path p = File("shear.txt", std::string(kIdentityKitti) + "1 0.01 0 0 0 1 0 0 0 0 1 0\n");
  const std::string m = ReadError(p);
  EXPECT_THAT(m, HasSubstr(p.string() + ":2: found a rotation that is not orthonormal: max |R^T R - I| = 0.01"));
  EXPECT_THAT(m, HasSubstr("expected a rotation (max |R^T R - I| <= 0.001"));
}

TEST(ValidateTrajectory, TheFileReadersChecksForTrajectoriesInMemory) {
  auto error = [](const Trajectory& t) {
    try {
      ValidateTrajectory(t, "est");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Trajectory t = StraightDrive(5, 1.0);
  EXPECT_EQ(error(t), "no error");
  Trajectory nan = t;
  nan.poses[2].translation.y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(error(nan), "est pose 2: found a value that is not finite (nan or inf); expected finite numbers");
  Trajectory shear = t;
  shear.poses[3].rotation(0, 1) = 0.01;
  // The words of the file reader's message, with "est pose 3" in place of FILE:LINE.
  EXPECT_THAT(error(shear), HasSubstr("est pose 3: found a rotation that is not orthonormal: max |R^T R - I| = 0.01; "
                                      "expected a rotation (max |R^T R - I| <= 0.001"));
  Trajectory reflected = t;
  reflected.poses[1].rotation(2, 2) = -1;
  EXPECT_THAT(error(reflected), HasSubstr("est pose 1: found a rotation with determinant -1"));
  Trajectory stamps = t;
  stamps.t_ns = {0, 10, 10, 20, 30};
  EXPECT_EQ(error(stamps), "est pose 2: found a duplicate timestamp 10 ns after 10 ns; expected strictly increasing "
                           "timestamps");
  stamps.t_ns = {0, 10};
  EXPECT_EQ(error(stamps), "est: found 2 timestamps for 5 poses; expected one per pose");
  Trajectory ids = t;
  ids.frame_ids = {4, 5, 7, 6, 8};
  EXPECT_EQ(error(ids), "est pose 3: found frame id 6; expected non-negative, strictly increasing frame ids");
  // Poses checked one by one already: only stamps and ids are left.
  EXPECT_NO_THROW(ValidateTrajectory(nan, "est", /*check_poses=*/false));
  EXPECT_THROW(ValidatePose(nan.poses[2], "est", 2), InputError);
}

TEST_F(BadInput, RotationWithNegativeDeterminant) {
  const fs::path p = File("reflect.txt", "1 0 0 0 0 1 0 0 0 0 -1 0\n");
  const std::string m = ReadError(p);
  EXPECT_THAT(m, HasSubstr(p.string() + ":1: found a rotation with determinant -1; expected a rotation"));
  EXPECT_THAT(m, HasSubstr("positive determinant"));
}

TEST_F(BadInput, QuaternionThatCannotBeNormalised) {
  const fs::path zero = File("zero.txt", "1 0 0 0 0 0 0 0\n");
  EXPECT_THAT(ReadError(zero), HasSubstr(zero.string() + ":1: found quaternion (xyzw) = (0 0 0 0) with norm 0; "
                                                         "expected a unit quaternion (norm within 0.01 of 1)"));
  const fs::path off = File("off.txt", std::string("1") + kIdentityTum + "2 0 0 0 0 0 0 1.5\n");
  EXPECT_THAT(ReadError(off), HasSubstr(off.string() + ":2: found quaternion (xyzw) = (0 0 0 1.5) with norm 1.5"));
  const fs::path euroc = File("q.csv", "#timestamp,p_RS_R_x\n10,0,0,0,0.5,0,0,0\n");
  EXPECT_THAT(ReadError(euroc), HasSubstr(euroc.string() + ":2: found quaternion (wxyz) = (0.5 0 0 0) with norm 0.5"));
}

TEST_F(BadInput, TumDuplicateAndDecreasingStamps) {
  const fs::path dup = File("dup.txt", std::string("1.5") + kIdentityTum + "1.500000000" + kIdentityTum);
  EXPECT_THAT(ReadError(dup), HasSubstr(dup.string() + ":2: found a duplicate timestamp 1.500000000 s after "
                                                       "1.500000000 s on line 1; expected strictly increasing"));
  const fs::path dec = File("dec.txt", std::string("# c\n2") + kIdentityTum + "\n1" + kIdentityTum);
  EXPECT_THAT(ReadError(dec), HasSubstr(dec.string() + ":4: found timestamp 1.000000000 s after 2.000000000 s on "
                                                       "line 2; expected strictly increasing timestamps"));
}

TEST_F(BadInput, KeepFirstDropsOnlyExactRepeatsAfterCheckingThem) {
  const TrajectoryReadOptions keep_first{TrajectoryFormat::kAuto, DuplicateStamps::kKeepFirst};
  const fs::path dup = File("dup.txt", "1 1 1 1 0 0 0 1\n1.0 2 2 2 0 0 0 1\n2 3 3 3 0 0 0 1\n");
  TrajectoryReadInfo info;
  const Trajectory t = ReadTrajectory(dup, keep_first, &info);
  EXPECT_EQ(t.t_ns, (std::vector<std::int64_t>{1000000000, 2000000000}));
  EXPECT_EQ(t.poses[0].translation, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(t.poses[1].translation, Eigen::Vector3d(3, 3, 3));
  EXPECT_EQ(info.dropped_duplicate_lines, std::vector<std::size_t>{2});
  // A repeated line is still validated; a stamp going backwards is still an error.
  const fs::path bad = File("bad_dup.txt", "1 1 1 1 0 0 0 1\n1 2 2 2 0 0 0 7\n");
  EXPECT_THAT(ErrorOf([&] { ReadTrajectory(bad, keep_first); }),
              HasSubstr(bad.string() + ":2: found quaternion (xyzw) = (0 0 0 7) with norm 7"));
  const fs::path back = File("back.csv", "5,0,0,0,1,0,0,0\n5,0,0,0,1,0,0,0\n4,0,0,0,1,0,0,0\n");
  EXPECT_THAT(ErrorOf([&] { ReadTrajectory(back, keep_first); }),
              HasSubstr(back.string() + ":3: found timestamp 4 ns after 5 ns on line 1; expected strictly increasing"));
}

TEST_F(BadInput, TumStampThatIsNotANumber) {
  const fs::path p = File("stamp.txt", std::string("12:30") + kIdentityTum);
  EXPECT_THAT(ReadError(p), HasSubstr(p.string() + ":1: found timestamp \"12:30\" in column 1; expected a number"));
}

TEST_F(BadInput, EurocStamps) {
  const fs::path dec = File("dec.csv", "#timestamp [ns],p_RS_R_x\n20,0,0,0,1,0,0,0\n10,0,0,0,1,0,0,0\n");
  EXPECT_THAT(ReadError(dec), HasSubstr(dec.string() + ":3: found timestamp 10 ns after 20 ns on line 2; expected "
                                                       "strictly increasing timestamps"));
  const fs::path frac = File("frac.csv", "1.5,0,0,0,1,0,0,0\n");
  EXPECT_THAT(ReadError(frac),
              HasSubstr(frac.string() + ":1: found timestamp \"1.5\" in column 1; expected integer nanoseconds"));
  const fs::path few = File("few.csv", "1,0,0,0,1,0,0\n");
  EXPECT_THAT(ReadError(few), HasSubstr(few.string() + ":1: found 7 numbers; expected at least 8 (EuRoC"));
  const fs::path empty_field = File("gap.csv", "1,0,,0,1,0,0,0\n");
  EXPECT_THAT(ReadError(empty_field), HasSubstr(empty_field.string() + ":1: found an empty field after column 2"));
}

TEST_F(BadInput, ThirteenColumnFrameIndex) {
  const fs::path neg = File("neg.txt", std::string("-1 ") + kIdentityKitti);
  EXPECT_THAT(ReadError(neg), HasSubstr(neg.string() + ":1: found frame index \"-1\" in column 1; expected a "
                                                       "non-negative integer"));
  const fs::path frac = File("frac.txt", std::string("0 ") + kIdentityKitti + "1.5 " + kIdentityKitti);
  EXPECT_THAT(ReadError(frac), HasSubstr(frac.string() + ":2: found frame index \"1.5\""));
  const fs::path order = File("order.txt", std::string("4 ") + kIdentityKitti + "\n4 " + kIdentityKitti);
  EXPECT_THAT(ReadError(order), HasSubstr(order.string() + ":3: found frame index 4 after 4 on line 1; expected "
                                                           "strictly increasing frame indices"));
}

TEST_F(BadInput, NoPoses) {
  const fs::path empty = File("empty.txt", "");
  EXPECT_THAT(ReadError(empty), HasSubstr(empty.string() + ": no poses; expected lines of 12 or 13 (KITTI)"));
  const fs::path comments = File("comments.txt", "# only\n\n# comments\n");
  EXPECT_THAT(ReadError(comments, TrajectoryFormat::kTum),
              HasSubstr(comments.string() + ": no poses; expected lines of 8 (TUM"));
  const fs::path header = File("header.csv", "#timestamp, p_RS_R_x [m]\n");
  EXPECT_THAT(ReadError(header), HasSubstr(header.string() + ": no poses; expected lines of at least 8 (EuRoC"));
}

TEST_F(BadInput, MissingOrUnreadablePath) {
  const fs::path missing = dir_ / "does_not_exist.txt";
  EXPECT_THAT(ReadError(missing), HasSubstr(missing.string() + ": cannot open: No such file or directory"));
  EXPECT_THAT(ReadError(dir_), HasSubstr(dir_.string() + ": is a directory; expected a trajectory file"));
  EXPECT_THAT(ErrorOf([&] { ReadKittiTimes(missing); }), HasSubstr(missing.string() + ": cannot open"));
}

TEST_F(BadInput, KittiTimes) {
  const fs::path two = File("times2.txt", "0.0\n0.1 0.2\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiTimes(two); }),
              HasSubstr(two.string() + ":2: found 2 numbers; expected 1 (KITTI times.txt"));
  const fs::path back = File("times_back.txt", "0.0\n0.2\n0.1\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiTimes(back); }),
              HasSubstr(back.string() + ":3: found timestamp 0.100000000 s after 0.200000000 s on line 2"));
  const fs::path empty = File("times_empty.txt", "\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiTimes(empty); }), HasSubstr(empty.string() + ": no times; expected"));
  const fs::path ok = File("times_ok.txt", "0.000000e+00\n1.037359e-01");
  EXPECT_EQ(ReadKittiTimes(ok), (std::vector<std::int64_t>{0, 103735900}));
}

TEST_F(BadInput, BinaryAndOverlongLines) {
  const fs::path png = File("image.txt", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  EXPECT_THAT(ReadError(png), HasSubstr(png.string() + ":1: found 1 number; expected 12 or 13 (KITTI)"));
  const fs::path binary = File("binary.txt", std::string("1 0 0 0 0 1 0 0 0 0 1 \x01\x02", 24) + "\n");
  EXPECT_THAT(ReadError(binary), HasSubstr(binary.string() + ":1: found \"??\" in column 12; expected a number"));
  const fs::path wide = File("wide.txt", std::string(kIdentityKitti) + std::string(3 << 20, '1') + "\n");
  EXPECT_THAT(ReadError(wide), HasSubstr(wide.string() + ":2: found a line longer than 1048576 bytes"));
}

TEST_F(BadInput, SignsAndUnderflow) {
  const fs::path tiny = File("tiny.txt", "+1 0 0 1e-400 0 1 0 -0 0 0 1 +2.5\n");
  const Trajectory t = ReadTrajectory(tiny);
  EXPECT_EQ(t.poses[0].translation, Eigen::Vector3d(0, 0, 2.5));
  const fs::path signs = File("signs.txt", "1 0 0 +-1 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(ReadError(signs), HasSubstr(signs.string() + ":1: found \"+-1\" in column 4; expected a number"));
}

TEST_F(BadInput, ErrorCarriesFileAndLine) {
  const fs::path p = File("line.txt", std::string(kIdentityKitti) + "\n\n" + "1 0 0 0 0 1 0 0 0 0 1\n");
  try {
    ReadTrajectory(p);
    FAIL() << "expected an InputError";
  } catch (const InputError& error) {
    EXPECT_EQ(error.file(), p.string());
    EXPECT_EQ(error.line(), 4u);
  }
}

}  // namespace
}  // namespace vo
