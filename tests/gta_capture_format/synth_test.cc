// The built-in rendered sample (gta_capture_format/synth): what it writes is a
// valid GTA capture, its poses and tags read back as planned, its bytes are a
// function of the seed, and the conditions are rendered, not just labelled.

#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/conventions.h"
#include "gta_capture_format/synth/render.h"
#include "gta_capture_format/synth/sample.h"
#include "gta_capture_format/validator.h"
#include "loaders/gta.h"
#include "loaders/loader.h"
#include "metrics/segment_errors.h"
#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo::synth {
namespace {

namespace fs = std::filesystem;

// One clip of every condition, 12 frames at 160x96.
SynthOptions SmallOptions() {
  SynthOptions o;
  o.clips_per_condition = 1;
  o.frames = 12;
  o.width = 160;
  o.height = 96;
  o.seed = 3;
  o.jobs = 2;
  return o;
}

class SynthSample : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(vo::testing::MakeTempDir("synth_small"));
    WriteSynthDataset(*root_, SmallOptions());
  }
  static void TearDownTestSuite() { delete root_; }
  static fs::path ClipDir(const std::string& condition) { return GtaClipDir(*root_, "synth_" + condition + "_00"); }
  static cv::Mat Gray(const std::string& condition, int frame) {
    return cv::imread((ClipDir(condition) / GtaDefaultImagePath(frame)).string(), cv::IMREAD_GRAYSCALE);
  }
  static fs::path* root_;
};
fs::path* SynthSample::root_ = nullptr;

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

TEST_F(SynthSample, ValidatorAcceptsEveryRenderedClip) {
  const GtaDatasetManifest manifest = ReadGtaDatasetManifest(*root_);
  EXPECT_EQ(manifest.name, kSynthDatasetName);
  ASSERT_EQ(manifest.clip_ids.size(), DefaultSampleConditions().size());
  const ValidationReport report = ValidateGtaDataset(*root_);
  EXPECT_EQ(report.errors(), 0u) << report.ToText();
  EXPECT_EQ(report.warnings(), 0u) << report.ToText();
  for (const std::string& id : manifest.clip_ids) {
    const ValidationReport clip = ValidateGtaClip(GtaClipDir(*root_, id));
    EXPECT_TRUE(clip.ok()) << id << "\n" << clip.ToText();
  }
}

TEST_F(SynthSample, WrittenEulerAnglesGiveThePlannedPosesAndTags) {
  const std::vector<SynthClipPlan> plans = PlanSynthDataset(SmallOptions());
  ASSERT_EQ(plans.size(), DefaultSampleConditions().size());
  for (const SynthClipPlan& plan : plans) {
    const GtaClip clip = ReadGtaClip(GtaClipDir(*root_, plan.clip.clip_id));
    EXPECT_EQ(clip.capture_tool, "vo-bench synth");
    EXPECT_EQ(clip.rotation_order, GtaRotationOrder::kZXY);
    EXPECT_EQ(clip.game_weather, plan.condition->game_weather);
    EXPECT_EQ(clip.game_clock_start, plan.condition->clock);
    EXPECT_EQ(clip.tags.weather, plan.condition->tags.weather) << clip.clip_id;
    EXPECT_EQ(clip.tags.time_of_day, plan.condition->tags.time_of_day);
    EXPECT_EQ(clip.tags.road, plan.condition->tags.road);
    EXPECT_EQ(clip.tags.terrain, plan.condition->tags.terrain);
    EXPECT_EQ(clip.tags.lens, plan.condition->tags.lens);
    EXPECT_EQ(clip.tags.lighting, plan.condition->tags.lighting);
    // The tags agree with the game's own fields.
    EXPECT_EQ(LookupGtaWeather(clip.game_weather)->weather_tag, clip.tags.weather);
    EXPECT_EQ(GtaTimeOfDayFromHour(*ParseGtaGameClock(clip.game_clock_start) / 3600), clip.tags.time_of_day);
    ASSERT_EQ(clip.frames.size(), plan.T_world_cam.size());
    for (std::size_t i = 0; i < clip.frames.size(); ++i) {
      const GtaFrame& f = clip.frames[i];
      const Rigid3d read = GtaCameraToWorld(f.position_m, f.rotation_deg, clip.rotation_order);
      EXPECT_LT(MaxAbs(read.rotation - plan.T_world_cam[i].rotation), 1e-9) << clip.clip_id << " frame " << i;
      EXPECT_LT(MaxAbs(read.translation - plan.T_world_cam[i].translation), 1e-9) << clip.clip_id << " frame " << i;
      EXPECT_EQ(f.t_ns, static_cast<std::int64_t>(i) * 100'000'000LL);
      EXPECT_EQ(f.fov_v_deg, 50.0);
    }
  }
}

