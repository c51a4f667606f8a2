#include "loaders/sequence_validation.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "gta_capture_format/conventions.h"
#include "loaders/condition_phrases.h"
#include "loaders/condition_vocabulary.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

// 20 frames at 10 Hz, straight ahead (camera z) at 10 m/s, a 640x480 camera
// with fx = 500 (fov 65.2 deg): clean by every check.
Sequence CleanDrive(std::size_t n = 20) {
  Sequence s;
  s.dataset = "test";
  s.id = "drive";
  s.has_gt = true;
  s.camera = {640, 480, 500, 500, 320, 240, CameraProvenance::kCalibrated};
  s.tags = {{"time_of_day", "day", TagSource::kDatasetField, ""}, {"location", "anywhere", TagSource::kDatasetField, ""}};
  for (std::size_t i = 0; i < n; ++i) {
    Frame f;
    f.index = static_cast<std::int64_t>(i);
    f.t_ns = static_cast<std::int64_t>(i) * 100'000'000;
    f.T_world_cam = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, static_cast<double>(i)));
    s.frames.push_back(f);
  }
  return s;
}

SequenceValidationOptions NoImages() {
  SequenceValidationOptions o;
  o.check_images = false;
  return o;
}

// The issues with this severity, as "frame: message" lines, for readable failures.
std::vector<ValidationIssue> Of(const ValidationReport& r, IssueSeverity severity) {
  std::vector<ValidationIssue> out;
  for (const ValidationIssue& i : r.issues) {
    if (i.severity == severity) out.push_back(i);
  }
  return out;
}

TEST(SequenceValidation, CleanDriveHasNoIssue) {
  const ValidationReport r = ValidateSequence(CleanDrive(), NoImages());
  EXPECT_TRUE(r.issues.empty()) << r.ToText();
}

TEST(SequenceValidation, RepeatedAndBackwardsTimestampsAreErrorsNamingBothFrames) {
  Sequence s = CleanDrive();
  s.frames[5].t_ns = s.frames[4].t_ns;
  s.frames[9].t_ns = s.frames[8].t_ns - 1;
  const ValidationReport r = ValidateSequence(s, NoImages());
  const std::vector<ValidationIssue> errors = Of(r, IssueSeverity::kError);
  ASSERT_EQ(errors.size(), 2u) << r.ToText();
  EXPECT_EQ(errors[0].frame, 5);
  EXPECT_THAT(errors[0].message, HasSubstr("duplicate timestamp: frames 4 and 5 both at t_ns 400000000"));
  EXPECT_EQ(errors[1].frame, 9);
  EXPECT_THAT(errors[1].message, HasSubstr("timestamp goes backwards: frames 8 and 9 at t_ns 800000000 then 799999999"));
}

TEST(SequenceValidation, NoFramesIsAnErrorUnlessTheLoaderSaysTheCameraIsMissing) {
  Sequence s = CleanDrive(0);
  ValidationReport r = ValidateSequence(s, NoImages());
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kError);
  EXPECT_EQ(r.issues[0].message, "sequence drive has no frames: the test loader found no frame for it");
  s.metadata["missing_camera"] = "sensors/cameras/stereo_front_left";
  r = ValidateSequence(s, NoImages());
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kWarning);
  EXPECT_EQ(r.issues[0].message, "sequence drive has no frames: missing camera (sensors/cameras/stereo_front_left)");
}

TEST(SequenceValidation, GapAndImplausibleRateAreWarnings) {
  Sequence s = CleanDrive();
  // 0.6 s before frame 10 (6x the 0.1 s median); positions keep 10 m/s.
  for (std::size_t i = 10; i < s.frames.size(); ++i) {
    s.frames[i].t_ns += 500'000'000;
    s.frames[i].T_world_cam->translation.z() += 5.0;
  }
  ValidationReport r = ValidateSequence(s, NoImages());
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kWarning);
  EXPECT_EQ(r.issues[0].frame, 10);
  EXPECT_THAT(r.issues[0].message, HasSubstr("gap of 0.600 s before frame 10 (6.0x the median period 0.1000 s)"));

  Sequence fast = CleanDrive();
  fast.has_gt = false;
  for (Frame& f : fast.frames) f.t_ns /= 20;  // 200 Hz
  r = ValidateSequence(fast, NoImages());
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kWarning);
  EXPECT_THAT(r.issues[0].message, HasSubstr("median frame rate 200.000 Hz; expected 1..100 Hz"));
}

