#include "benchmark/method_manifest.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "benchmark/backend_factory.h"
#include "tests/support/fixtures.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

TEST(MethodManifest, ShippedManifestsParseAndZerovoSaysWhatIsMissing) {
  const MethodManifest zerovo = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "zerovo.json");
  EXPECT_EQ(ToString(zerovo.kind), "process");
  EXPECT_EQ(ToString(zerovo.translation), "metric");
  // The adapter ships: the command names it relative to the manifest's folder (the child's working directory).
  ASSERT_GE(zerovo.command.size(), 2u);
  EXPECT_EQ(zerovo.command[1], "../python/xvo_backend.py");
  EXPECT_TRUE(zerovo.colour);
  EXPECT_TRUE(fs::is_regular_file(zerovo.file.parent_path() / zerovo.command[1]));
  const auto expect_message = [&zerovo](const std::string& what) {
    try {
      MakeBackendFactory(zerovo);
      ADD_FAILURE() << "expected InputError saying " << what;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr(what));
    }
  };
  unsetenv("ZEROVO_CHECKPOINT");
  unsetenv("ZEROVO_CODE");
  expect_message("needs ZEROVO_CHECKPOINT (absolute path of the ZeroVO checkpoint file");  // requires: name order
  setenv("ZEROVO_CHECKPOINT", "/nonexistent-vo-bench/xvo.pt", 1);
  expect_message("needs ZEROVO_CODE (absolute path of the folder of the ZeroVO model code");
  setenv("ZEROVO_CODE", "/nonexistent-vo-bench/XVO", 1);
  expect_message("--code /nonexistent-vo-bench/XVO does not exist");
  unsetenv("ZEROVO_CHECKPOINT");
  unsetenv("ZEROVO_CODE");
  EXPECT_EQ(ToString(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "classical.json").translation),
            "up-to-scale");
  EXPECT_EQ(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "oracle.json").builtin, "oracle");
  const MethodManifest xvo = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "xvo.json");
  EXPECT_EQ(xvo.command[1], zerovo.command[1]);  // one adapter for the XVO family
  EXPECT_TRUE(xvo.colour);
  EXPECT_EQ(xvo.intrinsics, IntrinsicsNeed::kNone);
  for (const char* name : {"tartanvo", "dpvo", "droid-slam"}) {
    const MethodManifest m = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / (std::string(name) + ".json"));
    EXPECT_EQ(m.name, name);
    EXPECT_EQ(m.kind, MethodKind::kPredictions);
    // Scored with per-frame GT scale, privileged (Table 1's grey rows).
    EXPECT_EQ(m.translation, TranslationScale::kUpToScale);
    EXPECT_EQ(m.prediction_axes, std::string(name) == "tartanvo" ? Axes::kNed : Axes::kRdf);
  }
  EXPECT_EQ(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "dpvo.json").prediction_stamps,
            PredictionStamps::kFrameIndex);
}

TEST(MethodManifest, ImagesFieldSaysWhetherTheRunnerDecodes) {
  const fs::path dir = testing::MakeTempDir("manifest_images");
  std::ofstream(dir / "p.json") << R"({"name": "p", "kind": "process", "command": ["x"]})";
  std::ofstream(dir / "b.json") << R"({"name": "b", "kind": "builtin", "builtin": "classical"})";
  std::ofstream(dir / "bad.json") << R"({"name": "bad", "kind": "builtin", "builtin": "oracle", "images": "pixels"})";
  std::ofstream(dir / "t.json") << R"({"name": "t", "kind": "builtin", "builtin": "oracle", "timeouts": {"frame_s": "5"}})";
  EXPECT_EQ(ToString(ReadMethodManifest(dir / "p.json").images), "paths");
  EXPECT_EQ(ToString(ReadMethodManifest(dir / "b.json").images), "decoded");
  EXPECT_EQ(ToString(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "oracle.json").images), "paths");
  try {
    ReadMethodManifest(dir / "bad.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("field 'images' is 'pixels'; expected decoded or paths"));
  }
  try {
    ReadMethodManifest(dir / "t.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("field 'timeouts.frame_s' must be a number of seconds"));
  }
}

TEST(MethodManifest, AxesStampsAndColourFieldsAreTyped) {
  const fs::path dir = testing::MakeTempDir("manifest_axes");
  std::ofstream(dir / "a.json") << R"({"name": "a", "kind": "predictions", "axes": "NED", "stamps": "frame_index"})";
  std::ofstream(dir / "c.json") << R"({"name": "c", "kind": "process", "command": ["x"], "colour": true})";
  std::ofstream(dir / "bad_axes.json") << R"({"name": "b", "kind": "predictions", "axes": "xyz"})";
  std::ofstream(dir / "bad_stamps.json") << R"({"name": "b", "kind": "predictions", "stamps": "ns"})";
  std::ofstream(dir / "bad_colour.json") << R"({"name": "b", "kind": "predictions", "colour": "yes"})";
  const MethodManifest a = ReadMethodManifest(dir / "a.json");
  EXPECT_EQ(a.prediction_axes, Axes::kNed);
  EXPECT_EQ(a.prediction_stamps, PredictionStamps::kFrameIndex);
  EXPECT_FALSE(a.colour);
  EXPECT_TRUE(ReadMethodManifest(dir / "c.json").colour);
  const MethodManifest defaults = ReadMethodManifest(dir / "c.json");
  EXPECT_EQ(defaults.prediction_axes, Axes::kRdf);
  EXPECT_EQ(defaults.prediction_stamps, PredictionStamps::kSeconds);
  const auto message = [](const fs::path& f) {
    try {
      ReadMethodManifest(f);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message(dir / "bad_axes.json"), (dir / "bad_axes.json").string() +
                                                ": field 'axes' is 'xyz'; expected rdf, ned, flu or enu (the axes of "
                                                "the method's trajectory files)");
  EXPECT_THAT(message(dir / "bad_stamps.json"), ::testing::HasSubstr("field 'stamps' is 'ns'; expected seconds or frame_index"));
  EXPECT_THAT(message(dir / "bad_colour.json"), ::testing::HasSubstr("field 'colour' must be true or false"));
}

}  // namespace
}  // namespace vo
