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

// "Did you mean" for commands, options, method names and enum values; enum
// values in any case and the peers' aliases.
TEST_F(NewUser, TyposGetASuggestionAndEnumValuesTakeAnyCaseAndThePeersAliases) {
  VO_SKIP_WITHOUT_FIXTURES();
  const std::string gt = Quoted(FixturesDir() / "kitti" / "poses" / "00.txt");
  const std::string orb = Quoted(FixturesDir() / "kitti" / "estimates" / "00_orbslam2.txt");

  const CommandResult command = RunVoBench("evl " + gt + " " + orb);
  EXPECT_EQ(command.exit_code, 2);
  EXPECT_THAT(command.output, HasSubstr("unknown command 'evl'; did you mean 'eval'?"));

  const CommandResult option = RunVoBench("eval " + gt + " " + orb + " --alignment sim3");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_THAT(option.output, HasSubstr("vo-bench eval: error: unknown option --alignment; did you mean --align?"));

  // A mistyped required option: named, not reported as "--method is required".
  const CommandResult required = RunVoBench("run --dataset " + Sample() + " --metod oracle");
  EXPECT_EQ(required.exit_code, 2);
  EXPECT_THAT(required.output, HasSubstr("unknown option --metod; did you mean --method?"));

  const CommandResult method =
      RunVoBench("run --dataset " + Sample() + " --method clasical --db " + Quoted(work_ / "r.db"));
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_THAT(method.output, HasSubstr("--method clasical: no manifest clasical.json"));
  EXPECT_THAT(method.output, HasSubstr("did you mean 'classical'?"));
  EXPECT_FALSE(fs::exists(work_ / "r.db"));

  const CommandResult align = RunVoBench("eval " + gt + " " + orb + " --align sim4");
  EXPECT_EQ(align.exit_code, 2);
  EXPECT_THAT(align.output, HasSubstr("--align sim4: unknown alignment; expected none, scale, scale-7dof, "
                                      "per-frame-scale, se3, sim3 or posyaw; did you mean 'sim3'?"));

  // Sim3, 7dof and sim3 are one alignment: the same numbers.
  std::string first;
  for (const std::string name : {"sim3", "Sim3", "7dof", "SIM3"}) {
    const CommandResult r = RunVoBench("eval " + gt + " " + orb + " --align " + name + " --format json");
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["alignment"], "sim3") << name;
    if (first.empty()) first = j["sequences"][0]["scores"].dump();
    EXPECT_EQ(j["sequences"][0]["scores"].dump(), first) << name;
  }
  const CommandResult se3 = RunVoBench("eval " + gt + " " + orb + " --align 6dof --format json");
  ASSERT_EQ(se3.exit_code, 0) << se3.output;
  EXPECT_EQ(nlohmann::json::parse(se3.output)["alignment"], "se3");

  const CommandResult protocol = RunVoBench("eval " + gt + " " + orb + " --protocol KITTI");
  EXPECT_EQ(protocol.exit_code, 0) << protocol.output;
  EXPECT_THAT(protocol.output, HasSubstr("protocol kitti/v1"));
  const CommandResult bad_protocol = RunVoBench("eval " + gt + " " + orb + " --protocol zervo");
  EXPECT_EQ(bad_protocol.exit_code, 2);
  EXPECT_THAT(bad_protocol.output, HasSubstr("did you mean 'zerovo'?"));

  const CommandResult subcommand = RunVoBench("datasets lst");
  EXPECT_EQ(subcommand.exit_code, 2);
  EXPECT_THAT(subcommand.output, HasSubstr("unknown subcommand 'lst'; did you mean 'list'?"));
}

TEST_F(NewUser, ReportMetricNamesTakeAnyCaseAndTyposGetASuggestion) {
  const fs::path db = work_ / "r.db";
  ASSERT_EQ(RunVoBench("run --dataset " + Sample() + " --method oracle --db " + Quoted(db)).exit_code, 0);
  const CommandResult upper = RunVoBench("report --db " + Quoted(db) + " --by time_of_day --metric ATE");
  EXPECT_EQ(upper.exit_code, 0) << upper.output;
  EXPECT_THAT(upper.output, HasSubstr("Condition breakdown: ATE [m]"));
  const CommandResult typo = RunVoBench("report --db " + Quoted(db) + " --metric t_eer");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_THAT(typo.output, HasSubstr("--metric t_eer: expected t_err, r_err, ate or s_err; did you mean 't_err'?"));
  const CommandResult method = RunVoBench("report --db " + Quoted(db) + " --methods orcle");
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_THAT(method.output, HasSubstr("did you mean 'oracle'?"));
}

}  // namespace
}  // namespace vo::testing
