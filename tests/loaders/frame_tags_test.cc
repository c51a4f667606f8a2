#include "loaders/frame_tags.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "util/input_error.h"

namespace vo {
namespace {

using ::testing::HasSubstr;

TEST(FrameTags, ConsecutiveFramesWithOneValueAreOneRun) {
  // Frame indices skip 3: frames 2 and 4 are consecutive frames of the list.
  const FrameTags t = MakeFrameTags("tagger/1", {0, 1, 2, 4, 5, 6},
                                    {{"glare", {"no", "no", "yes", "yes", "", "no"}}, {"lens", {"", "", "", "", "", ""}}});
  EXPECT_EQ(t.frames, 6u);
  EXPECT_EQ(t.keys.at("glare"), (std::vector<FrameTagRun>{{0, 1, "no"}, {2, 4, "yes"}, {6, 6, "no"}}));
  EXPECT_FALSE(t.HasKey("lens"));  // nothing decided
  EXPECT_EQ(t.ValueAt("glare", 3), "yes");
  EXPECT_FALSE(t.ValueAt("glare", 5).has_value());
  EXPECT_FALSE(t.ValueAt("glare", 7).has_value());
  EXPECT_FALSE(t.ValueAt("glare", -1).has_value());
  EXPECT_FALSE(t.ValueAt("lens", 0).has_value());
}

TEST(FrameTags, JsonRoundTrip) {
  const FrameTags t = MakeFrameTags("tagger/1", {0, 1, 2}, {{"time_of_day", {"day", "dusk", "dusk"}}});
  const nlohmann::json j = ToJson(t);
  EXPECT_EQ(j["keys"]["time_of_day"], nlohmann::json::parse(R"([[0, 0, "day"], [1, 2, "dusk"]])"));
  EXPECT_EQ(FrameTagsFromJson(nlohmann::json::parse(j.dump()), "x"), t);
  EXPECT_TRUE(FrameTagsFromJson(nlohmann::json::object(), "x").empty());
  EXPECT_TRUE(FrameTagsFromJson(nullptr, "x").empty());
  EXPECT_EQ(ToJson(FrameTags{}), nlohmann::json::object());
}

TEST(FrameTags, BadInputIsNamed) {
  EXPECT_THROW(MakeFrameTags("t", {0, 2, 1}, {}), InputError);
  EXPECT_THROW(MakeFrameTags("t", {0, 1}, {{"glare", {"no"}}}), InputError);
  const auto error = [](const char* text) {
    try {
      FrameTagsFromJson(nlohmann::json::parse(text), "run 4, sequence s");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error(R"({"keys": {"glare": [[0, 1]]}})"), HasSubstr("run 4, sequence s: frame tags key glare, run 0"));
  EXPECT_THAT(error(R"({"keys": {"glare": [[0, 5, "no"], [3, 6, "yes"]]}})"), HasSubstr("do not overlap"));
  EXPECT_THAT(error(R"({"keys": {"glare": [[5, 2, "no"]]}})"), HasSubstr("frames 5..2"));
  EXPECT_THAT(error(R"({"tagger": "t"})"), HasSubstr("without a 'keys' object"));
  EXPECT_THAT(error(R"({"keys": {"glare": "yes"}})"), HasSubstr("expected a list"));
}

}  // namespace
}  // namespace vo
