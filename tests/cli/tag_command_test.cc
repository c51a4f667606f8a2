// `vo-bench tag` as a user runs it: on a rendered GTA-format dataset (two
// small clips, day and night, rendered with explicit options), on a plain
// folder of images, with a truncated image; and the inferred tags reaching
// `vo-bench validate` (a label that the frames contradict) and `vo-bench run`
// (stored with the sequence). Tagging never changes a dataset's files.

#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "benchmark/results_store.h"
#include "loaders/dataset_paths.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo::testing {
namespace {

namespace fs = std::filesystem;

// Every file under `dir`: relative path -> FNV-1a of its bytes and mtime.
std::map<std::string, std::string> Fingerprint(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    out[fs::relative(entry.path(), dir).string()] =
        std::to_string(Fnv1a64(bytes.str())) + "@" +
        std::to_string(fs::last_write_time(entry.path()).time_since_epoch().count());
  }
  return out;
}

class TagCommand : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dataset_ = new fs::path(MakeTempDir("tag_command_dataset"));
    const CommandResult r = RunVoBench("synth --out " + Quoted(*dataset_ / "d") +
                                       " --clips 1 --frames 32 --size 160x96 --seed 3 --jobs 2 --conditions day,night");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dataset_);
    delete dataset_;
  }
  void SetUp() override {
    work_ = MakeTempDir("tag_command");
    fs::copy(*dataset_ / "d", work_ / "d", fs::copy_options::recursive);
    data_ = work_ / "d";
    cache_ = work_ / "cache";
  }
  void TearDown() override { fs::remove_all(work_); }
  std::string Cache() const { return " --tag-cache " + Quoted(cache_); }

  static fs::path* dataset_;
  fs::path work_, data_, cache_;
};
fs::path* TagCommand::dataset_ = nullptr;

TEST_F(TagCommand, JsonHasAFrameRecordPerFrameAndSummariesAndTheDatasetIsUnchanged) {
  const auto before = Fingerprint(data_);
  const CommandResult r = RunVoBench("tag " + Quoted(data_) + " --format json --out " + Quoted(work_ / "t.json") + Cache());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(Fingerprint(data_), before);
  std::ifstream in(work_ / "t.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["dataset"], "gta");
  EXPECT_EQ(j["ok"], true);
  ASSERT_EQ(j["sequences"].size(), 2u);
  for (const nlohmann::json& s : j["sequences"]) {
    ASSERT_EQ(s["frames"].size(), 32u) << s["sequence"];
    const nlohmann::json& frame = s["frames"][0];
    EXPECT_TRUE(frame["image"].get<std::string>().find("images/000000.jpg") != std::string::npos);
    for (const char* key : {"time_of_day", "glare", "visibility", "lens", "motion_blur"}) {
      EXPECT_TRUE(frame["tags"].contains(key)) << key;
      EXPECT_TRUE(s["summary"].contains(key)) << key;
    }
    const nlohmann::json& sky = frame["measures"]["upper_luminance_stops"];
    EXPECT_EQ(sky["source"], "inferred");
    EXPECT_EQ(sky["tag"], "time_of_day");
    EXPECT_EQ(sky["thresholds"]["night_at_most"], -3.0);
    EXPECT_TRUE(sky["confidence"].is_number());
    const std::string expected = s["sequence"] == "synth_day_00" ? "day" : "night";
    EXPECT_EQ(s["summary"]["time_of_day"]["value"], expected);
    EXPECT_EQ(s["from_cache"], false);
  }
  // Again: from the cache, same answer, still nothing written in the dataset.
  const CommandResult again = RunVoBench("tag " + Quoted(data_) + " --format json" + Cache());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("\"from_cache\": true"), std::string::npos);
  EXPECT_EQ(Fingerprint(data_), before);
}

TEST_F(TagCommand, ATruncatedImageIsNamedWithItsFrameAndExitsOne) {
  const fs::path image = data_ / "clips" / "synth_night_00" / "images" / "000005.jpg";
  fs::resize_file(image, fs::file_size(image) / 2);
  const auto before = Fingerprint(data_);
  const CommandResult r = RunVoBench("tag " + Quoted(data_) + Cache());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("error: frame 5: " + image.string() + ": truncated JPEG"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("FAILED gta"), std::string::npos) << r.output;
  EXPECT_EQ(Fingerprint(data_), before);
}

TEST_F(TagCommand, APlainFolderOfImagesIsOneSequence) {
  const fs::path folder = work_ / "photos";
  fs::create_directories(folder);
  for (int i : {0, 1, 10}) {
    fs::copy_file(data_ / "clips" / "synth_day_00" / "images" / "000000.jpg", folder / ("p" + std::to_string(i) + ".jpg"));
  }
  const CommandResult r = RunVoBench("tag " + Quoted(folder) + " --frames" + Cache());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("sequence photos: 3 frames"), std::string::npos) << r.output;
  // Natural order: p1 before p10.
  EXPECT_LT(r.output.find("p1.jpg"), r.output.find("p10.jpg"));
  EXPECT_NE(r.output.find("3 readable frames (between frames 0 and 2), fewer than the 30-frame window"),
            std::string::npos)
      << r.output;
}

TEST_F(TagCommand, ValidateWarnsWhenTheLabelSaysNightAndTheFramesMeasureDay) {
  const fs::path clip_json = data_ / "clips" / "synth_day_00" / "clip.json";
  std::ifstream in(clip_json);
  nlohmann::json clip = nlohmann::json::parse(in);
  in.close();
  clip["tags"]["time_of_day"] = "night";
  std::ofstream(clip_json, std::ios::trunc) << clip.dump(2);
  // Cached by `tag`, read by `validate`.
  ASSERT_EQ(RunVoBench("tag " + Quoted(data_) + Cache()).exit_code, 0);
  const CommandResult r = RunVoBench("validate " + Quoted(data_) + Cache());
  EXPECT_NE(r.output.find("warning [synth_day_00] tags: sequence synth_day_00: time_of_day=night (capture_metadata"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("32 of 32 frames (100%) measure time_of_day=day (inferred)"), std::string::npos) << r.output;
  // Without a cache nothing is computed unless asked.
  const std::string fresh = " --tag-cache " + Quoted(work_ / "fresh");
  EXPECT_EQ(RunVoBench("validate " + Quoted(data_) + fresh).output.find("tags: sequence"), std::string::npos);
  EXPECT_NE(RunVoBench("validate " + Quoted(data_) + fresh + " --inferred-tags compute").output.find("tags: sequence"),
            std::string::npos);
}

TEST_F(TagCommand, RunStoresTheInferredTagsAndSelectsOnThem) {
  ASSERT_EQ(RunVoBench("tag " + Quoted(data_) + Cache()).exit_code, 0);
  const fs::path db = work_ / "r.db";
  const CommandResult r = RunVoBench("run --dataset " + Quoted(data_) + " --method oracle --db " + Quoted(db) + Cache() +
                                     " --tag glare=no --tag time_of_day=night");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  const std::vector<SequenceRecord> sequences = store.Sequences(store.Runs()[0].id);
  ASSERT_EQ(sequences.size(), 1u);
  EXPECT_EQ(sequences[0].sequence_id, "synth_night_00");
  EXPECT_EQ(sequences[0].tags["visibility"], "clear");
  EXPECT_EQ(sequences[0].tags["glare"], "no");
  EXPECT_EQ(sequences[0].metadata["inferred_conditions"]["shares"]["time_of_day"]["value"], "night");
  EXPECT_EQ(store.Runs()[0].options["inferred_tags"], "cached");
}

}  // namespace
}  // namespace vo::testing
