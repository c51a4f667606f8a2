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
  for (const std::string& command : std::vector<std::string>{"datasets info", "validate",
                                                              "convert --out " + Quoted(work_ / "plain"),
                                                              "tag --tag-cache " + Quoted(work_ / "cache")}) {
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
    const nlohmann::json& row = j["sequences"][0];
    const std::string scores = nlohmann::json::array({row["t_err"], row["r_err"], row["ate"], row["s_err"]}).dump();
    if (first.empty()) first = scores;
    EXPECT_EQ(scores, first) << name;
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
  EXPECT_THAT(upper.output, HasSubstr("Condition breakdown: ATE \\[m\\] on GTA"));  // Markdown-escaped
  const CommandResult typo = RunVoBench("report --db " + Quoted(db) + " --metric t_eer");
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_THAT(typo.output, HasSubstr("--metric t_eer: expected t_err, r_err, ate or s_err; did you mean 't_err'?"));
  const CommandResult method = RunVoBench("report --db " + Quoted(db) + " --methods orcle");
  EXPECT_EQ(method.exit_code, 2);
  EXPECT_THAT(method.output, HasSubstr("did you mean 'oracle'?"));
}

fs::path Av2Root() { return (FixturesDir() / "argoverse2" / "sensor").lexically_normal(); }
const char* const kAv2Log = "7fab2350-7eaf-3b7e-a39d-6937a4c1bede";

// Every zero-frame sequence says why, in datasets info, convert and run; the
// ego poses of a log without images export as a trajectory.
TEST_F(NewUser, ZeroFrameSequencesSayWhyAndEgoPosesExportAsATrajectory) {
  VO_SKIP_WITHOUT_FIXTURES();
  const CommandResult info = RunVoBench("datasets info " + Quoted(Av2Root()));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_THAT(info.output, HasSubstr(std::string(kAv2Log) + ": 0 frames: no image folder val/" + kAv2Log +
                                     "/sensors/cameras/ring_front_center; its 2706 ego poses export as the camera's "
                                     "trajectory with `vo-bench convert --poses-only`"));
  EXPECT_THAT(info.output, Not(HasSubstr("0x0")));
  const CommandResult json = RunVoBench("datasets info " + Quoted(Av2Root()) + " --format json");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_THAT(nlohmann::json::parse(json.output)["sequences"][0]["no_frames"].get<std::string>(),
              HasSubstr("no image folder"));

  const CommandResult convert = RunVoBench("convert " + Quoted(Av2Root()) + " --out " + Quoted(work_ / "plain"));
  ASSERT_EQ(convert.exit_code, 0) << convert.output;
  EXPECT_THAT(convert.output, HasSubstr("vo-bench convert: " + std::string(kAv2Log) + ": 0 frames: no image folder"));
  EXPECT_THAT(convert.output, HasSubstr("wrote 1 sequences (0 frames) of argoverse2"));
  EXPECT_THAT(convert.output, HasSubstr("1 of them without frames (the reasons above)"));

  const fs::path poses = work_ / "poses";
  const CommandResult only =
      RunVoBench("convert " + Quoted(Av2Root()) + " --poses-only --out " + Quoted(poses));
  ASSERT_EQ(only.exit_code, 0) << only.output;
  EXPECT_THAT(only.output, HasSubstr("wrote 1 sequences (2706 frames, poses only) of argoverse2"));
  EXPECT_THAT(only.output, Not(HasSubstr("0 frames")));
  std::ifstream in(poses / "poses" / (std::string(kAv2Log) + ".txt"));
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) lines += line.empty() ? 0 : 1;
  EXPECT_EQ(lines, 2706u);
  EXPECT_FALSE(fs::exists(poses / "images"));
  std::ifstream manifest_in(poses / "manifest.json");
  const nlohmann::json manifest = nlohmann::json::parse(manifest_in);
  EXPECT_EQ(manifest["poses_only"], true);
  EXPECT_EQ(manifest["sequences"][0]["poses_form"], "kitti12");
  EXPECT_EQ(manifest["sequences"][0]["frames"], 2706);
  // 2706 poses over 15.95 s.
  EXPECT_NEAR(manifest["sequences"][0]["t_ns"].back().get<double>() - manifest["sequences"][0]["t_ns"][0].get<double>(),
              15.95e9, 0.01e9);

  // run: failed, with the reason, never a row of n/a.
  const fs::path db = work_ / "r.db";
  const CommandResult run = RunVoBench("run --dataset " + Quoted(Av2Root()) + " --method oracle --db " + Quoted(db));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr(std::string(kAv2Log) + ": failed (input: 0 frames: no image folder"));
}

