// `vo-bench datasets`, `convert` and `validate` on KITTI odometry layouts
// built from the real seq06 frames (and broken copies of them).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "metrics/trajectory_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunVoBench;

constexpr int kFrames = 51;

using testing::Quoted;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

fs::path Seq06() { return testing::FixturesDir() / "kitti" / "seq06_first51"; }

// times.txt at exactly 10 Hz: 0.000000e+00 ... 5.000000e+00.
std::string Times10Hz() {
  std::string text;
  char line[32];
  for (int i = 0; i < kFrames; ++i) {
    std::snprintf(line, sizeof line, "%.6e\n", i / 10.0);
    text += line;
  }
  return text;
}

// <root>/sequences/06/{image_0, calib.txt, times.txt}, <root>/poses/06.txt from the real frames.
fs::path BuildKitti(const std::string& name) {
  const fs::path root = testing::MakeTempDir(name);
  const fs::path seq = root / "sequences" / "06";
  fs::create_directories(seq / "image_0");
  char file[32];
  for (int i = 0; i < kFrames; ++i) {
    std::snprintf(file, sizeof file, "%06d.png", i);
    fs::copy_file(Seq06() / "image_l" / file, seq / "image_0" / file);
  }
  WriteText(seq / "times.txt", Times10Hz());
  WriteText(seq / "calib.txt", ReadText(Seq06() / "calib.txt"));
  WriteText(root / "poses" / "06.txt", ReadText(Seq06() / "poses.txt"));
  return root;
}

// The calib's P0 numbers, read independently of the loader (first line, 12 numbers).
std::vector<double> P0() {
  std::istringstream in(Lines(ReadText(Seq06() / "calib.txt"))[0]);
  std::vector<double> p;
  for (double v; in >> v;) p.push_back(v);
  return p;
}

TEST(DatasetsCommand, ListNamesEveryRegisteredLoader) {
  const testing::CommandResult r = RunVoBench("datasets list --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  std::vector<std::string> names;
  for (const auto& l : j) names.push_back(l["name"]);
  for (const char* expected : {"kitti", "kitti_raw", "nuscenes", "youtube"}) {
    EXPECT_THAT(names, ::testing::Contains(expected));
  }
  EXPECT_FALSE(j[0]["description"].get<std::string>().empty());
}

TEST(DatasetsCommand, InfoGivesFramesDurationAndGtPathLength) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("info_kitti");
  const testing::CommandResult r = RunVoBench("datasets info " + Quoted(root) + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["dataset"], "kitti");
  ASSERT_EQ(j["sequences"].size(), 1u);
  const nlohmann::json& s = j["sequences"][0];
  EXPECT_EQ(s["id"], "06");
  EXPECT_EQ(s["split"], "train");
  EXPECT_EQ(s["frames"], kFrames);
  EXPECT_DOUBLE_EQ(s["duration_s"].get<double>(), 5.0);
  // Sum of the GT steps, from the poses file itself.
  const Trajectory gt = ReadTrajectory(Seq06() / "poses.txt", TrajectoryFormat::kKitti);
  ASSERT_EQ(gt.size(), static_cast<std::size_t>(kFrames));
  double length = 0;
  for (std::size_t i = 1; i < gt.size(); ++i) length += (gt.poses[i].translation - gt.poses[i - 1].translation).norm();
  EXPECT_GT(length, 50.0);  // seq06 starts at ~12 m/s
  EXPECT_NEAR(s["gt_path_length_m"].get<double>(), length, 1e-9);
  const std::vector<double> p = P0();
  EXPECT_EQ(s["camera"]["width"], 1226);
  EXPECT_EQ(s["camera"]["height"], 370);
  EXPECT_DOUBLE_EQ(s["camera"]["fx"].get<double>(), p[0]);
  EXPECT_EQ(s["camera"]["provenance"], "calibrated");
  EXPECT_EQ(s["tags"][0]["key"], "time_of_day");
  EXPECT_EQ(s["tags"][0]["value"], "day");
  EXPECT_EQ(j["totals"]["frames"], kFrames);
  EXPECT_NEAR(j["totals"]["gt_path_length_m"].get<double>(), length, 1e-9);

  // The table form carries the same numbers.
  const testing::CommandResult t = RunVoBench("datasets info " + Quoted(root));
  ASSERT_EQ(t.exit_code, 0) << t.output;
  EXPECT_THAT(t.output, HasSubstr("5.000"));
  EXPECT_THAT(t.output, HasSubstr("1226x370"));
  EXPECT_THAT(t.output, HasSubstr("time_of_day=day weather=clear location=karlsruhe"));

  const testing::CommandResult bad = RunVoBench("datasets info " + Quoted(root) + " --sequence 07");
  EXPECT_EQ(bad.exit_code, 2);  // a selection typo is a usage error
  EXPECT_THAT(bad.output, HasSubstr("--sequence 07: no such sequence"));
}