TEST_F(SynthSample, CameraRidesAboveTheRoadAtDrivingSpeed) {
  for (const SynthClipPlan& plan : PlanSynthDataset(SmallOptions())) {
    const Scene scene = MakeSynthScene(plan, SmallOptions());
    for (std::size_t i = 0; i < plan.T_world_cam.size(); ++i) {
      const Eigen::Vector3d& p = plan.T_world_cam[i].translation;
      EXPECT_NEAR(p.z() - scene.GroundHeight(p.x(), p.y()), 1.6, 0.15) << plan.clip.clip_id << " frame " << i;
      const double v = *plan.clip.frames[i].vehicle_speed_mps;
      EXPECT_GE(v, 3.0);
      EXPECT_LE(v, 15.0);
    }
  }
}

TEST_F(SynthSample, OffRoadClipsPitchAndRollCityClipsBarely) {
  for (const SynthClipPlan& plan : PlanSynthDataset(SmallOptions())) {
    double pitch_min = 1e9, pitch_max = -1e9, roll_min = 1e9, roll_max = -1e9;
    for (const GtaFrame& f : plan.clip.frames) {
      pitch_min = std::min(pitch_min, f.rotation_deg.x());
      pitch_max = std::max(pitch_max, f.rotation_deg.x());
      roll_min = std::min(roll_min, f.rotation_deg.y());
      roll_max = std::max(roll_max, f.rotation_deg.y());
    }
    if (plan.condition->tags.road == "off_road") {
      EXPECT_GT(pitch_max - pitch_min, 1.0) << plan.clip.clip_id;
      EXPECT_GT(roll_max - roll_min, 1.0) << plan.clip.clip_id;
    } else {
      EXPECT_LT(std::max(std::abs(pitch_min), std::abs(pitch_max)), 1.0) << plan.clip.clip_id;
      EXPECT_LT(std::max(std::abs(roll_min), std::abs(roll_max)), 2.0) << plan.clip.clip_id;
    }
  }
}

TEST(SynthDeterminism, SameSeedSameBytesWithOneOrTwoThreadsAndAloneOtherSeedOtherBytes) {
  SynthOptions o = SmallOptions();
  o.frames = 3;
  o.conditions = {"night", "rain", "lens_raindrops", "off_road"};
  const fs::path one = vo::testing::MakeTempDir("synth_one"), two = vo::testing::MakeTempDir("synth_two"),
                 other = vo::testing::MakeTempDir("synth_other");
  o.jobs = 1;
  WriteSynthDataset(one, o);
  o.jobs = 2;
  WriteSynthDataset(two, o);
  o.seed = 4;
  WriteSynthDataset(other, o);
  for (const std::string& c : o.conditions) {
    for (int i = 0; i < o.frames; ++i) {
      const fs::path image = fs::path("clips") / ("synth_" + c + "_00") / GtaDefaultImagePath(i);
      const std::string a = Bytes(one / image);
      ASSERT_FALSE(a.empty()) << image;
      EXPECT_EQ(a, Bytes(two / image)) << image;
      EXPECT_NE(a, Bytes(other / image)) << image;
    }
    const fs::path rows = fs::path("clips") / ("synth_" + c + "_00") / "frames.csv";
    EXPECT_EQ(Bytes(one / rows), Bytes(two / rows));
  }
  // A clip does not depend on the other conditions rendered with it:
  // `--conditions lens_raindrops` gives the lens_raindrops clip of the full set.
  o.seed = SmallOptions().seed;
  o.conditions = {"lens_raindrops"};
  const fs::path alone = vo::testing::MakeTempDir("synth_alone");
  WriteSynthDataset(alone, o);
  for (int i = 0; i < o.frames; ++i) {
    const fs::path image = fs::path("clips") / "synth_lens_raindrops_00" / GtaDefaultImagePath(i);
    EXPECT_EQ(Bytes(alone / image), Bytes(one / image)) << image;
  }
}