// A path inside a dataset (a split or log folder) names the dataset folder.
TEST_F(NewUser, APathInsideADatasetNamesTheDatasetFolder) {
  VO_SKIP_WITHOUT_FIXTURES();
  const CommandResult split = RunVoBench("datasets info " + Quoted(Av2Root() / "val"));
  EXPECT_EQ(split.exit_code, 1);
  EXPECT_THAT(split.output, HasSubstr("no known dataset layout found"));
  EXPECT_THAT(split.output, HasSubstr("it is inside the argoverse2 dataset " + Av2Root().string() + ": pass that folder"));
  const CommandResult log = RunVoBench("validate " + Quoted(Av2Root() / "val" / kAv2Log));
  EXPECT_EQ(log.exit_code, 1);
  EXPECT_THAT(log.output, HasSubstr("it is inside the argoverse2 dataset " + Av2Root().string()));
  const CommandResult above = RunVoBench("datasets info " + Quoted(Av2Root().parent_path()));
  EXPECT_EQ(above.exit_code, 1);
  EXPECT_THAT(above.output, HasSubstr("its subfolder sensor holds a dataset (argoverse2): pass " + Av2Root().string()));
  const CommandResult clips = RunVoBench("datasets info " + Quoted(*sample_ / "clips"));
  EXPECT_EQ(clips.exit_code, 1);
  EXPECT_THAT(clips.output, HasSubstr("it is inside the gta dataset " + sample_->string()));
}

// Every file under `dir`, with its size and modification time.
std::string Listing(const fs::path& dir) {
  std::string out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    out += fs::relative(entry.path(), dir).string();
    if (entry.is_regular_file()) {
      out += " " + std::to_string(entry.file_size()) + " " +
             std::to_string(fs::last_write_time(entry.path()).time_since_epoch().count());
    }
    out += "\n";
  }
  return out;
}

// `datasets info` is a read-only look: the nuScenes index goes to the user's
// cache folder (XDG_CACHE_HOME), never into the dataset.
TEST_F(NewUser, DatasetsInfoWritesNothingIntoTheDataset) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path data = work_ / "lyft";
  fs::copy(FixturesDir() / "nuscenes" / "schema_examples" / "lyft_v1.01-train_tables", data);
  const std::string before = Listing(data);
  const fs::path cache = work_ / "xdg";
  const std::string env = "env XDG_CACHE_HOME=" + Quoted(cache) + " ";
  for (const char* command : {"datasets info", "validate", "datasets info --format json"}) {
    const CommandResult r = RunShell(env + VO_BENCH_EXECUTABLE + " " + command + " " + Quoted(data));
    EXPECT_NE(r.output.find("nuscenes"), std::string::npos) << command << ": " << r.output;
    EXPECT_EQ(Listing(data), before) << command << " wrote into the dataset";
  }
  std::size_t cached = 0;
  for (const auto& entry : fs::directory_iterator(cache / "vo-bench")) {
    cached += entry.path().filename().string().rfind("nuscenes-", 0) == 0 ? 1 : 0;
  }
  EXPECT_EQ(cached, 1u) << "the index is in the user's cache folder";
}

