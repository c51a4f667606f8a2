// Issue 11: what a new user trips over in the first hour, tried through the
// built executable as a person types it: each case asserts the message and
// the exit status (0 ok, 1 bad input, 2 usage error).

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo::testing {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// A tiny rendered sample (two clips: synth_day_00, synth_night_00), shared by
// the cases; each case works in its own folder.
class NewUser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sample_ = new fs::path(MakeTempDir("new_user_sample") / "sample");
    const CommandResult r = RunVoBench("synth --out " + Quoted(*sample_) +
                                       " --clips 1 --frames 6 --size 96x64 --conditions day,night");
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(sample_->parent_path());
    delete sample_;
  }
  void SetUp() override { work_ = MakeTempDir("new_user"); }
  void TearDown() override { fs::remove_all(work_); }
  static std::string Sample() { return Quoted(*sample_); }

  static fs::path* sample_;
  fs::path work_;
};
fs::path* NewUser::sample_ = nullptr;

// An empty selection is a usage error that says what exists, and a run that
// selects nothing stores nothing (not even an empty store file).
TEST_F(NewUser, SelectionTypoIsAnErrorWithTheClosestIdAndStoresNothing) {
  const fs::path db = work_ / "r.db";
  const CommandResult typo =
      RunVoBench("run --dataset " + Sample() + " --method oracle --sequence synth_day_0 --db " + Quoted(db));
  EXPECT_EQ(typo.exit_code, 2) << typo.output;
  EXPECT_THAT(typo.output, HasSubstr("--sequence synth_day_0: no such sequence in"));
  EXPECT_THAT(typo.output, HasSubstr("did you mean 'synth_day_00'?"));
  EXPECT_FALSE(fs::exists(db)) << "a run that selects nothing must not create a store";

  const CommandResult tag =
      RunVoBench("run --dataset " + Sample() + " --method oracle --tag time_of_day=dusk --db " + Quoted(db));
  EXPECT_EQ(tag.exit_code, 2) << tag.output;
  EXPECT_THAT(tag.output, HasSubstr("--tag time_of_day=dusk: no sequence of"));
  EXPECT_THAT(tag.output, HasSubstr("time_of_day takes day or night"));
  EXPECT_FALSE(fs::exists(db));

  const CommandResult key = RunVoBench("run --dataset " + Sample() + " --method oracle --tag wether=rain --db " + Quoted(db));
  EXPECT_EQ(key.exit_code, 2) << key.output;
  EXPECT_THAT(key.output, HasSubstr("has the tag wether"));
  EXPECT_THAT(key.output, HasSubstr("did you mean 'weather'?"));
  EXPECT_FALSE(fs::exists(db));

  // Both parts exist, but no sequence has both.
  const CommandResult both = RunVoBench("run --dataset " + Sample() +
                                        " --method oracle --sequence synth_day_00 --tag time_of_day=night --db " +
                                        Quoted(db));
  EXPECT_EQ(both.exit_code, 2) << both.output;
  EXPECT_THAT(both.output, HasSubstr("matches all of these"));
  EXPECT_FALSE(fs::exists(db));

  // The other commands that select sequences say the same.
  for (const std::string command : {"datasets info", "validate", "convert --out " + Quoted(work_ / "plain") + " ",
                                    "tag --tag-cache " + Quoted(work_ / "cache") + " "}) {
    const CommandResult r = RunVoBench(command + " " + Sample() + " --sequence synth_nigth_00");
    EXPECT_EQ(r.exit_code, 2) << command << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("did you mean 'synth_night_00'?")) << command;
  }
  EXPECT_FALSE(fs::exists(work_ / "plain"));

  // The right id runs.
  const CommandResult ok =
      RunVoBench("run --dataset " + Sample() + " --method oracle --sequence synth_day_00 --db " + Quoted(db));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("1 scored, 0 failed"));
}

}  // namespace
}  // namespace vo::testing