TEST(ConvertCommand, WritesThePlainLayout) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("convert_kitti");
  const fs::path out = testing::MakeTempDir("convert_out") / "plain";
  const testing::CommandResult r = RunVoBench("convert " + Quoted(root) + " --out " + Quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;

  // Poses: 12 columns, re-based on frame 0, equal to the GT file (whose frame 0 is identity to 1e-10).
  const std::vector<std::string> pose_lines = Lines(ReadText(out / "poses" / "06.txt"));
  ASSERT_EQ(pose_lines.size(), static_cast<std::size_t>(kFrames));
  std::istringstream first(pose_lines[0]);
  int columns = 0;
  for (double v; first >> v;) ++columns;
  EXPECT_EQ(columns, 12);
  const Trajectory written = ReadTrajectory(out / "poses" / "06.txt", TrajectoryFormat::kKitti);
  const Trajectory gt = ReadTrajectory(Seq06() / "poses.txt", TrajectoryFormat::kKitti);
  ASSERT_EQ(written.size(), gt.size());
  // P_0^-1 P_i with the general matrix inverse (R_0^-1, -R_0^-1 t_0), as the metrics re-base
  // (RebasedOnFirstFrame's default, kitti-odom-eval's np.linalg.inv); and the file itself within
  // the ~3.6e-10 by which its frame 0 differs from the identity (x ~50 m).
  const Eigen::Matrix3d r0_inverse = gt.poses[0].rotation.inverse();
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const Eigen::Matrix3d rot = r0_inverse * gt.poses[i].rotation;
    const Eigen::Vector3d t = r0_inverse * (gt.poses[i].translation - gt.poses[0].translation);
    EXPECT_LT((written.poses[i].rotation - rot).cwiseAbs().maxCoeff(), 1e-12) << i;
    EXPECT_LT((written.poses[i].translation - t).norm(), 1e-12) << i;
    EXPECT_LT((written.poses[i].rotation - gt.poses[i].rotation).cwiseAbs().maxCoeff(), 1e-8) << i;
    EXPECT_LT((written.poses[i].translation - gt.poses[i].translation).norm(), 1e-7) << i;
  }
  EXPECT_EQ(written.poses[0].translation, Eigen::Vector3d::Zero());

  // Times: seconds from the first frame.
  const std::vector<std::string> times = Lines(ReadText(out / "times" / "06.txt"));
  ASSERT_EQ(times.size(), static_cast<std::size_t>(kFrames));
  EXPECT_EQ(times[0], "0.000000000");
  EXPECT_EQ(times[1], "0.100000000");
  EXPECT_EQ(times[50], "5.000000000");

  // Intrinsics: fx fy cx cy width height.
  std::istringstream k(ReadText(out / "intrinsics" / "06.txt"));
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int w = 0, h = 0;
  k >> fx >> fy >> cx >> cy >> w >> h;
  const std::vector<double> p = P0();
  EXPECT_EQ(fx, p[0]);
  EXPECT_EQ(fy, p[5]);
  EXPECT_EQ(cx, p[2]);
  EXPECT_EQ(cy, p[6]);
  EXPECT_EQ(w, 1226);
  EXPECT_EQ(h, 370);

  // Image links: absolute targets that resolve to the dataset's images.
  for (const char* name : {"000000.png", "000050.png"}) {
    const fs::path link = out / "images" / "06" / name;
    ASSERT_TRUE(fs::is_symlink(link)) << link;
    EXPECT_TRUE(fs::read_symlink(link).is_absolute());
    EXPECT_TRUE(fs::equivalent(link, root / "sequences" / "06" / "image_0" / name));
  }
  EXPECT_FALSE(fs::exists(out / "images" / "06" / "000051.png"));

  const nlohmann::json m = nlohmann::json::parse(ReadText(out / "manifest.json"));
  EXPECT_EQ(m["dataset"], "kitti");
  EXPECT_EQ(m["format"], "vo-bench-plain");
  ASSERT_EQ(m["sequences"].size(), 1u);
  const nlohmann::json& s = m["sequences"][0];
  EXPECT_EQ(s["id"], "06");
  EXPECT_EQ(s["name"], "06");
  EXPECT_EQ(s["split"], "train");
  EXPECT_EQ(s["frames"], kFrames);
  EXPECT_EQ(s["has_gt"], true);
  EXPECT_EQ(s["poses_form"], "kitti12");
  EXPECT_EQ(s["files"]["poses"], "poses/06.txt");
  EXPECT_EQ(s["files"]["times"], "times/06.txt");
  EXPECT_EQ(s["files"]["intrinsics"], "intrinsics/06.txt");
  EXPECT_EQ(s["files"]["images"], "images/06");
  EXPECT_EQ(s["image_links"], kFrames);
  EXPECT_EQ(s["image_files"][7], "000007.png");
  EXPECT_EQ(s["t_ns"][50], 5'000'000'000LL);
  EXPECT_EQ(s["camera"]["fx"].get<double>(), p[0]);
  EXPECT_EQ(s["tags"][0]["key"], "time_of_day");
  EXPECT_EQ(s["tags"][0]["source"], "dataset_field");
  EXPECT_EQ(s["metadata"]["camera_folder"], "image_0");

  // A second convert into the same folder is refused (nothing is overwritten).
  const testing::CommandResult again = RunVoBench("convert " + Quoted(root) + " --out " + Quoted(out));
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_THAT(again.output, HasSubstr("exists and is not an empty folder"));
}

