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
  EXPECT_EQ(zerovo.command[1], "../python/zerovo_backend.py");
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
  expect_message("needs ZEROVO_CHECKPOINT (absolute path of the ZeroVO/XVO checkpoint file");  // requires: name order
  setenv("ZEROVO_CHECKPOINT", "/nonexistent-vo-bench/xvo.pt", 1);
  expect_message("needs ZEROVO_CODE (absolute path of the folder of the ZeroVO/XVO model code");
  setenv("ZEROVO_CODE", "/nonexistent-vo-bench/XVO", 1);
  expect_message("--code /nonexistent-vo-bench/XVO does not exist");
  unsetenv("ZEROVO_CHECKPOINT");
  unsetenv("ZEROVO_CODE");
  EXPECT_EQ(ToString(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "classical.json").translation),
            "up-to-scale");
  EXPECT_EQ(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "oracle.json").builtin, "oracle");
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

}  // namespace
}  // namespace vo
