#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunVoBench;

using testing::Quoted;

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// A GT/estimate pair of directories: two long sequences and one shorter than
// 100 m (no segment: its t_err/r_err must be null, its ATE still counted).
fs::path MakeDataset() {
  const fs::path dir = testing::MakeTempDir("eval_cli");
  fs::create_directories(dir / "gt");
  fs::create_directories(dir / "est");
  const std::size_t frames[] = {1500, 1200, 40};
  for (int s = 0; s < 3; ++s) {
    const Trajectory gt = RandomDrive(frames[s], static_cast<std::uint32_t>(s + 1));
    EstimateNoise noise;
    noise.scale = 0.98;
    const Trajectory est = NoisyEstimate(gt, static_cast<std::uint32_t>(s + 50), noise);
    const std::string name = "0" + std::to_string(s) + ".txt";
    WriteTrajectory(dir / "gt" / name, gt, TrajectoryFormat::kKitti);
    WriteTrajectory(dir / "est" / name, est, TrajectoryFormat::kKitti);
  }
  return dir;
}

TEST(EvalCommand, DirectoryFormJsonCarriesEveryFieldAndNullForUndefined) {
  const fs::path dir = MakeDataset();
  const testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est") + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["sequences"].size(), 3u);
  for (const char* key : {"t_err", "r_err", "ate", "s_err", "segments", "frames", "protocol", "alignment", "privileged"}) {
    EXPECT_TRUE(j["sequences"][0].contains(key)) << key;
    EXPECT_TRUE(j["aggregate"].contains(key) || std::string(key) == "frames") << key;
  }
  const nlohmann::json& short_seq = j["sequences"][2];
  EXPECT_EQ(short_seq["segments"], 0);
  EXPECT_TRUE(short_seq["t_err"].is_null());
  EXPECT_TRUE(short_seq["r_err"].is_null());
  EXPECT_TRUE(short_seq["ate"].is_number());
  // zerovo: t_err over the two sequences with segments, ATE over all three.
  const double t0 = j["sequences"][0]["t_err"], t1 = j["sequences"][1]["t_err"];
  EXPECT_NEAR(j["aggregate"]["t_err"].get<double>(), (t0 + t1) / 2, 1e-12);
  const double a0 = j["sequences"][0]["ate"], a1 = j["sequences"][1]["ate"], a2 = short_seq["ate"];
  EXPECT_NEAR(j["aggregate"]["ate"].get<double>(), (a0 + a1 + a2) / 3, 1e-12);
  EXPECT_EQ(j["aggregate"]["protocol"], "zerovo/v1");
  EXPECT_EQ(j["privileged"], false);
}

// --attribution: each sequence's and the dataset's share of ATE and t_err by
// rotation, scale and heading; a pure scale bias is all scale.
TEST(EvalCommand, AttributionSplitsTheErrorByPart) {
  const fs::path dir = MakeDataset();
  const testing::CommandResult r =
      RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est") + " --attribution --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  for (const nlohmann::json& s : j["sequences"]) {
    const nlohmann::json& a = s["attribution"];
    EXPECT_EQ(a["ate"]["total"], s["ate"]);
    double sum = 0;
    for (const char* part : {"rotation", "scale", "heading"}) sum += a["ate"]["shares"][part].get<double>();
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
  EXPECT_TRUE(j["sequences"][2]["attribution"]["t_err"]["total"].is_null());  // no segment
  EXPECT_EQ(j["aggregate"]["attribution"]["sequences"], 3);

  // A pure 10 % scale bias (rows of the GT with every step 10 % longer).
  const fs::path scaled = testing::MakeTempDir("eval_cli_scale");
  const Trajectory gt = RandomDrive(800, 9);
  EstimateNoise noise{0.0, 0.0, 1.1, 0.0};
  WriteTrajectory(scaled / "gt.txt", gt, TrajectoryFormat::kKitti);
  WriteTrajectory(scaled / "est.txt", NoisyEstimate(gt, 1, noise), TrajectoryFormat::kKitti);
  const testing::CommandResult t =
      RunVoBench("eval " + Quoted(scaled / "gt.txt") + " " + Quoted(scaled / "est.txt") + " --attribution");
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_THAT(t.output, HasSubstr("drift attribution"));
  EXPECT_THAT(t.output, HasSubstr("100.0%"));
}

TEST(EvalCommand, KittiProtocolPoolsSegmentsAndAlignmentIsMarkedPrivileged) {
  const fs::path dir = MakeDataset();
  const testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est") +
                                              " --protocol kitti --align sim3 --format json --segments");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["aggregate"]["aggregation"], "pooled_segments");
  EXPECT_EQ(j["aggregate"]["privileged"], true);
  double sum = 0;
  std::size_t n = 0;
  for (const auto& s : j["sequences"]) {
    for (const auto& row : s["segment_errors"]["rows"]) {
      sum += row[3].get<double>();
      ++n;
    }
  }
  EXPECT_EQ(j["aggregate"]["segments"].get<std::size_t>(), n);
  EXPECT_NEAR(j["aggregate"]["t_err"].get<double>(), 100.0 * sum / static_cast<double>(n), 1e-9);
}