TEST(ValidateCommand, CleanDatasetPasses) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_clean");
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root) + " --decode-all");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("OK kitti: 1 sequences checked, 0 errors, 0 warnings"));
  const testing::CommandResult j = RunVoBench("validate " + Quoted(root) + " --format json");
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const nlohmann::json report = nlohmann::json::parse(j.output);
  EXPECT_EQ(report["sequences_checked"], 1);
  EXPECT_EQ(report["errors"], 0);
  EXPECT_EQ(report["ok"], true);
}

TEST(ValidateCommand, DuplicatedTimestampIsAnErrorWithBothFrames) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_dup_time");
  std::vector<std::string> times = Lines(Times10Hz());
  times[20] = times[19];  // frame 20 repeats frame 19's stamp
  std::string text;
  for (const std::string& t : times) text += t + "\n";
  WriteText(root / "sequences" / "06" / "times.txt", text);
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root) + " --format json");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["errors"], 1);
  ASSERT_FALSE(j["issues"].empty());
  bool found = false;
  for (const auto& issue : j["issues"]) {
    if (issue["severity"] != "error") continue;
    found = true;
    EXPECT_EQ(issue["frame"], 20);
    EXPECT_EQ(issue["sequence"], "06");
    EXPECT_THAT(issue["message"].get<std::string>(),
                HasSubstr("duplicate timestamp: frames 19 and 20 both at t_ns 1900000000"));
  }
  EXPECT_TRUE(found) << r.output;
}