TEST(SynthMotionBlur, StillCameraKeepsTheImageMovingCameraSmearsIt) {
  SynthOptions o = SmallOptions();
  o.conditions = {"day"};
  const SynthClipPlan plan = PlanSynthDataset(o).front();
  const Scene scene = MakeSynthScene(plan, o);
  const GtaIntrinsics k = GtaIntrinsicsFromVerticalFov(o.fov_v_deg, o.width, o.height, "test");
  const Rigid3d& now = plan.T_world_cam[5];
  const RenderedFrame frame = RenderFrame(scene, *plan.condition, plan.sun_dir, now, k, o.width, o.height);
  cv::Mat diff;
  cv::absdiff(MotionBlur(frame, now, now, k), frame.linear_bgr, diff);
  double max_diff = 0;
  cv::minMaxLoc(diff.reshape(1), nullptr, &max_diff);
  EXPECT_LT(max_diff, 1e-5);
  // Half a frame of motion: the image changes, most near the bottom (the road close by).
  cv::absdiff(MotionBlur(frame, now, plan.T_world_cam[4], k), frame.linear_bgr, diff);
  const cv::Scalar top = cv::mean(diff(cv::Rect(0, 0, o.width, o.height / 4)));
  const cv::Scalar bottom = cv::mean(diff(cv::Rect(0, 3 * o.height / 4, o.width, o.height / 4)));
  EXPECT_GT(bottom[1], 0.002);
  EXPECT_GT(bottom[1], top[1]);
}

// The sample `vo-bench run --dataset gta` renders: 25 s clips at 10 Hz, as
// the ZeroVO paper's GTA clips, long enough that the protocol's 100 m
// segments exist on every clip of every condition, so t_err and r_err are
// defined everywhere (planning only: no pixel is rendered).
TEST(SynthDefaultSample, EveryClipIsLongEnoughForTheSegmentMetrics) {
  const SynthOptions o;
  EXPECT_EQ(o.frames, 250);
  EXPECT_EQ(o.rate_hz, 10.0);
  const std::vector<SynthClipPlan> plans = PlanSynthDataset(o);
  ASSERT_EQ(plans.size(), DefaultSampleConditions().size() * static_cast<std::size_t>(o.clips_per_condition));
  for (const SynthClipPlan& plan : plans) {
    Trajectory gt;
    gt.poses = plan.T_world_cam;
    ASSERT_EQ(gt.poses.size(), 250u) << plan.clip.clip_id;
    const double length = PathDistances(gt).back();
    std::size_t of_100m = 0;
    for (const SegmentError& e : ComputeSegmentErrors(gt, gt)) of_100m += e.length_m == 100 ? 1 : 0;
    std::cout << plan.clip.clip_id << ": " << length << " m, " << of_100m << " segments of 100 m\n";
    // 5 m/s at least (the slowest off-road pace) over 24.9 s: > 120 m.
    EXPECT_GT(length, 120.0) << plan.clip.clip_id;
    EXPECT_GE(of_100m, 2u) << plan.clip.clip_id;
  }
}