TEST(EvalCommand, TableIsReadableAndSaysUndefinedAsNa) {
  const fs::path dir = MakeDataset();
  const testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("t_err[%]"));
  EXPECT_THAT(r.output, HasSubstr("n/a"));
  EXPECT_THAT(r.output, HasSubstr("mean of sequences"));
  EXPECT_THAT(r.output, HasSubstr("2 of 3 sequences"));
}

TEST(EvalCommand, MissingEstimateInDirectoryFormIsAnError) {
  const fs::path dir = MakeDataset();
  fs::remove(dir / "est" / "01.txt");
  testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("no estimate for sequence(s) 01"));
  r = RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est") + " --allow-missing");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("missing estimate: 01"));
}

struct BadInputCase {
  std::string name;
  std::string estimate_text;  // written as est.txt next to a 3-pose GT
  std::string expected;       // part of the one-line error
};

class EvalBadInput : public ::testing::TestWithParam<BadInputCase> {};

TEST_P(EvalBadInput, OneLineErrorNamingFileLineAndExpectationAndNonZeroExit) {
  const fs::path dir = testing::MakeTempDir("eval_bad");
  const std::string identity = "1 0 0 0 0 1 0 0 0 0 1 0\n";
  WriteText(dir / "gt.txt", identity + "1 0 0 1 0 1 0 0 0 0 1 0\n" + "1 0 0 2 0 1 0 0 0 0 1 0\n");
  WriteText(dir / "est.txt", GetParam().estimate_text);
  const testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "gt.txt") + " " + Quoted(dir / "est.txt"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("est.txt"));
  EXPECT_THAT(r.output, HasSubstr(GetParam().expected));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

const std::string kRow = "1 0 0 0 0 1 0 0 0 0 1 0\n";
INSTANTIATE_TEST_SUITE_P(
    Cases, EvalBadInput,
    ::testing::Values(BadInputCase{"wrong_columns", kRow + "1 0 0 0 0 1 0 0 0 0 1\n" + kRow, ":2:"},
                      BadInputCase{"not_a_number", kRow + "1 0 0 x 0 1 0 0 0 0 1 0\n" + kRow, "found \"x\" in column 4; expected a number"},
                      BadInputCase{"nan", kRow + "1 0 0 nan 0 1 0 0 0 0 1 0\n" + kRow, ":2:"},
                      BadInputCase{"not_a_rotation", kRow + "2 0 0 0 0 1 0 0 0 0 1 0\n" + kRow, "rotation"},
                      BadInputCase{"mismatched_lengths", kRow + kRow, "expected one pose per GT pose"},
                      BadInputCase{"empty", "", "no poses"}),
    [](const ::testing::TestParamInfo<BadInputCase>& case_info) { return case_info.param.name; });