TEST_F(NewUser, DatasetsHelpSaysWhatEachSubcommandDoes) {
  const CommandResult help = RunVoBench("datasets --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.output, HasSubstr("subcommands:"));
  EXPECT_THAT(help.output, HasSubstr("  info   one row per sequence"));
  EXPECT_THAT(help.output, HasSubstr("  argoverse2  Argoverse 2 sensor logs"));
  EXPECT_THAT(help.output, HasSubstr("examples:"));
  EXPECT_THAT(help.output, HasSubstr("--poses-only"));
  const CommandResult bare = RunVoBench("datasets");
  EXPECT_EQ(bare.exit_code, 2);
  EXPECT_THAT(bare.output, HasSubstr("subcommands:"));
}

// eval output reaches a leaderboard: `import json` takes `eval --format
// json`, and `eval --db` stores a run with its segments and trajectories.
TEST_F(NewUser, EvalResultsReachTheLeaderboard) {
  VO_SKIP_WITHOUT_FIXTURES();
  const std::string gt = Quoted(FixturesDir() / "kitti" / "poses" / "00.txt");
  const std::string orb = Quoted(FixturesDir() / "kitti" / "estimates" / "00_orbslam2.txt");
  const fs::path json = work_ / "orb.json";
  const CommandResult eval = RunVoBench("eval " + gt + " " + orb + " --protocol kitti --format json --out " + Quoted(json));
  ASSERT_EQ(eval.exit_code, 0) << eval.output;
  const fs::path imported = work_ / "imported.db";
  const CommandResult missing_dataset = RunVoBench("import json " + Quoted(json) + " --method ORB-SLAM2 --db " + Quoted(imported));
  EXPECT_EQ(missing_dataset.exit_code, 1);
  EXPECT_THAT(missing_dataset.output, HasSubstr("names no dataset; expected --dataset NAME"));
  EXPECT_FALSE(fs::exists(imported));
  const CommandResult import =
      RunVoBench("import json " + Quoted(json) + " --method ORB-SLAM2 --dataset kitti --db " + Quoted(imported));
  ASSERT_EQ(import.exit_code, 0) << import.output;
  EXPECT_THAT(import.output, HasSubstr("1 sequences imported"));
  const CommandResult report = RunVoBench("report --db " + Quoted(imported) + " --sequences");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_THAT(report.output, HasSubstr("| ORB-SLAM2 | **0.70** | **0.25** | **7.79** |"));
  // Named like the GT file's sequence, as eval --db stores it.
  EXPECT_THAT(report.output, HasSubstr("| 00 | ok | 0.70 | 0.25 | 7.79 | 0.02 | 3283 |"));

  // eval --db: one estimate per GT file; the run keeps segments and trajectories.
  const fs::path db = work_ / "eval.db";
  const std::string sptam = Quoted(FixturesDir() / "kitti" / "estimates" / "00_sptam.txt");
  const CommandResult two = RunVoBench("eval " + gt + " " + orb + " " + sptam + " --db " + Quoted(db) + " --method ORB");
  EXPECT_EQ(two.exit_code, 2);
  EXPECT_THAT(two.output, HasSubstr("one estimate per eval --db"));
  const CommandResult no_method = RunVoBench("eval " + gt + " " + orb + " --db " + Quoted(db));
  EXPECT_EQ(no_method.exit_code, 2);
  EXPECT_THAT(no_method.output, HasSubstr("expected --method NAME"));
  EXPECT_FALSE(fs::exists(db));
  for (const auto& [method, estimate] : {std::pair{"ORB-SLAM2", orb}, std::pair{"S-PTAM", sptam}}) {
    const CommandResult r =
        RunVoBench("eval " + gt + " " + estimate + " --db " + Quoted(db) + " --method " + method + " --dataset kitti");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_THAT(r.output, HasSubstr("stored as run"));
  }
  // Pooled over the stored segments under the kitti protocol: the devkit's numbers.
  const CommandResult pooled = RunVoBench("report --db " + Quoted(db) + " --protocol kitti");
  ASSERT_EQ(pooled.exit_code, 0) << pooled.output;
  EXPECT_THAT(pooled.output, HasSubstr("| ORB-SLAM2 | **0.70** | **0.25** | **7.79** |"));
  EXPECT_THAT(pooled.output, HasSubstr("| S-PTAM | 1.49 | 0.56 | 9.22 |"));
  const fs::path html = work_ / "r.html";
  const CommandResult page = RunVoBench("report --db " + Quoted(db) + " --out " + Quoted(html));
  ASSERT_EQ(page.exit_code, 0) << page.output;
  std::ifstream in(html);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_THAT(text.str(), HasSubstr("<svg"));
  EXPECT_THAT(text.str(), Not(HasSubstr("no stored trajectories to plot")));
}

// The plain layout `convert` writes is a dataset every command reads back.
TEST_F(NewUser, ThePlainLayoutIsADataset) {
  const fs::path plain = work_ / "plain";
  ASSERT_EQ(RunVoBench("convert " + Sample() + " --out " + Quoted(plain)).exit_code, 0);
  const CommandResult source = RunVoBench("datasets info " + Sample() + " --format json");
  const CommandResult copy = RunVoBench("datasets info " + Quoted(plain) + " --format json");
  ASSERT_EQ(copy.exit_code, 0) << copy.output;
  const nlohmann::json a = nlohmann::json::parse(source.output), b = nlohmann::json::parse(copy.output);
  EXPECT_EQ(b["dataset"], "plain");
  EXPECT_EQ(b["totals"]["frames"], a["totals"]["frames"]);
  EXPECT_NEAR(b["totals"]["gt_path_length_m"].get<double>(), a["totals"]["gt_path_length_m"].get<double>(), 1e-6);
  for (std::size_t i = 0; i < a["sequences"].size(); ++i) {
    EXPECT_EQ(b["sequences"][i]["id"], a["sequences"][i]["id"]);
    EXPECT_EQ(b["sequences"][i]["camera"], a["sequences"][i]["camera"]);
    EXPECT_EQ(b["sequences"][i]["tags"], a["sequences"][i]["tags"]);
  }
  const CommandResult validate = RunVoBench("validate " + Quoted(plain));
  EXPECT_EQ(validate.exit_code, 0) << validate.output;
  EXPECT_THAT(validate.output, HasSubstr("OK plain: 2 sequences checked"));
  const fs::path db = work_ / "r.db";
  const CommandResult run = RunVoBench("run --dataset " + Quoted(plain) + " --method oracle --db " + Quoted(db));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("2 scored, 0 failed"));
  // A run on the copy counts for the source dataset.
  const CommandResult report = RunVoBench("report --db " + Quoted(db) + " --format json");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_THAT(report.output, HasSubstr("\"dataset\": \"gta\""));
  // And a copy of the copy.
  ASSERT_EQ(RunVoBench("convert " + Quoted(plain) + " --out " + Quoted(work_ / "again")).exit_code, 0);
  const CommandResult again = RunVoBench("datasets info " + Quoted(work_ / "again") + " --format json");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_EQ(nlohmann::json::parse(again.output)["totals"]["frames"], a["totals"]["frames"]);
}