TEST(ValidateCommand, TeleportingPoseIsAWarningWithItsFrameAndDoesNotFail) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_teleport");
  std::vector<std::string> poses = Lines(ReadText(Seq06() / "poses.txt"));
  // Frame 30 jumps 50 m along x (the 4th number of the row).
  std::istringstream in(poses[30]);
  std::vector<double> row;
  for (double v; in >> v;) row.push_back(v);
  row[3] += 50.0;
  std::string line;
  char number[40];
  for (const double v : row) {
    std::snprintf(number, sizeof number, "%.9e ", v);
    line += number;
  }
  poses[30] = line;
  std::string text;
  for (const std::string& p : poses) text += p + "\n";
  WriteText(root / "poses" / "06.txt", text);
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("warning [06]"));
  EXPECT_THAT(r.output, HasSubstr("implausible speed"));
  EXPECT_THAT(r.output, HasSubstr("m/s at frame 30 (from frame 29); expected at most 70 m/s"));
  EXPECT_THAT(r.output, HasSubstr("m/s at frame 31 (from frame 30)"));
  EXPECT_THAT(r.output, HasSubstr("OK kitti: 1 sequences checked, 0 errors"));
}

TEST(ValidateCommand, MissingImageIsAnErrorNamingTheFile) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_missing");
  const fs::path image = root / "sequences" / "06" / "image_0" / "000017.png";
  fs::remove(image);
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error [06] " + image.string() + ": missing; expected frame 17 of 51"));
  EXPECT_THAT(r.output, HasSubstr("FAILED kitti: 1 sequences checked, 1 errors, 0 warnings (1 failed to load)"));
}

TEST(ValidateCommand, ImageOfTheWrongSizeIsAnErrorWithItsFrame) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_wrong_size");
  const fs::path image = root / "sequences" / "06" / "image_0" / "000025.png";
  ASSERT_TRUE(cv::imwrite(image.string(), cv::Mat(370, 1224, CV_8UC1, cv::Scalar(90))));
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output,
              HasSubstr("error [06] " + image.string() + ": frame 25: image is 1224x370; expected the camera's 1226x370"));
  EXPECT_THAT(r.output, HasSubstr("1 errors"));
}

TEST(ValidateCommand, UndecodableImageIsAnError) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_undecodable");
  const fs::path image = root / "sequences" / "06" / "image_0" / "000050.png";
  const std::string png = ReadText(image);
  WriteText(image, png.substr(0, 200));  // header intact, pixels cut off
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error [06] " + image.string() + ": frame 50: image is truncated (truncated PNG: chunk IDAT"));
}

TEST(ValidateCommand, NegativeFocalLengthIsAnError) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildKitti("validate_negative_fx");
  const fs::path calib = root / "sequences" / "06" / "calib.txt";
  WriteText(calib, "P0: -7.070912e+02 0 6.018873e+02 0 0 7.070912e+02 1.831104e+02 0 0 0 1 0\n");
  const testing::CommandResult r = RunVoBench("validate " + Quoted(root));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  // The KITTI calib parser refuses it at load time, with the file and line.
  EXPECT_THAT(r.output, HasSubstr("error [06] " + calib.string() + ":1: P0: K = P[:, 0:3] has fx -707.091"));
  EXPECT_THAT(r.output, Not(HasSubstr("OK kitti")));
}

TEST(ValidateCommand, UnreadableDatasetsAreErrorsWithTheFileAndLine) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path empty = testing::MakeTempDir("validate_empty");
  testing::CommandResult r = RunVoBench("validate " + Quoted(empty));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("no known dataset layout found"));

  const fs::path root = BuildKitti("validate_bad_calib");
  const fs::path calib = root / "sequences" / "06" / "calib.txt";
  WriteText(calib, "P0: 700 0 600 0 0 700 180 0 0 0 1\n");
  r = RunVoBench("validate " + Quoted(root));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error [06] " + calib.string() + ":1: found 11 numbers; expected 12"));
}

}  // namespace
}  // namespace vo