TEST(EvalCommand, UnreadablePathAndUnknownOptionsFailCleanly) {
  const fs::path dir = testing::MakeTempDir("eval_paths");
  testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "nope.txt") + " " + Quoted(dir / "nope2.txt"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("nope.txt: no such file or directory"));
  WriteText(dir / "a.txt", kRow + kRow + kRow);
  r = RunVoBench("eval " + Quoted(dir / "a.txt") + " " + Quoted(dir / "a.txt") + " --protocol tartanair");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_THAT(r.output, HasSubstr("--protocol tartanair: unknown protocol; expected zerovo, kitti or evo"));
  r = RunVoBench("frobnicate");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(EvalCommand, TumEstimateAgainstTumGroundTruthByTimestamp) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path tum = testing::FixturesDir() / "tum";
  const testing::CommandResult r = RunVoBench("eval " + Quoted(tum / "fr2_desk_groundtruth.txt") + " " +
                                              Quoted(tum / "fr2_desk_ORB.txt") +
                                              " --align se3 --max-time-diff 0.02 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  const nlohmann::json& s = j["sequences"][0];
  EXPECT_EQ(s["pairing"]["method"], "timestamps");
  EXPECT_EQ(s["pairing"]["matched"], 2215);  // mutual-nearest; the TUM greedy tool keeps 2223
  EXPECT_EQ(s["pairing"]["gt_dropped_duplicate_stamp_lines"], nlohmann::json::array({10863}));
  // TUM's evaluate_ate.py: 0.008144 m over its 2223 pairs; evo 0.008146 m at 0.02 s.
  EXPECT_NEAR(s["ate"].get<double>(), 0.00814, 0.00005);
}

TEST(EvalCommand, JsonCarriesApeAndRpeStatistics) {
  const fs::path dir = MakeDataset();
  const testing::CommandResult r =
      RunVoBench("eval " + Quoted(dir / "gt" / "00.txt") + " " + Quoted(dir / "est" / "00.txt") +
                 " --format json --rpe-delta 10 --rpe-unit m --rpe-pairs all --rpe-pairs-from gt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(r.output)["sequences"][0];
  for (const char* part : {"trans", "rot"}) {
    for (const char* key : {"rmse", "mean", "median", "std", "min", "max", "sse", "count"}) {
      EXPECT_TRUE(s["ape"][part][key].is_number()) << part << " " << key;
      EXPECT_TRUE(s["rpe"][part][key].is_number()) << part << " " << key;
    }
  }
  EXPECT_EQ(s["ape"]["trans"]["rmse"], s["ate"]);
  EXPECT_EQ(s["ape"]["trans"]["count"], 1500);
  EXPECT_EQ(s["rpe"]["delta"], 10.0);
  EXPECT_EQ(s["rpe"]["unit"], "m");
  EXPECT_EQ(s["rpe"]["pairs"], "all");
  EXPECT_EQ(s["rpe"]["pairs_from"], "gt");
  EXPECT_EQ(s["rpe"]["tolerance"], 0.1);
  EXPECT_GT(s["rpe"]["trans"]["count"].get<int>(), 1000);
}

// A delta only some sequences reach leaves the others' RPE null (never 0).
TEST(EvalCommand, RpeUndefinedWhereTheDeltaIsNotReachedIsNull) {
  const fs::path dir = MakeDataset();  // sequence 02 is 40 frames, ~36 m
  const testing::CommandResult r = RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est") +
                                              " --format json --rpe-delta 100 --rpe-unit m --rpe-pairs all");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["sequences"][2]["rpe"]["trans"]["count"], 0);
  EXPECT_TRUE(j["sequences"][2]["rpe"]["trans"]["rmse"].is_null());
  EXPECT_TRUE(j["sequences"][0]["rpe"]["trans"]["rmse"].is_number());
  const testing::CommandResult table =
      RunVoBench("eval " + Quoted(dir / "gt") + " " + Quoted(dir / "est") + " --rpe-delta 100 --rpe-unit m");
  EXPECT_THAT(table.output, HasSubstr("02: no RPE pair at that delta"));
}

struct UsageCase {
  std::string name;
  std::string options;
  std::string expected;  // the start of the message after "error: "
};

class EvalUsageError : public ::testing::TestWithParam<UsageCase> {};