// TartanVO's KITTI output is in NED axes: read as camera axes its t_err is
// meaningless and said to be; --est-axes ned converts it.
TEST_F(NewUser, EstimateAxesAreAnOptionAndAMismatchIsWarned) {
  VO_SKIP_WITHOUT_FIXTURES();
  const std::string gt = Quoted(FixturesDir() / "kitti" / "poses" / "10.txt");
  const std::string tartan = Quoted(FixturesDir() / "kitti" / "estimates" / "10_tartanvo_tum.txt");
  const CommandResult rdf = RunVoBench("eval " + gt + " " + tartan + " --align sim3 --format json");
  ASSERT_EQ(rdf.exit_code, 0) << rdf.output;
  EXPECT_THAT(rdf.output, HasSubstr("vo-bench eval: warning: 10_tartanvo_tum: the estimate moves mostly along its x axis"));
  EXPECT_THAT(rdf.output, HasSubstr("expected its axes as --est-axes (or \"axes\" in a predictions manifest): ned or flu "
                                    "would make them agree"));
  const CommandResult ned = RunVoBench("eval " + gt + " " + tartan + " --align sim3 --est-axes NED --format json");
  ASSERT_EQ(ned.exit_code, 0) << ned.output;
  EXPECT_THAT(ned.output, Not(HasSubstr("vo-bench eval: warning")));
  const nlohmann::json j = nlohmann::json::parse(ned.output);
  EXPECT_EQ(j["sequences"][0]["axes"]["estimate"], "ned");
  EXPECT_TRUE(j["sequences"][0]["warnings"].empty());
  // Sim(3) ATE does not see the axes (the rotation absorbs them); t_err does.
  const std::string rdf_json = rdf.output.substr(rdf.output.find('{'));
  const nlohmann::json wrong = nlohmann::json::parse(rdf_json);
  EXPECT_NEAR(wrong["sequences"][0]["ate"].get<double>(), j["sequences"][0]["ate"].get<double>(), 1e-6);
  EXPECT_GT(wrong["sequences"][0]["t_err"].get<double>(), 5 * j["sequences"][0]["t_err"].get<double>());
  const CommandResult bad = RunVoBench("eval " + gt + " " + tartan + " --est-axes nde");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr("--est-axes nde: unknown axes; expected rdf, ned, flu or enu; did you mean 'ned'?"));
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// `report --out` takes its format from the extension and refuses one that
// names none.
TEST_F(NewUser, ReportOutExtensionNamesTheFormatOrIsRefused) {
  const fs::path db = work_ / "r.db";
  ASSERT_EQ(RunVoBench("run --dataset " + Sample() + " --method oracle --db " + Quoted(db)).exit_code, 0);
  const CommandResult pdf = RunVoBench("report --db " + Quoted(db) + " --out " + Quoted(work_ / "x.pdf"));
  EXPECT_EQ(pdf.exit_code, 2);
  EXPECT_THAT(pdf.output, HasSubstr("x.pdf: vo-bench writes md, tex, html, csv or json reports"));
  EXPECT_THAT(pdf.output, HasSubstr("for a PDF, write .tex and run pdflatex"));
  EXPECT_FALSE(fs::exists(work_ / "x.pdf"));
  const CommandResult clash = RunVoBench("report --db " + Quoted(db) + " --format tex --out " + Quoted(work_ / "x.html"));
  EXPECT_EQ(clash.exit_code, 2);
  EXPECT_THAT(clash.output, HasSubstr("expected them to agree"));
  EXPECT_FALSE(fs::exists(work_ / "x.html"));
  for (const char* name : {"x.tex", "x.MD", "x.json"}) {
    const CommandResult r = RunVoBench("report --db " + Quoted(db) + " --out " + Quoted(work_ / name));
    ASSERT_EQ(r.exit_code, 0) << name << ": " << r.output;
  }
  EXPECT_THAT(Slurp(work_ / "x.tex"), HasSubstr("\\begin{tabular}"));
  EXPECT_THAT(Slurp(work_ / "x.MD"), HasSubstr("## Leaderboard"));
  EXPECT_NO_THROW(nlohmann::json::parse(Slurp(work_ / "x.json")));
}

