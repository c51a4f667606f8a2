// How inferred tags meet the dataset's: summaries become tags after the
// dataset's own (both kept, the dataset's first), and the comparison rules
// warn where labels and frames disagree, or where a label's value is outside
// the vocabulary. The frames here carry measures that decide known tags.

#include <gtest/gtest.h>

#include "loaders/conditions/inferred_tags.h"
#include "util/input_error.h"

namespace vo::conditions {
namespace {

FrameMeasures DayMeasures() {
  FrameMeasures m;
  m.upper_luminance_stops = 0.5;
  m.black_fraction = 0.01;
  m.contrast = 0.2;
  m.dark_channel = 0.003;
  m.edge_blur_px = 0.5;
  return m;
}

FrameMeasures NightMeasures() {
  FrameMeasures m = DayMeasures();
  m.upper_luminance_stops = -5;
  m.black_fraction = 0.4;
  return m;
}

FrameMeasures FogMeasures() {
  FrameMeasures m = DayMeasures();
  m.contrast = 0.02;
  m.dark_channel = 0.2;
  return m;
}

SequenceConditions Frames(const std::vector<FrameMeasures>& measures, std::optional<LensMeasures> lens = {}) {
  SequenceConditions c;
  c.sequence = "s1";
  for (std::size_t i = 0; i < measures.size(); ++i) {
    FrameConditions f;
    f.frame = static_cast<std::int64_t>(i);
    f.image = "/data/" + std::to_string(i) + ".jpg";
    f.measures = measures[i];
    f.lens = lens;
    c.frames.push_back(f);
  }
  return c;
}

ConditionTag Label(const std::string& key, const std::string& value) {
  return {key, value, TagSource::kCaptureMetadata, "clip.json tags." + key};
}

std::vector<LabelCheck> Checks(const ConditionTag& label, const SequenceConditions& c) {
  return CompareWithLabels({label}, c);
}

TEST(InferredTags, MajorityBecomesTheSequenceTagWithItsShares) {
  const SequenceConditions c = Frames({NightMeasures(), NightMeasures(), NightMeasures(), DayMeasures()});
  const std::vector<ConditionTag> tags = c.SequenceTags();
  ASSERT_FALSE(tags.empty());
  EXPECT_EQ(tags[0].key, "time_of_day");
  EXPECT_EQ(tags[0].value, "night");
  EXPECT_EQ(tags[0].source, TagSource::kInferred);
  EXPECT_NE(tags[0].evidence.find("night 0.75"), std::string::npos) << tags[0].evidence;
  EXPECT_NE(tags[0].evidence.find("day 0.25"), std::string::npos) << tags[0].evidence;
}

TEST(InferredTags, BothAreKeptAndTheDatasetLabelComesFirst) {
  Sequence s;
  s.id = "s1";
  s.tags = {Label("time_of_day", "day")};
  AddInferredTags(s, Frames({NightMeasures(), NightMeasures()}));
  EXPECT_EQ(s.Tag("time_of_day"), std::optional<std::string>("day"));
  const auto inferred = std::find_if(s.tags.begin(), s.tags.end(), [](const ConditionTag& t) {
    return t.key == "time_of_day" && t.source == TagSource::kInferred;
  });
  ASSERT_NE(inferred, s.tags.end());
  EXPECT_EQ(inferred->value, "night");
  EXPECT_EQ(s.Tag("visibility"), std::optional<std::string>("clear"));  // no label: the inferred tag
  EXPECT_EQ(s.metadata["inferred_conditions"]["shares"]["time_of_day"]["value"], "night");
}

TEST(InferredTags, DayLabelOnNightFramesWarns) {
  const SequenceConditions night = Frames({NightMeasures(), NightMeasures(), DayMeasures()});
  const std::vector<LabelCheck> checks = Checks(Label("time_of_day", "day"), night);
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_FALSE(checks[0].clash);
  EXPECT_NE(checks[0].message.find("time_of_day=day (capture_metadata"), std::string::npos) << checks[0].message;
  EXPECT_NE(checks[0].message.find("2 of 3 frames (67%) measure time_of_day=night"), std::string::npos)
      << checks[0].message;
  EXPECT_TRUE(Checks(Label("time_of_day", "night"), night).empty());
  EXPECT_TRUE(Checks(Label("time_of_day", "dusk"), night).empty());  // twilight: not compared
  // No majority (half and half): no warning.
  EXPECT_TRUE(Checks(Label("time_of_day", "day"), Frames({NightMeasures(), DayMeasures()})).empty());
}

TEST(InferredTags, WeatherAgainstVisibility) {
  const SequenceConditions fog = Frames({FogMeasures(), FogMeasures()});
  const SequenceConditions clear = Frames({DayMeasures(), DayMeasures()});
  EXPECT_EQ(Checks(Label("weather", "clear"), fog).size(), 1u);
  EXPECT_EQ(Checks(Label("weather", "fog"), clear).size(), 1u);
  EXPECT_TRUE(Checks(Label("weather", "fog"), fog).empty());
  EXPECT_TRUE(Checks(Label("weather", "rain"), fog).empty());  // rain may veil the view
}

TEST(InferredTags, LensLabels) {
  LensMeasures clean;
  clean.decided = true;
  LensMeasures drops = clean;
  drops.contaminated_area = 0.1;
  drops.structures = 5;
  drops.interior_brightness = 1.0;
  LensMeasures dirt = drops;
  dirt.interior_brightness = 0.6;
  const SequenceConditions clean_frames = Frames({DayMeasures(), DayMeasures()}, clean);
  const SequenceConditions drop_frames = Frames({DayMeasures(), DayMeasures()}, drops);
  EXPECT_EQ(Checks(Label("lens", "raindrops"), clean_frames).size(), 1u);
  EXPECT_EQ(Checks(Label("lens", "clean"), drop_frames).size(), 1u);
  EXPECT_EQ(Checks(Label("lens", "dirt"), drop_frames).size(), 1u);
  EXPECT_TRUE(Checks(Label("lens", "raindrops"), drop_frames).empty());
  EXPECT_TRUE(Checks(Label("lens", "corrupted"), Frames({DayMeasures()}, dirt)).empty());
}

TEST(InferredTags, LightingAgainstGlare) {
  FrameMeasures glare = DayMeasures();
  glare.glare_area = 0.01;
  glare.glare_blobs = 1;
  EXPECT_EQ(Checks(Label("lighting", "low_sun"), Frames({DayMeasures(), DayMeasures()})).size(), 1u);
  EXPECT_TRUE(Checks(Label("lighting", "low_sun"), Frames({DayMeasures(), glare})).empty());
  EXPECT_EQ(Checks(Label("lighting", "normal"), Frames({glare, glare, DayMeasures()})).size(), 1u);
}

TEST(InferredTags, ALabelOutsideTheVocabularyIsAClashNotAComparison) {
  const std::vector<LabelCheck> checks = Checks(Label("time_of_day", "evening"), Frames({NightMeasures()}));
  ASSERT_EQ(checks.size(), 1u);
  EXPECT_TRUE(checks[0].clash);
  EXPECT_NE(checks[0].message.find("sequence s1: tag vocabulary clash: time_of_day=evening"), std::string::npos)
      << checks[0].message;
  EXPECT_NE(checks[0].message.find("(day, night, dawn, dusk)"), std::string::npos) << checks[0].message;
  // A dataset that labels an inferred key with a value outside its values.
  EXPECT_TRUE(Checks(Label("glare", "maybe"), Frames({DayMeasures()}))[0].clash);
  // Keys the rules do not compare are left alone.
  EXPECT_TRUE(Checks(Label("location", "boston-seaport"), Frames({DayMeasures()})).empty());
}

// What a run stores: every frame's decided tags as runs of frames; an
// unreadable frame is in no run and splits them.
TEST(InferredTags, FrameTagsAreTheFramesDecisionsAsRuns) {
  SequenceConditions c = Frames({DayMeasures(), DayMeasures(), NightMeasures(), NightMeasures(), DayMeasures(),
                                 NightMeasures()});
  c.frames[4].error = "frame 4: /data/4.jpg: truncated JPEG";
  for (FrameConditions& f : c.frames) f.frame += 10;  // Frame::index, not the row
  const FrameTags tags = ToFrameTags(c);
  EXPECT_EQ(tags.tagger, kTaggerVersion);
  EXPECT_EQ(tags.frames, 6u);
  EXPECT_EQ(tags.keys.at("time_of_day"),
            (std::vector<FrameTagRun>{{10, 11, "day"}, {12, 13, "night"}, {15, 15, "night"}}));
  EXPECT_EQ(tags.ValueAt("time_of_day", 13), "night");
  EXPECT_FALSE(tags.ValueAt("time_of_day", 14).has_value());
  EXPECT_FALSE(tags.HasKey("lens"));  // no lens window: no frame decided it
  for (std::size_t i = 0; i < c.frames.size(); ++i) {
    for (const TagDecision& d : c.frames[i].Decide().tags) {
      EXPECT_EQ(tags.ValueAt(std::string(d.key), c.frames[i].frame), std::string(d.value)) << i << " " << d.key;
    }
  }
}

TEST(InferredTags, ModesParseAndPrint) {
  for (const char* text : {"off", "cached", "compute"}) EXPECT_EQ(ToString(ParseInferredTagsMode(text)), text);
  EXPECT_THROW(ParseInferredTagsMode("always"), InputError);
}

}  // namespace
}  // namespace vo::conditions
