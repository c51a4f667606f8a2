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
#include "metrics/drift_attribution.h"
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

// The run keeps what frame-level reports need: the frames' tags as the
// cache decided them, the drift attribution, the worst spans with their
// thumbnails; reports break errors down by frames from them.
TEST_F(TagCommand, RunStoresFrameTagsAttributionAndWorstSpansForFrameLevelReports) {
  const CommandResult tagged =
      RunVoBench("tag " + Quoted(data_) + Cache() + " --format json --out " + Quoted(work_ / "tags.json"));
  ASSERT_EQ(tagged.exit_code, 0) << tagged.output;
  std::ifstream tags_file(work_ / "tags.json");
  const nlohmann::json tags = nlohmann::json::parse(tags_file);
  const fs::path db = work_ / "r.db";
  // A pure scale bias of 20 %: all of the error is the step lengths'.
  const CommandResult r = RunVoBench("run --dataset " + Quoted(data_) + " --method oracle --method-option scale=1.2 --db " +
                                     Quoted(db) + Cache());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  {
    ResultsStore store(db);
    const std::int64_t run = store.Runs().at(0).id;
    std::map<std::string, SequenceDiagnostics> diagnostics = store.DiagnosticsOfRun(run, true);
    ASSERT_EQ(diagnostics.size(), 2u);
    for (const nlohmann::json& sequence : tags["sequences"]) {
      const std::string id = sequence["sequence"];
      const SequenceDiagnostics& d = diagnostics[id];
      EXPECT_EQ(d.frame_tags.frames, 32u) << id;
      EXPECT_EQ(d.frame_tags.tagger, sequence["tagger"]);
      for (const nlohmann::json& frame : sequence["frames"]) {
        for (const char* key : {"time_of_day", "glare", "visibility", "lens", "motion_blur"}) {
          const std::optional<std::string> stored = d.frame_tags.ValueAt(key, frame["frame"].get<std::int64_t>());
          if (frame["tags"].contains(key)) {
            EXPECT_EQ(stored, frame["tags"][key].get<std::string>()) << id << " frame " << frame["frame"] << " " << key;
          } else {
            EXPECT_FALSE(stored.has_value()) << id << " frame " << frame["frame"] << " " << key;
          }
        }
      }
      ASSERT_TRUE(d.attribution.has_value()) << id;
      EXPECT_GE(d.attribution->ate.share(DriftPart::kScale).value_or(0), 0.95) << id;
      ASSERT_FALSE(d.worst_spans.empty()) << id;
      ASSERT_EQ(d.thumbnails.size(), d.worst_spans.size()) << id;
      for (const SpanThumbnail& t : d.thumbnails) {
        ASSERT_GT(t.jpeg.size(), 200u);
        EXPECT_EQ(t.jpeg[0], 0xff);
        EXPECT_EQ(t.jpeg[1], 0xd8);
        EXPECT_EQ(t.jpeg[t.jpeg.size() - 2], 0xff);
        EXPECT_EQ(t.jpeg.back(), 0xd9);
        EXPECT_EQ(t.frame, d.worst_spans[t.span].peak_frame);
      }
    }
  }
  const fs::path json = work_ / "report.json";
  const CommandResult report =
      RunVoBench("report --db " + Quoted(db) + " --by-frames time_of_day --by-frames condition --out " + Quoted(json));
  ASSERT_EQ(report.exit_code, 0) << report.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["frame_conditions"].size(), 2u);
  std::map<std::string, int> frames;
  for (const nlohmann::json& v : j["frame_conditions"][0]["values"]) frames[v["value"]] = v["frames"];
  std::map<std::string, int> measured;
  for (const nlohmann::json& sequence : tags["sequences"]) {
    for (const nlohmann::json& frame : sequence["frames"]) {
      if (frame["tags"].contains("time_of_day")) ++measured[frame["tags"]["time_of_day"].get<std::string>()];
    }
  }
  EXPECT_GT(measured["night"], 16);  // most of the night clip
  EXPECT_EQ(frames, measured);
  EXPECT_GE(j["attribution"][0]["rows"][0]["ate"]["shares"]["scale"].get<double>(), 0.95);

  const fs::path html = work_ / "report.html";
  ASSERT_EQ(RunVoBench("report --db " + Quoted(db) + " --by-frames glare --out " + Quoted(html)).exit_code, 0);
  std::ifstream page(html);
  const std::string text((std::istreambuf_iterator<char>(page)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("data:image/jpeg;base64,/9j/"), std::string::npos);
  EXPECT_NE(text.find("Drift attribution"), std::string::npos);
  EXPECT_NE(text.find("Where the error grows"), std::string::npos);

  // A tag nothing carries (a typo) says so, with what it could have meant.
  const CommandResult typo = RunVoBench("report --db " + Quoted(db) + " --by-frames tim_of_day");
  EXPECT_EQ(typo.exit_code, 0);
  EXPECT_NE(typo.output.find("No scored frame carries the tag tim\\_of\\_day (did you mean 'time\\_of\\_day'?)."),
            std::string::npos)
      << typo.output;
}

}  // namespace
}  // namespace vo::testing