// The report fixes of issue 11 on imported results: bold decided on the
// printed value, one line per small-sample count, no "Segments 0" for files
// without segments, LaTeX headers with units and provenance as comments, a
// per-sequence distribution for results that have no trajectories.
TEST_F(NewUser, ReportsOfImportedResults) {
  const fs::path db = work_ / "r.db";
  std::string a = "sequence,t_err,r_err,ate,s_err,tag.weather\n", b = a;
  const char* weather[] = {"rain", "rain", "fog", "fog", "snow", "snow"};
  for (int i = 0; i < 6; ++i) {
    a += "s" + std::to_string(i) + ",5.0,2.0,0.171,0.1," + weather[i] + "\n";
    b += "s" + std::to_string(i) + ",6.0,2.5,0.174,0.1," + weather[i] + "\n";
  }
  WriteFile(work_ / "a.csv", a);
  WriteFile(work_ / "b.csv", b);
  ASSERT_EQ(RunVoBench("import csv " + Quoted(work_ / "a.csv") + " --method A --dataset gta --db " + Quoted(db)).exit_code, 0);
  ASSERT_EQ(RunVoBench("import csv " + Quoted(work_ / "b.csv") + " --method B --dataset gta --db " + Quoted(db)).exit_code, 0);

  const CommandResult md = RunVoBench("report --db " + Quoted(db) + " --by weather --sequences");
  ASSERT_EQ(md.exit_code, 0) << md.output;
  // 0.171 and 0.174 both print 0.17: both bold.
  EXPECT_THAT(md.output, HasSubstr("| A | **5.00** | **2.00** | **0.17** | **0.10** |"));
  EXPECT_THAT(md.output, HasSubstr("| B | 6.00 | 2.50 | **0.17** | **0.10** |"));
  EXPECT_THAT(md.output, HasSubstr("- 'fog', 'rain' and 'snow' are on only 2 sequence(s) each: a small sample"));
  EXPECT_EQ(md.output.find("is on only"), std::string::npos);
  EXPECT_THAT(md.output, HasSubstr("| s0 | ok | 5.00 | 2.00 | 0.17 | 0.10 | n/a |"));
  EXPECT_THAT(md.output, Not(HasSubstr("| 0 |")));

  const CommandResult tex = RunVoBench("report --db " + Quoted(db) + " --format tex");
  ASSERT_EQ(tex.exit_code, 0) << tex.output;
  EXPECT_THAT(tex.output, HasSubstr("$t_{err}$ [\\%] & $r_{err}$ [$^\\circ$/100\\,m] & ATE [m] & $s_{err}$"));
  EXPECT_THAT(tex.output, HasSubstr("\n% provenance: vo-bench "));
  EXPECT_THAT(tex.output, Not(HasSubstr("Provenance: ")));
  // Every non-comment line after the last table is part of the fragment: no run lines typeset.
  EXPECT_THAT(tex.output, Not(HasSubstr("\nrun 1 (A on gta)")));

  const fs::path html = work_ / "r.html";
  ASSERT_EQ(RunVoBench("report --db " + Quoted(db) + " --out " + Quoted(html)).exit_code, 0);
  const std::string page = Slurp(html);
  EXPECT_THAT(page, HasSubstr("<h2 id=\"distributions\">Per-sequence distributions</h2>"));
  EXPECT_THAT(page, HasSubstr("GTA: ATE [m] per sequence"));
  EXPECT_THAT(page, HasSubstr(">n=6</text>"));
}

