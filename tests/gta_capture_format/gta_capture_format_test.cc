#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/conventions.h"
#include "gta_capture_format/gtavision_import.h"
#include "gta_capture_format/validator.h"
#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const char* kFixtureRecord = "gta/2018-03-30--04-05-57--208.json";

double MaxAbs(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return (a - b).cwiseAbs().maxCoeff(); }

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void WriteTextFile(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

void ReplaceInFile(const fs::path& path, const std::string& from, const std::string& to) {
  std::string text = ReadText(path);
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  WriteTextFile(path, text);
}

std::string ExpectInputError(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

// ---------------------------------------------------------------- conventions

TEST(GtaConventions, ZeroAnglesLookNorthWithZUp) {
  const Rigid3d pose = GtaCameraToWorld({1, 2, 3}, {0, 0, 0}, GtaRotationOrder::kZXY);
  EXPECT_LT((pose.rotation.col(0) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);   // right = east
  EXPECT_LT((pose.rotation.col(1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);  // down = -up
  EXPECT_LT((pose.rotation.col(2) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);   // forward = north
  EXPECT_EQ(pose.translation, Eigen::Vector3d(1, 2, 3));
}

TEST(GtaConventions, YawPitchRollSigns) {
  // yaw 90: forward west; pitch 30: forward tilts up; roll 10: right side goes down.
  EXPECT_LT((GtaCameraToWorld({0, 0, 0}, {0, 0, 90}, GtaRotationOrder::kZXY).rotation.col(2) -
             Eigen::Vector3d(-1, 0, 0))
                .norm(),
            1e-15);
  const double c30 = std::cos(M_PI / 6), s30 = std::sin(M_PI / 6);
  EXPECT_LT((GtaCameraToWorld({0, 0, 0}, {30, 0, 0}, GtaRotationOrder::kZXY).rotation.col(2) -
             Eigen::Vector3d(0, c30, s30))
                .norm(),
            1e-15);
  const double c10 = std::cos(M_PI / 18), s10 = std::sin(M_PI / 18);
  EXPECT_LT((GtaCameraToWorld({0, 0, 0}, {0, 10, 0}, GtaRotationOrder::kZXY).rotation.col(0) -
             Eigen::Vector3d(c10, 0, -s10))
                .norm(),
            1e-15);
}

TEST(GtaConventions, RotationOrdersComposeLeftToRight) {
  // pitch 90, roll 90 (hand-worked): ZXY = Rx(90) Ry(90) sends local forward y to up and
  // local right x to north; ZYX = Ry(90) Rx(90) sends forward to east.
  const Eigen::Matrix3d zxy = GtaLocalToWorldRotation({90, 90, 0}, GtaRotationOrder::kZXY);
  EXPECT_LT((zxy * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((zxy * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  const Eigen::Matrix3d zyx = GtaLocalToWorldRotation({90, 90, 0}, GtaRotationOrder::kZYX);
  EXPECT_LT((zyx * Eigen::Vector3d::UnitY() - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  EXPECT_EQ(GtaRotationOrderName(GtaRotationOrder::kZXY), "ZXY");
  EXPECT_EQ(GtaRotationOrderFromInt(2), GtaRotationOrder::kZXY);
  EXPECT_EQ(GtaRotationOrderFromInt(6), std::nullopt);
  EXPECT_EQ(GtaRotationOrderFromName("XYZ"), GtaRotationOrder::kXYZ);
}

TEST(GtaConventions, EulerInverseRoundTripsEveryOrder) {
  for (int o = 0; o < 6; ++o) {
    const GtaRotationOrder order = *GtaRotationOrderFromInt(o);
    const int middle = GtaRotationOrderName(order)[1] - 'X';
    const double middle_angles[] = {-20, 30, 0.25};
    int t = 0;
    for (Eigen::Vector3d rot : {Eigen::Vector3d(10, 150, 170), Eigen::Vector3d(-45, -130, -100),
                                Eigen::Vector3d(0.5, 179.5, -179.5)}) {
      rot[middle] = middle_angles[t++];  // the middle angle comes back in [-90, 90]
      const Rigid3d pose = GtaCameraToWorld({1, 2, 3}, rot, order);
      const Eigen::Vector3d back = GtaEulerFromCameraToWorld(pose, order);
      EXPECT_LT((back - rot).cwiseAbs().maxCoeff(), 1e-9) << GtaRotationOrderName(order) << " " << back.transpose();
    }
    // Gimbal lock (the order's middle angle at 90 deg): the rotation is still reproduced.
    Eigen::Vector3d locked(20, 30, 40);
    locked[GtaRotationOrderName(order)[1] - 'X'] = 90;
    const Eigen::Matrix3d r = GtaLocalToWorldRotation(locked, order);
    EXPECT_LT(MaxAbs(GtaLocalToWorldRotation(GtaEulerFromLocalToWorld(r, order), order), r), 1e-12);
  }
}

TEST(GtaConventions, IntrinsicsFromVerticalFov) {
  const GtaIntrinsics k50 = GtaIntrinsicsFromVerticalFov(50, 1920, 1080, "test");
  EXPECT_NEAR(k50.fy, 1158.0337370751618, 1e-9);
  EXPECT_EQ(k50.fx, k50.fy);
  EXPECT_EQ(k50.cx, 960.0);
  EXPECT_EQ(k50.cy, 540.0);
  EXPECT_NEAR(GtaIntrinsicsFromVerticalFov(60, 1920, 1080, "test").fy, 935.3074360871938, 1e-9);
  EXPECT_THAT(ExpectInputError([] { GtaIntrinsicsFromVerticalFov(180, 1920, 1080, "clip.json"); }),
              HasSubstr("clip.json: vertical FOV 180.000000 deg; expected a value in (0, 180)"));
}

TEST(GtaConventions, ViewMatrixPathInvertsAnyLayout) {
  const Rigid3d pose = GtaCameraToWorld({100, -20, 7}, {5, -3, 140}, GtaRotationOrder::kZXY);
  // Build the game-style view matrix from the pose: view = flip(y,z) * inverse(pose).
  const Rigid3d world_to_cv = pose.Inverse();
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  view.topLeftCorner<3, 3>() = flip * world_to_cv.rotation;
  view.block<3, 1>(0, 3) = flip * world_to_cv.translation;
  for (const Eigen::Matrix4d& layout : {Eigen::Matrix4d(view), Eigen::Matrix4d(view.transpose())}) {
    const Rigid3d back = GtaCameraToWorldFromViewMatrix(layout, "test");
    EXPECT_LT(MaxAbs(back.rotation, pose.rotation), 1e-14);
    EXPECT_LT((back.translation - pose.translation).norm(), 1e-12);
  }
  Eigen::Matrix4d sheared = view;
  sheared(0, 1) += 0.01;
  EXPECT_THAT(ExpectInputError([&] { GtaCameraToWorldFromViewMatrix(sheared, "frames.csv:3"); }),
              HasSubstr("frames.csv:3: view matrix 3x3 block is not a rotation"));
  Eigen::Matrix4d projective = view;
  projective(3, 2) = -1;
  EXPECT_THAT(ExpectInputError([&] { GtaCameraToWorldFromViewMatrix(projective, "rec"); }),
              HasSubstr("rec: view matrix has neither a last row nor a last column (0, 0, 0, 1)"));
}

// The real GTAVisionExport record: Euler path vs its view matrix. This is the
// measurement that settles the roll sign and the rotation order.
TEST(GtaConventions, RealRecordEulerMatchesViewMatrix) {
  VO_SKIP_WITHOUT_FIXTURES();
  const GtaVisionRecord record = ReadGtaVisionRecord(testing::FixturesDir() / kFixtureRecord);
  ASSERT_TRUE(record.view_matrix.has_value());
  const Rigid3d from_view = GtaCameraToWorldFromViewMatrix(*record.view_matrix, "fixture");
  // The view matrix's translation encodes the recorded camera position.
  EXPECT_LT((from_view.translation - record.camera_pos).norm(), 1e-9);

  const auto euler = [&](GtaRotationOrder order, double roll_sign) {
    const Eigen::Vector3d rot(record.camera_rot[0], roll_sign * record.camera_rot[1], record.camera_rot[2]);
    return GtaCameraToWorld(record.camera_pos, rot, order).rotation;
  };
  const double zyx = MaxAbs(euler(GtaRotationOrder::kZYX, 1), from_view.rotation);
  const double zxy = MaxAbs(euler(GtaRotationOrder::kZXY, 1), from_view.rotation);
  const double zyx_flipped_roll = MaxAbs(euler(GtaRotationOrder::kZYX, -1), from_view.rotation);
  const double xyz = MaxAbs(euler(GtaRotationOrder::kXYZ, 1), from_view.rotation);
  // Measured: ZYX 1.1e-16, ZXY 2.6e-6, ZYX with the roll negated 2.0e-2, XYZ 2.0e-2.
  EXPECT_LT(zyx, 1e-12);
  EXPECT_LT(zxy, 1e-5);
  EXPECT_GT(zxy, 1e-6);  // the two orders differ only by pitch*roll terms; pitch is 0.015 deg here
  EXPECT_GT(zyx_flipped_roll, 1e-2);
  EXPECT_GT(xyz, 1e-2);
  const auto sci = [](double v) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%.3e", v);
    return std::string(buffer);
  };
  RecordProperty("zyx_max_abs", sci(zyx));
  RecordProperty("zxy_max_abs", sci(zxy));
  RecordProperty("zyx_negated_roll_max_abs", sci(zyx_flipped_roll));
  RecordProperty("xyz_max_abs", sci(xyz));

  // Decomposing the view-matrix pose with order ZYX gives back the stored angles.
  const Eigen::Vector3d angles = GtaEulerFromCameraToWorld(from_view, GtaRotationOrder::kZYX);
  EXPECT_LT((angles - record.camera_rot).cwiseAbs().maxCoeff(), 1e-9);

  // The projection matrix is the vertical-FOV one: P11 = 1/tan(fov/2), P00 = P11 * H / W.
  ASSERT_TRUE(record.proj_matrix.has_value());
  const GtaIntrinsics k = GtaIntrinsicsFromVerticalFov(record.camera_fov, record.width, record.height, "fixture");
  EXPECT_NEAR((*record.proj_matrix)(1, 1) * record.height / 2.0, k.fy, 1e-9);
  EXPECT_NEAR((*record.proj_matrix)(0, 0) * record.width / 2.0, k.fx, 1e-9);
}

TEST(GtaConventions, WeatherTableAndTimeOfDay) {
  const auto tag = [](const char* name) { return LookupGtaWeather(name)->weather_tag; };
  EXPECT_EQ(tag("EXTRASUNNY"), "clear");
  EXPECT_EQ(tag("Clear"), "clear");
  EXPECT_EQ(tag("CLOUDS"), "cloudy");
  EXPECT_EQ(tag("OVERCAST"), "cloudy");
  EXPECT_EQ(tag("THUNDER"), "rain");
  EXPECT_EQ(tag("CLEARING"), "wet_after_rain");
  EXPECT_EQ(tag("SMOG"), "fog");
  EXPECT_EQ(tag("FOGGY"), "fog");
  EXPECT_EQ(tag("XMAS"), "snow");
  EXPECT_EQ(tag("BLIZZARD"), "snow");
  EXPECT_EQ(LookupGtaWeather("Raining")->native_name, "RAIN");
  EXPECT_EQ(LookupGtaWeather("ThunderStorm")->native_name, "THUNDER");
  EXPECT_EQ(LookupGtaWeather("SUNNY"), std::nullopt);
  EXPECT_EQ(GtaTimeOfDayFromHour(4), "night");
  EXPECT_EQ(GtaTimeOfDayFromHour(5), "dawn");
  EXPECT_EQ(GtaTimeOfDayFromHour(6), "dawn");
  EXPECT_EQ(GtaTimeOfDayFromHour(7), "day");
  EXPECT_EQ(GtaTimeOfDayFromHour(17), "day");
  EXPECT_EQ(GtaTimeOfDayFromHour(18), "dusk");
  EXPECT_EQ(GtaTimeOfDayFromHour(20), "night");
  EXPECT_EQ(GtaTimeOfDayFromHour(0), "night");
  EXPECT_EQ(GtaTimeOfDayFromHour(24), "");
  EXPECT_EQ(ParseGtaGameClock("06:27:56"), 6 * 3600 + 27 * 60 + 56);
  EXPECT_EQ(ParseGtaGameClock("24:00:00"), std::nullopt);
  EXPECT_EQ(ParseGtaGameClock("6:27"), std::nullopt);
}

// ---------------------------------------------------------------- reader/writer

// A clip driving north at 10 m/s, 10 Hz, yaw 0 (or `yaw_deg`), w x h images.
GtaClip MakeClip(const std::string& id, int frames, int width = 64, int height = 36) {
  GtaClip clip;
  clip.clip_id = id;
  clip.width = width;
  clip.height = height;
  clip.game_weather = "RAIN";
  clip.game_clock_start = "22:15:00";
  clip.capture_tool = "test";
  clip.tags.road = "on_road";
  clip.tags.terrain = "urban";
  clip.tags.lens = "raindrops";
  clip.tags.lighting = "normal";
  clip.tags.location = "downtown_los_santos";
  FillDerivedGtaTags(clip);
  for (int i = 0; i < frames; ++i) {
    GtaFrame f;
    f.index = i;
    f.t_ns = i * 100'000'000LL;
    f.game_time = "22:15:0" + std::to_string(i % 10);
    f.image = GtaDefaultImagePath(i);
    f.position_m = {100.0 / 3.0, 200.0 + i * 1.0, 30.1};
    f.rotation_deg = {1.0 / 7.0, -0.3, 0.1 * i};
    f.fov_v_deg = 50;
    f.vehicle_speed_mps = 10.0;
    f.vehicle_state = "driving";
    clip.frames.push_back(f);
  }
  return clip;
}

void WriteImages(const fs::path& dir, const GtaClip& clip) {
  const cv::Mat image(clip.height, clip.width, CV_8UC3, cv::Scalar(40, 80, 120));
  for (const GtaFrame& f : clip.frames) ASSERT_TRUE(cv::imwrite((dir / f.image).string(), image));
}

fs::path WriteValidClip(const std::string& name, int frames = 12) {
  const fs::path dir = testing::MakeTempDir(name) / "gta_000001";
  const GtaClip clip = MakeClip("gta_000001", frames);
  WriteGtaClip(dir, clip);
  WriteImages(dir, clip);
  return dir;
}

TEST(GtaCaptureIo, RoundTripKeepsPosesTagsAndMatrices) {
  const fs::path dir = testing::MakeTempDir("gta_roundtrip") / "clip_a";
  GtaClip clip = MakeClip("clip_a", 5);
  clip.rotation_order = GtaRotationOrder::kYXZ;
  Eigen::Matrix4d view;
  view << 0.1, 0.2, 0.3, 1e6 / 3.0, -0.4, 0.5, 0.6, 1.0 / 3.0, 0.7, 0.8, 0.9, -7, 0, 0, 0, 1;
  clip.frames[1].view_matrix = view;
  clip.frames[1].projection_matrix = view.transpose();
  clip.frames[2].vehicle_speed_mps.reset();
  clip.frames[3].game_time.clear();
  clip.camera_height_m = 1.6;
  WriteGtaClip(dir, clip);
  const GtaClip back = ReadGtaClip(dir);
  EXPECT_EQ(back.camera_height_m, 1.6);

  EXPECT_EQ(back.clip_id, "clip_a");
  EXPECT_EQ(back.rotation_order, GtaRotationOrder::kYXZ);
  EXPECT_EQ(back.duration_s, 0.5);
  EXPECT_EQ(back.game_weather, "RAIN");
  EXPECT_EQ(back.tags.weather, "rain");
  EXPECT_EQ(back.tags.time_of_day, "night");
  EXPECT_EQ(back.tags.lens, "raindrops");
  EXPECT_EQ(back.tags.location, "downtown_los_santos");
  ASSERT_EQ(back.frames.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    const GtaFrame& a = clip.frames[i];
    const GtaFrame& b = back.frames[i];
    EXPECT_EQ(b.index, a.index);
    EXPECT_EQ(b.t_ns, a.t_ns);
    EXPECT_EQ(b.game_time, a.game_time);
    EXPECT_EQ(b.image, a.image);
    EXPECT_EQ(b.position_m, a.position_m);  // exact: shortest round-trip formatting
    EXPECT_EQ(b.rotation_deg, a.rotation_deg);
    EXPECT_EQ(b.vehicle_speed_mps, a.vehicle_speed_mps);
    EXPECT_EQ(b.view_matrix.has_value(), a.view_matrix.has_value());
    const Rigid3d pa = GtaCameraToWorld(a.position_m, a.rotation_deg, clip.rotation_order);
    const Rigid3d pb = GtaCameraToWorld(b.position_m, b.rotation_deg, back.rotation_order);
    EXPECT_EQ(pa.rotation, pb.rotation);
    EXPECT_EQ(pa.translation, pb.translation);
  }
  EXPECT_EQ(*back.frames[1].view_matrix, view);
  EXPECT_EQ(*back.frames[1].projection_matrix, view.transpose());
  EXPECT_THAT(ReadText(dir / "frames.csv"),
              HasSubstr("frame_idx,t_ns,game_time,image,cam_x_m,cam_y_m,cam_z_m,cam_pitch_deg,cam_roll_deg,"
                        "cam_yaw_deg,fov_v_deg,veh_speed_mps,veh_state,view_m00,"));
}

TEST(GtaCaptureIo, DatasetRoundTrip) {
  const fs::path root = testing::MakeTempDir("gta_dataset_rt");
  GtaDataset dataset;
  dataset.manifest.name = "two clips";
  dataset.clips = {MakeClip("a", 3), MakeClip("b", 4)};
  dataset.clips[1].tags.road = "off_road";
  WriteGtaDataset(root, dataset);
  const GtaDataset back = ReadGtaDataset(root);
  EXPECT_EQ(back.manifest.name, "two clips");
  EXPECT_EQ(back.manifest.clip_ids, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(back.clips.size(), 2u);
  EXPECT_EQ(back.clips[1].frames.size(), 4u);
  EXPECT_EQ(back.clips[1].tags.road, "off_road");
  EXPECT_FALSE(back.clips[1].camera_height_m.has_value());  // optional, absent unless written
  EXPECT_TRUE(fs::is_regular_file(root / "clips" / "b" / "clip.json"));
}

TEST(GtaCaptureIo, ErrorsNameFileLineAndField) {
  const fs::path dir = testing::MakeTempDir("gta_io_errors") / "c";
  WriteGtaClip(dir, MakeClip("c", 3));
  const std::string csv = (dir / "frames.csv").string();
  ReplaceInFile(dir / "frames.csv", "\n1,100000000,22:15:01,images/000001.jpg,33.333333333333336,",
                "\n1,100000000,22:15:01,images/000001.jpg,abc,");
  EXPECT_EQ(ExpectInputError([&] { ReadGtaClip(dir); }), csv + ":3: cam_x_m 'abc'; expected a finite number");

  WriteGtaClip(dir, MakeClip("c", 3));
  ReplaceInFile(dir / "frames.csv", "images/000002.jpg", "../../etc/x.jpg");
  EXPECT_EQ(ExpectInputError([&] { ReadGtaClip(dir); }),
            csv + ":4: image '../../etc/x.jpg'; expected a relative path inside the clip folder (no '..')");

  WriteGtaClip(dir, MakeClip("c", 3));
  ReplaceInFile(dir / "frames.csv", ",driving\n", ",driving,extra\n");
  EXPECT_EQ(ExpectInputError([&] { ReadGtaClip(dir); }), csv + ":2: 14 fields; expected 13 (one per header column)");

  WriteGtaClip(dir, MakeClip("c", 3));
  ReplaceInFile(dir / "frames.csv", "100000000,", "1e8,");
  EXPECT_EQ(ExpectInputError([&] { ReadGtaClip(dir); }), csv + ":3: t_ns '1e8'; expected an integer (nanoseconds)");

  GtaClip tall = MakeClip("c", 3);
  tall.camera_height_m = 1.5;
  WriteGtaClip(dir, tall);
  ReplaceInFile(dir / "clip.json", "\"camera_height_m\": 1.5", "\"camera_height_m\": 150");
  EXPECT_EQ(ExpectInputError([&] { ReadGtaClip(dir); }),
            (dir / "clip.json").string() +
                ": field 'camera_height_m': 150; expected the camera's height above the road in metres, > 0 and <= 10");

  WriteGtaClip(dir, MakeClip("c", 3));
  ReplaceInFile(dir / "clip.json", "\"width\": 64", "\"width\": \"64\"");
  EXPECT_EQ(ExpectInputError([&] { ReadGtaClip(dir); }),
            (dir / "clip.json").string() + ": field 'width': \"64\"; expected an integer");
}

// ---------------------------------------------------------------- validator

std::vector<std::string> Messages(const ValidationReport& report, IssueSeverity severity) {
  std::vector<std::string> out;
  for (const ValidationIssue& issue : report.issues) {
    if (issue.severity == severity) out.push_back(issue.message);
  }
  return out;
}

TEST(GtaValidator, GeneratedClipPasses) {
  const fs::path dir = WriteValidClip("gta_valid");
  const ValidationReport report = ValidateGtaClip(dir);
  EXPECT_EQ(report.issues.size(), 0u) << report.ToText();
  EXPECT_TRUE(report.ok());
}

TEST(GtaValidator, MissingImageAndMissingRow) {
  const fs::path dir = WriteValidClip("gta_missing");
  fs::remove(dir / "images" / "000005.jpg");
  ValidationReport report = ValidateGtaClip(dir);
  ASSERT_EQ(report.errors(), 1u) << report.ToText();
  EXPECT_EQ(report.issues[0].message, "image images/000005.jpg missing");
  EXPECT_EQ(report.issues[0].frame, 5);
  EXPECT_EQ(report.issues[0].line, 7u);

  // Drop the row of frame 5 (its image exists again): index gap, count mismatch, an orphan image.
  const fs::path dir2 = WriteValidClip("gta_missing_row");
  std::string csv = ReadText(dir2 / "frames.csv");
  const std::size_t row = csv.find("\n5,");
  csv.erase(row, csv.find('\n', row + 1) - row);
  WriteTextFile(dir2 / "frames.csv", csv);
  report = ValidateGtaClip(dir2);
  EXPECT_THAT(Messages(report, IssueSeverity::kError),
              ::testing::ElementsAre("num_frames 12 but frames.csv has 11 rows",
                                     "frame_idx 6 at row 5; expected 5 (frames missing, repeated or out of order)",
                                     "frame_idx 7 at row 6; expected 6 (frames missing, repeated or out of order)",
                                     "frame_idx 8 at row 7; expected 7 (frames missing, repeated or out of order)",
                                     "frame_idx 9 at row 8; expected 8 (frames missing, repeated or out of order)",
                                     "frame_idx 10 at row 9; expected 9 (frames missing, repeated or out of order)",
                                     "frame_idx 11 at row 10; expected 10 (frames missing, repeated or out of order)"));
  EXPECT_THAT(Messages(report, IssueSeverity::kWarning),
              ::testing::ElementsAre("1 image files not referenced by frames.csv (frames missing?)"));
}

TEST(GtaValidator, ReversedTime) {
  const fs::path dir = WriteValidClip("gta_reversed");
  ReplaceInFile(dir / "frames.csv", "\n4,400000000,", "\n4,300000000,");
  ReplaceInFile(dir / "frames.csv", "\n3,300000000,", "\n3,400000000,");
  const ValidationReport report = ValidateGtaClip(dir);
  EXPECT_THAT(Messages(report, IssueSeverity::kError),
              ::testing::ElementsAre("t_ns 300000000 not after the previous frame's 400000000; expected strictly "
                                     "increasing clip time"));
  EXPECT_EQ(report.issues[0].frame, 4);
  EXPECT_EQ(report.issues[0].line, 6u);
}

TEST(GtaValidator, TeleportingPose) {
  const fs::path root = testing::MakeTempDir("gta_teleport");
  GtaClip clip = MakeClip("t", 12);
  clip.frames[6].position_m.x() += 500;
  WriteGtaClip(root / "t", clip);
  WriteImages(root / "t", clip);
  const ValidationReport report = ValidateGtaClip(root / "t");
  EXPECT_THAT(Messages(report, IssueSeverity::kError),
              ::testing::ElementsAre(
                  "camera moves 500.00 m in 0.100 s from frame 5 (5000.0 m/s); expected at most 100.0 m/s "
                  "(teleport or camera switch?)",
                  "camera moves 500.00 m in 0.100 s from frame 6 (5000.0 m/s); expected at most 100.0 m/s "
                  "(teleport or camera switch?)"));
  EXPECT_EQ(report.issues[0].frame, 6);
  // Acceleration spikes around the jump are warnings: frames 6, 7 and 8.
  EXPECT_EQ(report.warnings(), 3u) << report.ToText();
  EXPECT_THAT(Messages(report, IssueSeverity::kWarning)[0], HasSubstr("m/s^2; expected at most 30.0 m/s^2"));
}

TEST(GtaValidator, YawRateIsAWarning) {
  const fs::path root = testing::MakeTempDir("gta_yaw");
  GtaClip clip = MakeClip("y", 4);
  clip.frames[2].rotation_deg.z() = 179.0;
  clip.frames[3].rotation_deg.z() = -179.0;  // +2 deg across the wrap: fine
  WriteGtaClip(root / "y", clip);
  WriteImages(root / "y", clip);
  const ValidationReport report = ValidateGtaClip(root / "y");
  EXPECT_TRUE(report.ok());
  EXPECT_THAT(Messages(report, IssueSeverity::kWarning),
              ::testing::ElementsAre("yaw rate 1789.0 deg/s; expected at most 180.0 deg/s"));
  EXPECT_EQ(report.issues[0].frame, 2);
}

TEST(GtaValidator, BadRotationOrder) {
  const fs::path dir = WriteValidClip("gta_order");
  ReplaceInFile(dir / "clip.json", "\"rotation_order\": 2", "\"rotation_order\": 9");
  const ValidationReport report = ValidateGtaClip(dir);
  ASSERT_EQ(report.issues.size(), 1u);
  EXPECT_EQ(report.issues[0].file, (dir / "clip.json").string());
  EXPECT_EQ(report.issues[0].message,
            "field 'rotation_order': 9; expected a GTA rotation order 0..5 (0 ZYX, 1 YZX, 2 ZXY, 3 XZY, 4 YXZ, 5 XYZ)");
}

TEST(GtaValidator, UnknownWeatherNameAndTagValue) {
  const fs::path dir = WriteValidClip("gta_weather");
  ReplaceInFile(dir / "clip.json", "\"game_weather\": \"RAIN\"", "\"game_weather\": \"SUNNY\"");
  ReplaceInFile(dir / "clip.json", "\"lens\": \"raindrops\"", "\"lens\": \"mud\"");
  const ValidationReport report = ValidateGtaClip(dir);
  EXPECT_THAT(Messages(report, IssueSeverity::kError),
              ::testing::ElementsAre("game_weather 'SUNNY' is not a GTA weather name; expected one of EXTRASUNNY, "
                                     "CLEAR, NEUTRAL, CLOUDS, OVERCAST, RAIN, THUNDER, CLEARING, SMOG, FOGGY, "
                                     "HALLOWEEN, SNOW, SNOWLIGHT, BLIZZARD, XMAS",
                                     "tags.lens 'mud'; expected one of clean, raindrops, dirt"));
}

TEST(GtaValidator, ImageOfTheWrongSize) {
  const fs::path dir = WriteValidClip("gta_size");
  ASSERT_TRUE(cv::imwrite((dir / "images" / "000002.jpg").string(), cv::Mat(18, 32, CV_8UC3, cv::Scalar(0))));
  const ValidationReport report = ValidateGtaClip(dir);
  EXPECT_THAT(Messages(report, IssueSeverity::kError),
              ::testing::ElementsAre("image images/000002.jpg is 32x18; expected 64x36 (clip.json width x height)"));
  EXPECT_EQ(report.issues[0].frame, 2);
}

TEST(GtaValidator, DatasetListsEveryClipOnce) {
  const fs::path root = testing::MakeTempDir("gta_validate_dataset");
  GtaDataset dataset;
  dataset.clips = {MakeClip("a", 3), MakeClip("b", 3)};
  WriteGtaDataset(root, dataset);
  for (const GtaClip& clip : dataset.clips) WriteImages(GtaClipDir(root, clip.clip_id), clip);
  EXPECT_EQ(ValidateGtaDataset(root).issues.size(), 0u) << ValidateGtaDataset(root).ToText();
  ReplaceInFile(root / "dataset.json", "\"b\"", "\"a\"");
  const ValidationReport report = ValidateGtaDataset(root);
  EXPECT_THAT(Messages(report, IssueSeverity::kError), ::testing::ElementsAre("clip 'a' listed twice"));
  EXPECT_EQ(report.issues[0].file, (root / "dataset.json").string());
}

TEST(GtaValidator, MissingFilesAreStructureErrors) {
  const fs::path dir = testing::MakeTempDir("gta_empty");
  const ValidationReport report = ValidateGtaClip(dir);
  EXPECT_THAT(Messages(report, IssueSeverity::kError),
              ::testing::ElementsAre("file missing; expected the clip's clip.json",
                                     "file missing; expected the clip's frames.csv", "folder missing"));
}

TEST(GtaValidator, ImageHeaderSizes) {
  const fs::path dir = testing::MakeTempDir("gta_headers");
  ASSERT_TRUE(cv::imwrite((dir / "a.png").string(), cv::Mat(7, 13, CV_8UC1, cv::Scalar(0))));
  ASSERT_TRUE(cv::imwrite((dir / "a.jpg").string(), cv::Mat(9, 17, CV_8UC3, cv::Scalar(0))));
  EXPECT_EQ(ReadImageHeaderSize(dir / "a.png")->width, 13);
  EXPECT_EQ(ReadImageHeaderSize(dir / "a.png")->height, 7);
  EXPECT_EQ(ReadImageHeaderSize(dir / "a.jpg")->width, 17);
  EXPECT_EQ(ReadImageHeaderSize(dir / "a.jpg")->height, 9);
  // A truncated JPEG (SOI + APP0 length running past the end) is refused, not read past.
  WriteTextFile(dir / "bad.jpg", std::string("\xFF\xD8\xFF\xE0\x40\x00JFIF", 10));
  std::string why;
  EXPECT_EQ(ReadImageHeaderSize(dir / "bad.jpg", &why), std::nullopt);
  EXPECT_EQ(why, "JPEG segment length beyond the file");
  WriteTextFile(dir / "text.jpg", "not an image");
  EXPECT_EQ(ReadImageHeaderSize(dir / "text.jpg", &why), std::nullopt);
  EXPECT_EQ(why, "neither a JPEG (FFD8) nor a PNG signature");
}

TEST(GtaValidator, RealFixtureJpegHeader) {
  VO_SKIP_WITHOUT_FIXTURES();
  // `file` reports the fixture as "baseline, precision 8, 1920x1057".
  const auto size = ReadImageHeaderSize(testing::FixturesDir() / "gta/2018-03-30--04-05-57--208.jpg");
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->width, 1920);
  EXPECT_EQ(size->height, 1057);
}

// ---------------------------------------------------------------- GTAVisionExport import

TEST(GtaVisionImport, ReplacesNonFiniteTokensOutsideStringsOnly) {
  std::vector<std::size_t> offsets;
  const std::string in = R"({"a":"Infinity NaN","b":[Infinity,-Infinity,NaN],"c":"x\"Infinity","NaNd":1})";
  EXPECT_EQ(ReplaceNonFiniteJsonTokens(in, "null", &offsets),
            R"({"a":"Infinity NaN","b":[null,null,null],"c":"x\"Infinity","NaNd":1})");
  EXPECT_EQ(offsets, (std::vector<std::size_t>{25, 34, 44}));
}

TEST(GtaVisionImport, RealRecord) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path path = testing::FixturesDir() / kFixtureRecord;
  // A strict parser refuses the record.
  const std::string raw = ReadText(path);
  EXPECT_FALSE(nlohmann::json::accept(raw));
  const GtaVisionRecord record = ReadGtaVisionRecord(path);
  EXPECT_EQ(record.imagepath, "2018-03-30--04-05-57--208");
  EXPECT_EQ(record.timeofday, "06:27:56");
  EXPECT_EQ(record.currentweather, "Clear");
  EXPECT_EQ(record.width, 1920);
  EXPECT_EQ(record.height, 1057);
  EXPECT_EQ(record.snapshot_id, 69708);
  EXPECT_EQ(record.camera_fov, 50.0);
  EXPECT_EQ(record.camera_pos, Eigen::Vector3d(2731.53833007812, 4693.8916015625, 44.477180480957));
  EXPECT_EQ(record.camera_rot, Eigen::Vector3d(0.0151873100548983, -0.587288916110992, -167.250442504883));
  // All 112 non-finite values are entity 2-D boxes of off-screen entities.
  ASSERT_EQ(record.non_finite_fields.size(), 112u);
  EXPECT_EQ(record.non_finite_fields.front(), "/entities/0/bbox/0/0");
  for (const std::string& field : record.non_finite_fields) {
    EXPECT_THAT(field, ::testing::MatchesRegex("/entities/[0-9]+/bbox/[01]/[01]"));
  }

  GtaClip clip = GtaClipFromGtaVision({record}, "gtav_69708", 10.0);
  EXPECT_EQ(clip.rotation_order, GtaRotationOrder::kZYX);
  EXPECT_EQ(clip.game_weather, "CLEAR");
  EXPECT_EQ(clip.game_clock_start, "06:27:56");
  EXPECT_EQ(clip.tags.weather, "clear");
  EXPECT_EQ(clip.tags.time_of_day, "dawn");
  EXPECT_EQ(clip.width, 1920);
  EXPECT_EQ(clip.height, 1057);
  ASSERT_EQ(clip.frames.size(), 1u);
  EXPECT_EQ(clip.frames[0].image, "images/000000.jpg");

  // Written, copied image, validated: passes, and the view-matrix cross-check stays quiet.
  const fs::path dir = testing::MakeTempDir("gta_import") / clip.clip_id;
  WriteGtaClip(dir, clip);
  fs::copy_file(testing::FixturesDir() / "gta/2018-03-30--04-05-57--208.jpg", dir / "images" / "000000.jpg");
  const ValidationReport report = ValidateGtaClip(dir);
  EXPECT_EQ(report.issues.size(), 0u) << report.ToText();
  const GtaClip back = ReadGtaClip(dir);
  const Rigid3d pose = GtaCameraToWorld(back.frames[0].position_m, back.frames[0].rotation_deg, back.rotation_order);
  const Rigid3d from_view = GtaCameraToWorldFromViewMatrix(*back.frames[0].view_matrix, "back");
  EXPECT_LT(MaxAbs(pose.rotation, from_view.rotation), 1e-12);
}

TEST(GtaVisionImport, BadRecordNamesTheField) {
  EXPECT_EQ(ExpectInputError([] { ParseGtaVisionRecord(R"({"width":1920,"height":1080,"camera_pos":[1,2]})", "r.json"); }),
            "r.json: field 'camera_pos': [1,2]; expected [x, y, z]");
  EXPECT_THAT(ExpectInputError([] { ParseGtaVisionRecord("{\"width\": 1920,", "r.json"); }),
              HasSubstr("r.json: invalid JSON"));
}

}  // namespace
}  // namespace vo