TEST(SynthOptionsCheck, RejectsBadValuesNamingTheOption) {
  SynthOptions o = SmallOptions();
  o.conditions = {"day", "hail"};
  try {
    CheckSynthOptions(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--conditions hail: unknown condition"), std::string::npos) << e.what();
  }
  o = SmallOptions();
  o.width = 8;
  EXPECT_THROW(CheckSynthOptions(o), InputError);
  o = SmallOptions();
  o.frames = 1;
  EXPECT_THROW(CheckSynthOptions(o), InputError);
}

TEST_F(SynthSample, NightIsMuchDarkerThanDay) {
  double day = 0, night = 0;
  for (int i = 0; i < 12; i += 3) {
    day += cv::mean(Gray("day", i))[0];
    night += cv::mean(Gray("night", i))[0];
  }
  EXPECT_LT(night, 0.45 * day) << "day " << day / 4 << " night " << night / 4;
}

// Contrast (standard deviation of the grey levels) of the upper half of the
// frame, where the street recedes into the distance.
double UpperContrast(const cv::Mat& gray) {
  cv::Scalar mean, stddev;
  cv::meanStdDev(gray(cv::Rect(0, 0, gray.cols, gray.rows / 2)), mean, stddev);
  return stddev[0];
}

TEST_F(SynthSample, FogLowersContrastDownTheRoad) {
  for (int i = 0; i < 12; i += 4) {
    EXPECT_LT(UpperContrast(Gray("fog", i)), 0.5 * UpperContrast(Gray("day", i))) << "frame " << i;
  }
}

TEST_F(SynthSample, WetRoadIsDarkerSnowyRoadIsWhite) {
  const cv::Rect road(40, 80, 80, 16);  // bottom centre: the lane ahead
  const double day = cv::mean(Gray("day", 0)(road))[0];
  EXPECT_GT(cv::mean(Gray("snow", 0)(road))[0], day + 60);
  // Rain: the wet road is darker than the dry one, streaks and sky reflections included.
  EXPECT_LT(cv::mean(Gray("rain", 0)(road))[0], day);
}

// Pixels where a lens clip differs strongly from the clean clip of the same route.
cv::Mat LensMask(const cv::Mat& lens, const cv::Mat& clean) {
  cv::Mat diff, mask;
  cv::absdiff(lens, clean, diff);
  cv::GaussianBlur(diff, diff, cv::Size(3, 3), 0);
  cv::threshold(diff, mask, 30, 255, cv::THRESH_BINARY);
  return mask;
}

TEST(SynthLens, LensCorruptionChangesTheSameRegionInEveryFrame) {
  // Clip 0 of every on-road condition drives the same route, so day is the clean reference.
  SynthOptions o = SmallOptions();
  o.width = 320;
  o.height = 192;
  o.conditions = {"day", "lens_raindrops", "lens_dirt"};
  const fs::path root = vo::testing::MakeTempDir("synth_lens");
  WriteSynthDataset(root, o);
  auto gray = [&](const std::string& c, int frame) {
    return cv::imread((GtaClipDir(root, "synth_" + c + "_00") / GtaDefaultImagePath(frame)).string(), cv::IMREAD_GRAYSCALE);
  };
  // The lens layer is fixed per clip; every frame differs strongly from the
  // clean one over at least 2% of the image, and (almost) only inside the
  // layer's fixed region.
  const std::vector<SynthClipPlan> plans = PlanSynthDataset(o);
  for (const SynthClipPlan& plan : plans) {
    const std::string c = plan.condition->name;
    if (c == "day") continue;
    const LensLayer lens = MakeSynthLens(plan, o);
    cv::Mat region = (c == "lens_raindrops" ? lens.drop_alpha : lens.dirt_alpha) > 0.02f;
    cv::dilate(region, region, cv::Mat(), cv::Point(-1, -1), 2);
    const double region_area = cv::countNonZero(region) / static_cast<double>(region.total());
    EXPECT_GT(region_area, 0.03) << c;
    EXPECT_LT(region_area, 0.6) << c;
    for (int i = 0; i < o.frames; ++i) {
      const cv::Mat changed = LensMask(gray(c, i), gray("day", i));
      cv::Mat inside;
      cv::bitwise_and(changed, region, inside);
      const double area = cv::countNonZero(changed) / static_cast<double>(changed.total());
      EXPECT_GT(area, 0.02) << c << " frame " << i;
      EXPECT_GT(cv::countNonZero(inside), 0.95 * cv::countNonZero(changed)) << c << " frame " << i;
    }
  }
  // The reference is fair: the lens clips drive exactly the day clip's poses.
  const GtaClip day = ReadGtaClip(GtaClipDir(root, "synth_day_00"));
  for (const std::string c : {"lens_raindrops", "lens_dirt"}) {
    const GtaClip lens = ReadGtaClip(GtaClipDir(root, "synth_" + c + "_00"));
    ASSERT_EQ(lens.frames.size(), day.frames.size());
    for (std::size_t i = 0; i < day.frames.size(); ++i) {
      EXPECT_EQ(lens.frames[i].position_m, day.frames[i].position_m) << c << " frame " << i;
      EXPECT_EQ(lens.frames[i].rotation_deg, day.frames[i].rotation_deg) << c << " frame " << i;
    }
  }
}

TEST_F(SynthSample, GtaLoaderReadsTheSampleWithItsConditionTags) {
  const auto loader = OpenDataset(*root_, "auto", {});
  EXPECT_EQ(loader->name(), "gta");
  const std::vector<SequenceInfo> infos = loader->ListSequences();
  ASSERT_EQ(infos.size(), DefaultSampleConditions().size());
  const std::map<std::string, std::vector<std::pair<std::string, std::string>>> expected = {
      {"synth_night_00", {{"time_of_day", "night"}, {"weather", "clear"}}},
      {"synth_rain_00", {{"weather", "rain"}, {"road", "on_road"}}},
      {"synth_fog_00", {{"weather", "fog"}}},
      {"synth_snow_00", {{"weather", "snow"}}},
      {"synth_low_sun_00", {{"lighting", "low_sun"}, {"time_of_day", "day"}}},
      {"synth_lens_raindrops_00", {{"lens", "raindrops"}}},
      {"synth_lens_dirt_00", {{"lens", "dirt"}}},
      {"synth_off_road_00", {{"road", "off_road"}, {"terrain", "dirt_track"}}},
  };
  for (const auto& [id, tags] : expected) {
    SequenceSelection selection;
    selection.tags = tags;
    const std::vector<SequenceInfo> selected = SelectSequences(infos, selection);
    ASSERT_EQ(selected.size(), 1u) << id;
    EXPECT_EQ(selected[0].id, id);
  }
  const std::vector<SynthClipPlan> plans = PlanSynthDataset(SmallOptions());
  const Sequence seq = loader->LoadSequence("synth_off_road_00");
  EXPECT_EQ(seq.Tag("lens"), "clean");
  EXPECT_EQ(seq.metadata["capture_tool"], "vo-bench synth");
  const GtaIntrinsics k = GtaIntrinsicsFromVerticalFov(50.0, 160, 96, "test");
  EXPECT_EQ(seq.camera.fy, k.fy);
  EXPECT_EQ(seq.camera.cx, 80.0);
  const SynthClipPlan& plan = plans.back();
  ASSERT_EQ(plan.clip.clip_id, "synth_off_road_00");
  ASSERT_EQ(seq.frames.size(), plan.T_world_cam.size());
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    EXPECT_LT(MaxAbs(seq.frames[i].T_world_cam->rotation - plan.T_world_cam[i].rotation), 1e-9);
    EXPECT_LT(MaxAbs(seq.frames[i].T_world_cam->translation - plan.T_world_cam[i].translation), 1e-9);
  }
}

}  // namespace
}  // namespace vo::synth