// An option value the input cannot be scored with: one line naming the option
// and the value, exit 2 (usage), nothing on standard output.
TEST_P(EvalUsageError, NamesTheOptionAndTheValueAndExitsTwo) {
  const fs::path dir = MakeDataset();
  const testing::CommandResult r =
      RunVoBench("eval " + Quoted(dir / "gt" / "00.txt") + " " + Quoted(dir / "est" / "00.txt") + " " + GetParam().options);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error: " + GetParam().expected));
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, EvalUsageError,
    ::testing::Values(
        UsageCase{"unknown_unit", "--rpe-unit km", "--rpe-unit km: unknown unit; expected frames, m, deg or rad"},
        UsageCase{"unknown_pairs", "--rpe-pairs some", "--rpe-pairs some: expected consecutive or all"},
        UsageCase{"unknown_pairs_from", "--rpe-pairs-from ref", "--rpe-pairs-from ref: expected est or gt"},
        UsageCase{"fractional_frames", "--rpe-delta 2.5", "--rpe-delta 2.5: expected a whole number of frames"},
        UsageCase{"negative_delta", "--rpe-delta -3 --rpe-unit m", "--rpe-delta -3: expected a positive number"},
        UsageCase{"angle_beyond_180", "--rpe-delta 270 --rpe-unit deg", "--rpe-delta 270: expected at most 180 deg"},
        UsageCase{"delta_longer_than_trajectory", "--rpe-delta 100000 --rpe-unit m",
                  "--rpe-delta 100000 m: no RPE pair on any trajectory"},
        UsageCase{"frames_delta_longer_than_trajectory", "--rpe-delta 5000",
                  "--rpe-delta 5000 frames: no RPE pair on any trajectory"},
        UsageCase{"unknown_alignment", "--align 8dof", "--align 8dof: unknown alignment"},
        UsageCase{"too_few_poses_for_sim3", "--align sim3 --align-frames 2",
                  "--align sim3: "},
        UsageCase{"more_align_frames_than_poses", "--align se3 --align-frames 99999", "--align-frames 99999: "},
        UsageCase{"origin_with_rigid_alignment", "--align sim3 --align-origin", "--align-origin with --align sim3"},
        UsageCase{"unknown_yaw_axis", "--align posyaw --yaw-axis w", "--yaw-axis w: expected x, y or z"},
        UsageCase{"crop_without_stamps", "--t-start 1", "--t-start 1.000000: "},
        UsageCase{"interpolation_without_stamps", "--interpolate-gt", "--interpolate-gt: "},
        UsageCase{"gap_without_interpolation", "--max-interpolation-gap 0.1",
                  "--max-interpolation-gap 0.1: applies only with --interpolate-gt"},
        UsageCase{"empty_range", "--t-start 5 --t-end 4", "--t-start/--t-end 5.000000000/4.000000000: the range is empty"},
        UsageCase{"unknown_format", "--format xml", "--format xml: expected table or json"}),
    [](const ::testing::TestParamInfo<UsageCase>& case_info) { return case_info.param.name; });

TEST(EvalCommand, CropThatKeepsNothingOnStampedFilesIsAUsageError) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path tum = testing::FixturesDir() / "tum";
  const std::string files = Quoted(tum / "fr2_desk_groundtruth.txt") + " " + Quoted(tum / "fr2_desk_ORB.txt");
  testing::CommandResult r = RunVoBench("eval " + files + " --t-start 2000000000");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--t-start 2000000000.000000: keeps 0 of 2174 pairs"));
  r = RunVoBench("eval " + files + " --t-start 1311868170 --t-end 1311868180 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(r.output)["sequences"][0];
  EXPECT_GT(s["pairing"]["cropped"].get<int>(), 1000);
  EXPECT_EQ(s["pairing"]["matched"].get<int>() + s["pairing"]["cropped"].get<int>(), 2174);
}

TEST(EvalCommand, InterpolatedGtReportsTheLargestGap) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path tum = testing::FixturesDir() / "tum";
  const testing::CommandResult r =
      RunVoBench("eval " + Quoted(tum / "fr2_desk_groundtruth.txt") + " " + Quoted(tum / "fr2_desk_ORB.txt") +
                 " --interpolate-gt --align se3 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json s = nlohmann::json::parse(r.output)["sequences"][0];
  EXPECT_EQ(s["pairing"]["method"], "interpolated");
  const double largest = s["pairing"]["largest_interpolation_gap_s"];
  const double limit = s["pairing"]["max_interpolation_gap_s"];
  EXPECT_GT(largest, 0.0);
  EXPECT_LE(largest, limit);
  // The default limit: twice the median GT step (fr2_desk GT: 3.3 ms).
  EXPECT_NEAR(limit, 0.0066, 0.0002);
  EXPECT_EQ(s["pairing"]["matched"].get<int>() + s["pairing"]["not_interpolated"].get<int>(), 2893);
  EXPECT_GT(s["pairing"]["matched"].get<int>(), 2000);
  EXPECT_LT(s["ate"].get<double>(), 0.0085);
}

}  // namespace
}  // namespace vo