// Trajectory plots: the ATE in the title, the ground truth on top of a
// perfect estimate, and a capped selection that covers every condition.
TEST_F(NewUser, TrajectoryPlotsSayTheirAteShowTheGroundTruthAndCoverEveryCondition) {
  const fs::path sample = work_ / "sample";
  ASSERT_EQ(RunVoBench("synth --out " + Quoted(sample) + " --clips 2 --frames 6 --size 96x64 --conditions day,night")
                .exit_code,
            0);
  const fs::path db = work_ / "r.db";
  ASSERT_EQ(RunVoBench("run --dataset " + Quoted(sample) + " --method oracle --db " + Quoted(db)).exit_code, 0);
  const fs::path html = work_ / "r.html";
  const CommandResult r = RunVoBench("report --db " + Quoted(db) + " --max-plots 2 --out " + Quoted(html));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string page = Slurp(html);
  // The first two by id are both day clips; covering the conditions takes one of each.
  EXPECT_THAT(page, HasSubstr("GTA synth_day_00 (top-down, day)"));
  EXPECT_THAT(page, HasSubstr("GTA synth_night_00 (top-down, night)"));
  EXPECT_THAT(page, Not(HasSubstr("GTA synth_day_01 (top-down")));
  EXPECT_THAT(page, HasSubstr("taken in turn from each of the 2 conditions (2 shown"));
  EXPECT_THAT(page, HasSubstr(">ATE oracle 0.00 m</text>"));
  // In each figure the ground truth (#111, dashed) is drawn after the estimate.
  const std::size_t figure = page.find("GTA synth_day_00 (top-down, day)</title>");
  ASSERT_NE(figure, std::string::npos);
  const std::size_t estimate = page.find("<polyline fill=\"none\" stroke=\"#1f77b4\"", figure);
  const std::size_t truth = page.find("<polyline fill=\"none\" stroke=\"#111\"", figure);
  ASSERT_NE(estimate, std::string::npos);
  ASSERT_NE(truth, std::string::npos);
  EXPECT_LT(estimate, truth);
}

}  // namespace
}  // namespace vo::testing