TEST(SequenceValidation, TeleportGivesSpeedAndAccelerationWarningsAtItsFrames) {
  Sequence s = CleanDrive();
  s.frames[12].T_world_cam->translation.x() += 20.0;  // out and back: 0.1 s steps of ~201 m/s
  const ValidationReport r = ValidateSequence(s, NoImages());
  EXPECT_TRUE(Of(r, IssueSeverity::kError).empty()) << r.ToText();
  std::vector<std::string> speed, accel;
  for (const ValidationIssue& i : r.issues) {
    if (i.message.rfind("implausible speed", 0) == 0) speed.push_back(std::to_string(i.frame) + " " + i.message);
    if (i.message.rfind("implausible acceleration", 0) == 0) accel.push_back(std::to_string(i.frame));
  }
  // |(20, 0, 1)| / 0.1 s = 200.25 m/s into frame 12 and out of it.
  ASSERT_EQ(speed.size(), 2u) << r.ToText();
  EXPECT_THAT(speed[0], HasSubstr("12 implausible speed 200.2 m/s at frame 12 (from frame 11)"));
  EXPECT_THAT(speed[1], HasSubstr("13 implausible speed 200.2 m/s at frame 13 (from frame 12)"));
  // Velocity jumps at 12 (10 -> 200 m/s), 13 (reverses) and 14 (back to 10 m/s).
  EXPECT_THAT(accel, ::testing::ElementsAre("12", "13", "14"));
}

TEST(SequenceValidation, AccelerationAloneAndYawRateAreFlaggedWithTheirValues) {
  Sequence s = CleanDrive();
  // From frame 6 on, 13 m/s instead of 10: a 30 m/s^2 step at frame 6, no speed issue.
  for (std::size_t i = 6; i < s.frames.size(); ++i) {
    s.frames[i].T_world_cam->translation.z() = 5.0 + 1.3 * static_cast<double>(i - 5);
  }
  // Frame 15 heads 15 deg to the side (about camera y): 150 deg/s in and out.
  s.frames[15].T_world_cam->rotation = Eigen::AngleAxisd(15.0 * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const ValidationReport r = ValidateSequence(s, NoImages());
  ASSERT_EQ(r.issues.size(), 3u) << r.ToText();
  // Step at frame 6: v5 = 10, v6 = 13 m/s over (t6 - t4) / 2 = 0.1 s -> 30 m/s^2; the
  // step into frame 7 is 13 m/s again (no issue).
  EXPECT_EQ(r.issues[0].frame, 6);
  EXPECT_THAT(r.issues[0].message, HasSubstr("implausible acceleration 30.0 m/s^2 at frame 6"));
  EXPECT_EQ(r.issues[1].frame, 15);
  EXPECT_THAT(r.issues[1].message, HasSubstr("implausible yaw rate 150.0 deg/s at frame 15 (from frame 14)"));
  EXPECT_EQ(r.issues[2].frame, 16);
  EXPECT_THAT(r.issues[2].message, HasSubstr("implausible yaw rate 150.0 deg/s at frame 16"));
}

TEST(SequenceValidation, NonFiniteAndNonRotationPosesAreErrors) {
  Sequence s = CleanDrive();
  s.frames[3].T_world_cam->translation.y() = std::numeric_limits<double>::quiet_NaN();
  s.frames[8].T_world_cam->rotation *= 1.1;
  s.frames[11].T_world_cam->rotation(0, 0) = -1.0;  // a reflection: det -1
  const ValidationReport r = ValidateSequence(s, NoImages());
  const std::vector<ValidationIssue> errors = Of(r, IssueSeverity::kError);
  ASSERT_EQ(errors.size(), 3u) << r.ToText();
  EXPECT_EQ(errors[0].frame, 3);
  EXPECT_THAT(errors[0].message, HasSubstr("pose is not finite"));
  EXPECT_EQ(errors[1].frame, 8);
  EXPECT_THAT(errors[1].message, HasSubstr("rotation is not a rotation (orthonormality error 0.210000"));
  EXPECT_EQ(errors[2].frame, 11);
  EXPECT_THAT(errors[2].message, HasSubstr("det -1.000000"));
  // The invalid poses break the finite differences instead of making speed warnings.
  EXPECT_TRUE(Of(r, IssueSeverity::kWarning).empty()) << r.ToText();
}

TEST(SequenceValidation, IntrinsicsChecks) {
  auto issues = [](Camera c) {
    ValidationReport r;
    ValidateCamera(c, "calib.txt", -1, r);
    return r;
  };
  const Camera good{640, 480, 500, 500, 320, 240, CameraProvenance::kCalibrated};
  EXPECT_TRUE(issues(good).issues.empty());
  // No intrinsics at all (a YouTube clip): nothing to check.
  EXPECT_TRUE(issues(Camera{1280, 720, 0, 0, 0, 0, CameraProvenance::kUnknown}).issues.empty());

  Camera c = good;
  c.fx = -500;
  ValidationReport r = issues(c);
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kError);
  EXPECT_EQ(r.issues[0].file, "calib.txt");
  EXPECT_EQ(r.issues[0].message, "camera: fx = -500.000; expected fx > 0");

  c = good;
  c.cx = 700;
  r = issues(c);
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kError);
  EXPECT_THAT(r.issues[0].message, HasSubstr("principal point (700.00, 240.00) outside the 640x480 image"));

  c = good;
  c.fy = 200;  // fx/fy 2.5
  r = issues(c);
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kWarning);
  EXPECT_THAT(r.issues[0].message, HasSubstr("fx/fy = 2.500; expected 0.5..2.0"));

  // fov = 2 atan(640 / 40) = 172.8 deg and 2 atan(640 / 10000) = 7.3 deg.
  c = good;
  c.fx = c.fy = 20;
  r = issues(c);
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_THAT(r.issues[0].message, HasSubstr("horizontal field of view 172.8 deg"));
  c.fx = c.fy = 5000;
  r = issues(c);
  ASSERT_EQ(r.issues.size(), 1u) << r.ToText();
  EXPECT_THAT(r.issues[0].message, HasSubstr("horizontal field of view 7.3 deg"));
}

