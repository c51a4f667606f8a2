// The tag cache: entries round-trip, go stale when an image changes or the
// tagger version differs, are refused with the file's name when corrupt, and
// live outside the dataset: tagging leaves every dataset file as it was.

#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "loaders/conditions/tag_cache.h"
#include "loaders/dataset_paths.h"
#include "tests/support/fixtures.h"
#include "util/input_error.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

// Every file under `dir`, relative path -> FNV-1a of its bytes and its mtime.
std::map<std::string, std::string> Fingerprint(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    out[fs::relative(entry.path(), dir).string()] =
        std::to_string(Fnv1a64(bytes.str())) + "@" +
        std::to_string(fs::last_write_time(entry.path()).time_since_epoch().count());
  }
  return out;
}

class TagCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dataset_ = testing::MakeTempDir("conditions_cache_dataset");
    cache_root_ = testing::MakeTempDir("conditions_cache_root");
    sequence_.id = "clip/with:odd id";
    for (int i = 0; i < 4; ++i) {
      cv::Mat image(96, 160, CV_8UC3);
      cv::randu(image, cv::Scalar(0, 0, 0), cv::Scalar(255, 255, 255));
      const fs::path path = dataset_ / ("f" + std::to_string(i) + ".jpg");
      ASSERT_TRUE(cv::imwrite(path.string(), image));
      Frame f;
      f.index = i;
      f.image_path = path.string();
      sequence_.frames.push_back(f);
    }
    dir_ = TagCacheDir(cache_root_, "images", dataset_, {});
  }
  void TearDown() override {
    fs::remove_all(dataset_);
    fs::remove_all(cache_root_);
  }
  fs::path dataset_, cache_root_, dir_;
  Sequence sequence_;
};

TEST_F(TagCache, RoundTripKeepsMeasuresAndDecisions) {
  const SequenceConditions tagged = TagSequence(sequence_);
  WriteTagCache(dir_, tagged);
  std::string why;
  const std::optional<SequenceConditions> read = ReadTagCache(dir_, sequence_.id, &why);
  ASSERT_TRUE(read) << why;
  EXPECT_TRUE(SameFrames(*read, sequence_));
  ASSERT_EQ(read->frames.size(), tagged.frames.size());
  for (std::size_t i = 0; i < tagged.frames.size(); ++i) {
    EXPECT_EQ(FrameJson(read->frames[i]), FrameJson(tagged.frames[i])) << "frame " << i;
  }
  EXPECT_EQ(read->warnings, tagged.warnings);
}

TEST_F(TagCache, TheCacheIsOutsideTheDatasetAndTaggingChangesNoDatasetFile) {
  const auto before = Fingerprint(dataset_);
  WriteTagCache(dir_, TagSequence(sequence_));
  EXPECT_EQ(Fingerprint(dataset_), before);
  EXPECT_EQ(fs::relative(dir_, cache_root_).begin()->string(), "condition-tags");
  EXPECT_TRUE(fs::is_regular_file(TagCacheFile(dir_, sequence_.id)));
}

TEST_F(TagCache, DistinctDatasetsOptionsAndIdsGetDistinctEntries) {
  EXPECT_NE(TagCacheDir(cache_root_, "nuscenes", dataset_, {{"camera", "CAM_FRONT"}}),
            TagCacheDir(cache_root_, "nuscenes", dataset_, {{"camera", "CAM_BACK"}}));
  EXPECT_NE(TagCacheFile(dir_, "a/b"), TagCacheFile(dir_, "a_b"));
}

TEST_F(TagCache, AChangedImageMakesTheEntryStale) {
  WriteTagCache(dir_, TagSequence(sequence_));
  cv::Mat other(96, 160, CV_8UC3, cv::Scalar(10, 20, 30));
  ASSERT_TRUE(cv::imwrite(sequence_.frames[2].image_path, other));
  std::string why;
  EXPECT_FALSE(ReadTagCache(dir_, sequence_.id, &why));
  EXPECT_NE(why.find("frame 2"), std::string::npos) << why;
}

TEST_F(TagCache, AnotherTaggerVersionIsStaleAndCorruptEntriesAreNamed) {
  WriteTagCache(dir_, TagSequence(sequence_));
  const fs::path file = TagCacheFile(dir_, sequence_.id);
  std::ifstream in(file);
  nlohmann::json j = nlohmann::json::parse(in);
  in.close();
  j["tagger"] = "vo-bench-conditions/0";
  std::ofstream(file, std::ios::trunc) << j.dump();
  std::string why;
  EXPECT_FALSE(ReadTagCache(dir_, sequence_.id, &why));
  EXPECT_NE(why.find("vo-bench-conditions/0"), std::string::npos) << why;

  j["tagger"] = kTaggerVersion;
  j["frames"][1]["measures"].erase("contrast");
  std::ofstream(file, std::ios::trunc) << j.dump();
  try {
    ReadTagCache(dir_, sequence_.id);
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": frame 1: measure 'contrast' missing"), std::string::npos)
        << e.what();
  }
  std::ofstream(file, std::ios::trunc) << "{not json";
  EXPECT_THROW(ReadTagCache(dir_, sequence_.id), InputError);
}

TEST_F(TagCache, SequencesWithUnreadableFramesAreNotCached) {
  std::ofstream(sequence_.frames[1].image_path, std::ios::trunc) << "broken";
  const SequenceConditions tagged = TagSequence(sequence_);
  ASSERT_EQ(tagged.failed_frames(), 1u);
  WriteTagCache(dir_, tagged);
  EXPECT_FALSE(fs::exists(TagCacheFile(dir_, sequence_.id)));
}

TEST_F(TagCache, AnEntryForOtherFramesDoesNotMatch) {
  const SequenceConditions tagged = TagSequence(sequence_);
  Sequence shorter = sequence_;
  shorter.frames.pop_back();
  EXPECT_FALSE(SameFrames(tagged, shorter));
}

}  // namespace
}  // namespace vo::conditions
