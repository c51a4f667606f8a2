// `vo-bench synth`: option errors, the output-folder rule, and that what it
// writes passes `vo-bench validate`.

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gta_capture_format/capture_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunVoBench;

using testing::Quoted;

TEST(SynthCommand, BadSizeFramesAndConditionsNameTheOptionAndWhatWasExpected) {
  const fs::path out = vo::testing::MakeTempDir("synth_cli_bad") / "out";
  const auto size = RunVoBench("synth --out " + Quoted(out) + " --size 640");
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_THAT(size.output, HasSubstr("error: --size 640: expected WxH in pixels, e.g. 640x384"));
  const auto tiny = RunVoBench("synth --out " + Quoted(out) + " --size 8x8");
  EXPECT_EQ(tiny.exit_code, 1);
  EXPECT_THAT(tiny.output, HasSubstr("--size 8x8: expected WxH with 16 <= W, H <= 8192"));
  const auto frames = RunVoBench("synth --out " + Quoted(out) + " --frames 1");
  EXPECT_EQ(frames.exit_code, 1);
  EXPECT_THAT(frames.output, HasSubstr("--frames 1: expected 2.."));
  const auto conditions = RunVoBench("synth --out " + Quoted(out) + " --conditions day,,fog");
  EXPECT_EQ(conditions.exit_code, 1);
  EXPECT_THAT(conditions.output, HasSubstr("--conditions day,,fog: expected a comma-separated list"));
  const auto unknown = RunVoBench("synth --out " + Quoted(out) + " --conditions day,hail");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_THAT(unknown.output, HasSubstr("--conditions hail: unknown condition; expected a comma-separated list of day, night"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(SynthCommand, WritesAValidSampleAndReplacesItsOwnPreviousOutput) {
  const fs::path out = vo::testing::MakeTempDir("synth_cli_ok") / "sample";
  const auto first = RunVoBench("synth --out " + Quoted(out) + " --clips 1 --frames 3 --size 64x48 --conditions day,night");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_THAT(first.output, HasSubstr("wrote 2 clips (6 frames, 64x48) to " + out.string()));
  EXPECT_THAT(first.output, HasSubstr("clips/synth_night_00"));
  const auto validate = RunVoBench("validate " + Quoted(out));
  EXPECT_EQ(validate.exit_code, 0) << validate.output;

  // A second run into its own output replaces the sample (no stale clip folders).
  const auto second = RunVoBench("synth --out " + Quoted(out) + " --clips 1 --frames 3 --size 64x48 --conditions fog");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(ReadGtaDatasetManifest(out).clip_ids, std::vector<std::string>{"synth_fog_00"});
  EXPECT_FALSE(fs::exists(out / "clips" / "synth_day_00"));
}

TEST(SynthCommand, RefusesAForeignNonEmptyFolderUnlessForced) {
  const fs::path out = vo::testing::MakeTempDir("synth_cli_foreign");
  std::ofstream(out / "notes.txt") << "someone else's folder\n";
  const auto refused = RunVoBench("synth --out " + Quoted(out) + " --clips 1 --frames 2 --size 32x32 --conditions day");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_THAT(refused.output, HasSubstr("folder is not empty and not a previous `vo-bench synth` output; pass --force"));
  EXPECT_FALSE(fs::exists(out / "dataset.json"));
  const auto forced =
      RunVoBench("synth --out " + Quoted(out) + " --clips 1 --frames 2 --size 32x32 --conditions day --force");
  EXPECT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_TRUE(fs::exists(out / "dataset.json"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
}

}  // namespace
}  // namespace vo