TEST(SequenceValidation, TagsOutsideTheVocabularyAreWarnings) {
  Sequence s = CleanDrive();
  s.tags.push_back({"weather", "sunny", TagSource::kUserLabelFile, ""});
  s.tags.push_back({"mood", "happy", TagSource::kUserLabelFile, ""});
  const ValidationReport r = ValidateSequence(s, NoImages());
  ASSERT_EQ(r.issues.size(), 2u) << r.ToText();
  EXPECT_EQ(r.issues[0].severity, IssueSeverity::kWarning);
  EXPECT_THAT(r.issues[0].message,
              HasSubstr("tag weather=sunny: unknown value; expected one of clear, cloudy, rain, snow, fog, wet"));
  EXPECT_THAT(r.issues[1].message, HasSubstr("tag mood=happy: unknown key 'mood'"));
}

TEST(ConditionVocabulary, EveryTagTheLoadersEmitIsKnown) {
  // KITTI / KITTI raw fixed tags.
  EXPECT_EQ(CheckConditionTag("time_of_day", "day"), TagCheck::kKnown);
  EXPECT_EQ(CheckConditionTag("weather", "clear"), TagCheck::kKnown);
  EXPECT_EQ(CheckConditionTag("location", "karlsruhe"), TagCheck::kKnown);
  // nuScenes description rules, both outcomes.
  for (const char* description : {"Night, rain, parked cars", "after rain, peds", "Wait at intersection"}) {
    for (const ConditionTag& t : TagsFromDescription(description)) {
      EXPECT_EQ(CheckConditionTag(t.key, t.value), TagCheck::kKnown) << t.key << "=" << t.value;
    }
  }
  // GTA: weather from every native name, time of day from every hour, the clip tag values.
  for (const char* name : {"EXTRASUNNY", "CLEAR", "NEUTRAL", "CLOUDS", "OVERCAST", "RAIN", "THUNDER", "CLEARING",
                           "SMOG", "FOGGY", "HALLOWEEN", "SNOW", "SNOWLIGHT", "BLIZZARD", "XMAS"}) {
    const std::optional<GtaWeather> w = LookupGtaWeather(name);
    ASSERT_TRUE(w.has_value()) << name;
    EXPECT_EQ(CheckConditionTag("weather", w->weather_tag), TagCheck::kKnown) << name;
  }
  for (int hour = 0; hour < 24; ++hour) {
    EXPECT_EQ(CheckConditionTag("time_of_day", GtaTimeOfDayFromHour(hour)), TagCheck::kKnown) << hour;
  }
  for (const char* terrain : {"urban", "suburban", "highway", "rural", "desert", "mountain", "forest", "beach",
                              "dirt_track", "tunnel", "snowfield"}) {
    EXPECT_EQ(CheckConditionTag("terrain", terrain), TagCheck::kKnown) << terrain;
  }
  for (const char* lens : {"clean", "raindrops", "dirt"}) EXPECT_EQ(CheckConditionTag("lens", lens), TagCheck::kKnown);
  for (const char* l : {"normal", "strong_light", "low_sun"}) EXPECT_EQ(CheckConditionTag("lighting", l), TagCheck::kKnown);
  for (const char* road : {"on_road", "off_road"}) EXPECT_EQ(CheckConditionTag("road", road), TagCheck::kKnown);
  // OpenDV free-text keys.
  EXPECT_EQ(CheckConditionTag("area", "Japan"), TagCheck::kKnown);
  EXPECT_EQ(CheckConditionTag("state", "Tokyo"), TagCheck::kKnown);
  EXPECT_EQ(CheckConditionTag("state", ""), TagCheck::kUnknownValue);
  EXPECT_EQ(CheckConditionTag("mood", "happy"), TagCheck::kUnknownKey);
}

