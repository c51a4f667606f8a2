// The tags on the rendered built-in sample (`vo-bench synth`): every
// condition's frames get their condition's tag in at least 90 % of frames,
// and day frames get no night, fog or lens tag in more than 5 %. The clips
// are rendered here with explicit options (small, 32 frames: the lens window
// and a little), so the test does not depend on the sample's defaults.

#include <Eigen/Core>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "gta_capture_format/conventions.h"
#include "gta_capture_format/synth/sample.h"
#include "loaders/conditions/sequence_tagger.h"
#include "loaders/loader.h"
#include "tests/support/fixtures.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

synth::SynthOptions SampleOptions() {
  synth::SynthOptions o;
  o.clips_per_condition = 1;
  o.frames = kLensWindow + 2;
  o.width = 320;
  o.height = 192;
  o.seed = 1;
  o.jobs = 2;
  o.fov_v_deg = 50;
  o.rate_hz = 10;
  o.conditions = synth::DefaultSampleConditions();
  return o;
}

struct Rendered {
  std::map<std::string, SequenceConditions> by_condition;
  std::map<std::string, std::vector<bool>> sun_in_view;  // per frame of each condition's clip
};

// Where the sun projects: the renderer's own pinhole (OpenCV axes).
std::vector<bool> SunInView(const synth::SynthClipPlan& plan, const synth::SynthOptions& o) {
  const GtaIntrinsics K = GtaIntrinsicsFromVerticalFov(o.fov_v_deg, o.width, o.height, "test");
  std::vector<bool> in_view;
  for (const Rigid3d& pose : plan.T_world_cam) {
    const Eigen::Vector3d d = pose.rotation.transpose() * plan.sun_dir;
    const double x = K.fx * d.x() / d.z() + K.cx, y = K.fy * d.y() / d.z() + K.cy;
    in_view.push_back(d.z() > 0 && x >= 0 && x < o.width && y >= 0 && y < o.height);
  }
  return in_view;
}

Rendered Sample() {
  const Rendered rendered = [] {
    const synth::SynthOptions o = SampleOptions();
    const fs::path dir = testing::MakeTempDir("conditions_synth");
    synth::WriteSynthDataset(dir, o);
    Rendered r;
    for (const synth::SynthClipPlan& plan : synth::PlanSynthDataset(o)) {
      r.sun_in_view[plan.condition->name] = SunInView(plan, o);
    }
    const std::unique_ptr<DatasetLoader> loader = OpenDataset(dir, "gta", {});
    for (const SequenceInfo& info : loader->ListSequences()) {
      const Sequence sequence = loader->LoadSequence(info.id);
      const std::string condition = info.id.substr(std::string("synth_").size(), info.id.size() - 9);
      r.by_condition[condition] = TagSequence(sequence);
    }
    fs::remove_all(dir);
    return r;
  }();
  return rendered;
}

// Share of the frames (of those `use` selects) whose `key` is `value`.
double Share(const SequenceConditions& c, std::string_view key, std::string_view value,
             const std::vector<bool>* use = nullptr) {
  std::size_t n = 0, hits = 0;
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    if (use != nullptr && !(*use)[i]) continue;
    ++n;
    for (const TagDecision& t : c.frames[i].Decide().tags) hits += t.key == key && t.value == value ? 1 : 0;
  }
  return n == 0 ? 0.0 : static_cast<double>(hits) / static_cast<double>(n);
}

void Print(const std::string& condition, const SequenceConditions& c) {
  std::cout << condition << ":";
  for (const TagShare& s : c.Shares()) {
    std::cout << " " << s.key << "{";
    for (const auto& [value, count] : s.counts) {
      if (count > 0) std::cout << value << ":" << count << " ";
    }
    std::cout << "}";
  }
  std::cout << "\n";
}

// One test: rendering the clips is most of its cost (~8 CPU-s), and every
// CTest case is its own process.
TEST(TaggedSynthSample, EachConditionGetsItsTagAndDayFramesNoOther) {
  const Rendered r = Sample();
  ASSERT_EQ(r.by_condition.size(), synth::DefaultSampleConditions().size());
  for (const auto& [condition, c] : r.by_condition) {
    Print(condition, c);
    EXPECT_EQ(c.frames.size(), static_cast<std::size_t>(kLensWindow + 2)) << condition;
    EXPECT_EQ(c.failed_frames(), 0u) << condition;
  }

  EXPECT_GE(Share(r.by_condition.at("night"), kTimeOfDayKey, kNight), 0.9);
  EXPECT_GE(Share(r.by_condition.at("fog"), kVisibilityKey, kFog), 0.9);
  EXPECT_GE(Share(r.by_condition.at("lens_raindrops"), kLensKey, kRaindrops), 0.9);
  EXPECT_GE(Share(r.by_condition.at("lens_dirt"), kLensKey, kDirt), 0.9);
  // Glare while the sun is in view (after a turn it is not).
  const std::vector<bool>& sun = r.sun_in_view.at("low_sun");
  ASSERT_GE(std::count(sun.begin(), sun.end(), true), static_cast<long>(sun.size() / 2));
  const double glare = Share(r.by_condition.at("low_sun"), kGlareKey, kYes, &sun);
  std::cout << "low_sun: glare in " << glare << " of the " << std::count(sun.begin(), sun.end(), true) << " of "
            << sun.size() << " frames with the sun in view\n";
  EXPECT_GE(glare, 0.9);
  // Rain, snow and off-road have no image-derived tag of their own; they are
  // daytime clips.
  for (const char* condition : {"rain", "snow", "off_road", "low_sun", "lens_raindrops", "lens_dirt", "fog"}) {
    EXPECT_GE(Share(r.by_condition.at(condition), kTimeOfDayKey, kDay), 0.9) << condition;
  }

  const SequenceConditions& day = r.by_condition.at("day");
  EXPECT_GE(Share(day, kTimeOfDayKey, kDay), 0.9);
  EXPECT_LE(Share(day, kTimeOfDayKey, kNight), 0.05);
  EXPECT_LE(Share(day, kVisibilityKey, kFog), 0.05);
  EXPECT_LE(Share(day, kLensKey, kRaindrops) + Share(day, kLensKey, kDirt), 0.05);
  EXPECT_GE(Share(day, kLensKey, kClean), 0.9);  // the lens was decided, not left out
  EXPECT_LE(Share(day, kGlareKey, kYes), 0.05);
}

}  // namespace
}  // namespace vo::conditions