TEST(SequenceValidation, ImagesMissingUndecodableAndOfTheWrongSize) {
  const fs::path dir = testing::MakeTempDir("sequence_validation_images");
  ASSERT_TRUE(cv::imwrite((dir / "good.png").string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(7))));
  ASSERT_TRUE(cv::imwrite((dir / "small.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(7))));
  std::ofstream(dir / "garbage.png") << "not an image at all";
  Sequence s = CleanDrive(5);
  s.frames[0].image_path = (dir / "good.png").string();
  s.frames[1].image_path = (dir / "small.png").string();
  s.frames[2].image_path = (dir / "missing.png").string();
  s.frames[3].image_path = (dir / "garbage.png").string();
  s.frames[4].image_path = (dir / "good.png").string();
  const ValidationReport r = ValidateSequence(s);
  const std::vector<ValidationIssue> errors = Of(r, IssueSeverity::kError);
  ASSERT_EQ(errors.size(), 3u) << r.ToText();
  EXPECT_EQ(errors[0].frame, 1);
  EXPECT_EQ(errors[0].file, (dir / "small.png").string());
  EXPECT_EQ(errors[0].message, "frame 1: image is 320x240; expected the camera's 640x480");
  EXPECT_EQ(errors[1].frame, 2);
  EXPECT_EQ(errors[1].file, (dir / "missing.png").string());
  EXPECT_EQ(errors[1].message, "frame 2: image file missing");
  EXPECT_EQ(errors[2].frame, 3);
  EXPECT_THAT(errors[2].message, HasSubstr("frame 3: " + (dir / "garbage.png").string() + ": cannot decode; expected an image file OpenCV reads"));
  const std::vector<ValidationIssue> warnings = Of(r, IssueSeverity::kWarning);
  ASSERT_EQ(warnings.size(), 1u) << r.ToText();
  EXPECT_EQ(warnings[0].frame, 4);
  EXPECT_EQ(warnings[0].message, "frame 4 repeats the image of an earlier frame");
}

TEST(SequenceValidation, ManyIssuesOfOneKindAreSummarised) {
  Sequence s = CleanDrive(30);
  for (Frame& f : s.frames) f.image_path = "/nonexistent/vo_bench/" + std::to_string(f.index) + ".png";
  const ValidationReport r = ValidateSequence(s);
  ASSERT_EQ(r.issues.size(), kMaxIssuesPerCheck + 1) << r.ToText();
  EXPECT_EQ(r.errors(), kMaxIssuesPerCheck + 1);
  EXPECT_EQ(r.issues.back().message, "... and 20 more frames with missing images");
}

}  // namespace
}  // namespace vo
