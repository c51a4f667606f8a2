// The results store shared by several `vo-bench run` processes (SQLite and
// PostgreSQL), `vo-bench submit` without a cluster (fake sbatch and squeue
// in PATH: bad input, what the scripts do when run by hand, the merge job's
// record of failed shards) and `vo-bench status`.
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "benchmark/results_store.h"
#include "tests/cli/cli_runner.h"
#include "tests/cli/test_methods.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"
#include "tests/support/store_locations.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::Quoted;
using testing::RunShell;
using testing::RunVoBench;

const std::string kVoBench = VO_BENCH_EXECUTABLE;

fs::path MakeKittiDataset(std::size_t sequences, std::size_t frames) {
  return testing::MakeGeneratedKittiDataset("store_cli_kitti", std::vector<std::size_t>(sequences, frames), 1);
}

// Three more built-in methods with their own names and noise, beside the
// shipped oracle: different methods writing one store.
void WriteOracleMethods(const fs::path& dir) {
  std::ofstream(dir / "oracle_noisy.json") << R"({"name": "oracle_noisy", "kind": "builtin", "builtin": "oracle",
      "translation": "metric", "intrinsics": "none", "images": "paths",
      "options": {"seed": 3, "translation_sigma": 0.02, "rotation_sigma": 0.001}})";
  std::ofstream(dir / "oracle_drift.json") << R"({"name": "oracle_drift", "kind": "builtin", "builtin": "oracle",
      "translation": "metric", "intrinsics": "none", "images": "paths", "options": {"yaw_drift": 0.0003}})";
}

std::string Env(const fs::path& methods) { return "VO_BENCH_METHODS_PATH=" + Quoted(methods) + " "; }

// Runs each command line in the background at once; waits for all; prints
// "exit=" with each status, then their outputs.
testing::CommandResult RunAtOnce(const std::vector<std::string>& commands, const fs::path& dir) {
  std::string script = "pids=''; ";
  for (std::size_t i = 0; i < commands.size(); ++i) {
    script += commands[i] + " > " + Quoted(dir / ("out" + std::to_string(i) + ".txt")) + " 2>&1 & pids=\"$pids $!\"; ";
  }
  script += "for p in $pids; do wait $p; echo exit=$?; done; cat " + Quoted(dir) + "/out*.txt";
  return RunShell(script);
}

// The ok sequences of every run in a store: method -> sequence -> record.
std::map<std::string, std::map<std::string, SequenceRecord>> ByMethod(const std::string& location) {
  ResultsStore store(location);
  std::map<std::string, std::map<std::string, SequenceRecord>> out;
  for (const RunRecord& r : store.Runs()) {
    for (const SequenceRecord& s : store.Sequences(r.id)) {
      EXPECT_TRUE(out[r.method].emplace(s.sequence_id, s).second) << r.method << " " << s.sequence_id << " twice";
    }
  }
  return out;
}

void ExpectSameNumbers(const std::map<std::string, std::map<std::string, SequenceRecord>>& got,
                       const std::map<std::string, std::map<std::string, SequenceRecord>>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (const auto& [method, sequences] : expected) {
    ASSERT_TRUE(got.count(method)) << method;
    ASSERT_EQ(got.at(method).size(), sequences.size()) << method;
    for (const auto& [id, e] : sequences) {
      const SequenceRecord& g = got.at(method).at(id);
      EXPECT_EQ(g.status, SequenceStatus::kOk) << method << " " << id << ": " << g.reason;
      for (const MetricDefinition& m : MetricDefinitions()) {
        EXPECT_EQ(g.scores.*(m.field), e.scores.*(m.field)) << method << " " << id << " " << m.name;
      }
      EXPECT_EQ(g.frames, e.frames);
    }
  }
}

// Each method alone into its own SQLite store: the numbers a shared store
// must hold.
std::map<std::string, std::map<std::string, SequenceRecord>> References(const fs::path& root, const fs::path& dir,
                                                                       const std::vector<std::string>& methods) {
  std::map<std::string, std::map<std::string, SequenceRecord>> out;
  for (const std::string& m : methods) {
    const fs::path db = dir / ("ref_" + m + ".db");
    const testing::CommandResult r =
        RunShell(Env(dir) + kVoBench + " run --dataset " + Quoted(root) + " --method " + m + " --db " + Quoted(db));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    for (auto& [method, sequences] : ByMethod(db.string())) out[method] = sequences;
  }
  return out;
}

TEST(StoreCommands, FourRunsOfDifferentMethodsWriteOneSqliteFileAtOnce) {
  // KITTI odometry: 00-10 carry GT.
  const fs::path root = MakeKittiDataset(11, 80);
  const fs::path dir = testing::MakeTempDir("store_cli_sqlite");
  WriteOracleMethods(dir);
  testing::WriteSlowPythonMethod(dir, 0.0, "steady");
  const std::vector<std::string> methods = {"oracle", "oracle_noisy", "oracle_drift", "steady"};
  const fs::path db = dir / "shared.db";
  std::vector<std::string> commands;
  for (const std::string& m : methods) {
    commands.push_back(Env(dir) + kVoBench + " run --dataset " + Quoted(root) + " --method " + m + " --jobs 2 --db " +
                       Quoted(db));
  }
  const testing::CommandResult r = RunAtOnce(commands, dir);
  EXPECT_EQ(r.output.find("exit=0\nexit=0\nexit=0\nexit=0\n"), 0u) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("locked")));
  EXPECT_THAT(r.output, Not(HasSubstr("busy")));
  {
    ResultsStore store(db.string());
    ASSERT_EQ(store.Runs().size(), 4u);
    for (const RunRecord& run : store.Runs()) {
      EXPECT_EQ(run.status, "finished") << run.method;
      EXPECT_EQ(store.Sequences(run.id).size(), 11u) << run.method;
      EXPECT_EQ(store.SegmentsOfRun(run.id).size(), 0u);  // 80 frames: shorter than a segment
      EXPECT_EQ(store.LoadTrajectory(run.id, "10", "estimate").size(), 80u) << run.method;
    }
  }
  ExpectSameNumbers(ByMethod(db.string()), References(root, dir, methods));
}

// Four writers into one PostgreSQL database, one of them killed with
// SIGKILL mid-run and resumed; then reports and status read the database.
TEST(StoreCommands, PostgresFourWritersKillNineResumeAndReports) {
  VO_SKIP_WITHOUT_POSTGRES();
  const std::string url = testing::FreshPostgresDatabase("cli_writers");
  ASSERT_FALSE(url.empty());
  const fs::path root = MakeKittiDataset(8, 30);
  const fs::path dir = testing::MakeTempDir("store_cli_pg");
  WriteOracleMethods(dir);
  testing::WriteSlowPythonMethod(dir, 0.05, "slow");
  const std::vector<std::string> methods = {"oracle", "oracle_noisy", "oracle_drift", "slow"};
  std::vector<std::string> commands;
  for (const std::string& m : methods) {
    const std::string run = Env(dir) + kVoBench + " run --dataset " + Quoted(root) + " --method " + m + " --db '" +
                            url + "' --log " + Quoted(dir / (m + ".log"));
    if (m != "slow") {
      commands.push_back(run);
      continue;
    }
    // 8 sequences x 30 frames x 50 ms: ~12 s; killed once its first sequence
    // is stored, whatever the machine's load.
    commands.push_back("{ " + run + " > " + Quoted(dir / "slow.txt") + " 2>&1 & pid=$!; for i in $(seq 600); do grep -q '^\\[1/8\\]' " +
                       Quoted(dir / "slow.txt") + " && break; sleep 0.05; done; kill -KILL $pid; wait $pid; echo killed=$?; }");
  }
  const testing::CommandResult r = RunAtOnce(commands, dir);
  EXPECT_EQ(r.output.find("exit=0\nexit=0\nexit=0\nexit=0\n"), 0u) << r.output;
  EXPECT_THAT(r.output, HasSubstr("killed=137"));
  std::size_t stored_before = 0;
  {
    ResultsStore store(url);
    for (const RunRecord& run : store.Runs()) {
      if (run.method != "slow") continue;
      EXPECT_EQ(run.status, "running");  // never finished
      stored_before = store.Sequences(run.id).size();
    }
  }
  EXPECT_GE(stored_before, 1u);
  EXPECT_LT(stored_before, 8u);
  const testing::CommandResult resumed = RunShell(Env(dir) + kVoBench + " run --dataset " + Quoted(root) +
                                                  " --method slow --resume --db '" + url + "'");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(std::to_string(stored_before) + " resumed of 8"));
  {
    ResultsStore store(url);
    ASSERT_EQ(store.Runs().size(), 4u);
    for (const RunRecord& run : store.Runs()) EXPECT_EQ(run.status, "finished") << run.method;
  }
  ExpectSameNumbers(ByMethod(url), References(root, dir, methods));

  const testing::CommandResult report = RunVoBench("report --db '" + url + "' --format json");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  for (const std::string& m : methods) EXPECT_THAT(report.output, HasSubstr("\"" + m + "\""));
  const testing::CommandResult html = RunVoBench("report --db '" + url + "' --out " + Quoted(dir / "r.html"));
  ASSERT_EQ(html.exit_code, 0) << html.output;
  EXPECT_GT(fs::file_size(dir / "r.html"), 1000u);
  const testing::CommandResult status = RunVoBench("status --db '" + url + "'");
  ASSERT_EQ(status.exit_code, 0) << status.output;
  EXPECT_THAT(status.output, HasSubstr("4 run(s) in " + url));
}

TEST(StoreCommands, PostgresBadUrlsAreOneLineWithoutCredentialsAndWriteNothing) {
  const fs::path root = MakeKittiDataset(1, 20);
  for (const std::string& url : {std::string("postgresql://ann:hunter2-secret@127.0.0.1:1/vobench"),
                                std::string("postgresql://ann@127.0.0.1:1/vobench?password=hunter2-secret")}) {
    const testing::CommandResult r =
        RunVoBench("run --dataset " + Quoted(root) + " --method oracle --db '" + url + "'");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr("cannot connect to the results store"));
    EXPECT_THAT(r.output, HasSubstr("Connection refused"));
    EXPECT_THAT(r.output, Not(HasSubstr("hunter2")));
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    const testing::CommandResult report = RunVoBench("report --db '" + url + "'");
    EXPECT_EQ(report.exit_code, 1);
    EXPECT_THAT(report.output, Not(HasSubstr("hunter2")));
  }
  if (!testing::PostgresTestUrl().empty()) {
    const std::string good = testing::PostgresTestUrl();
    const std::string wrong = good.substr(0, good.find('@')) + ":hunter2-secret@" + good.substr(good.find('@') + 1);
    const testing::CommandResult r =
        RunVoBench("run --dataset " + Quoted(root) + " --method oracle --db '" + wrong + "'");
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr("password authentication failed"));
    EXPECT_THAT(r.output, Not(HasSubstr("hunter2")));
  }
}

// Fake Slurm commands in a folder put first in PATH.
fs::path FakeSlurm(const std::string& sbatch_body) {
  const fs::path bin = testing::MakeTempDir("store_cli_fake_slurm");
  std::ofstream(bin / "sbatch") << "#!/bin/sh\necho \"$@\" >> \"$0.args\"\nn=$(wc -l < \"$0.args\")\n" << sbatch_body;
  std::ofstream(bin / "scancel") << "#!/bin/sh\necho \"$@\" >> \"$0.args\"\n";
  std::ofstream(bin / "squeue") << "#!/bin/sh\necho 'squeue: error: Unable to contact slurm controller' >&2\nexit 1\n";
  for (const char* tool : {"sbatch", "scancel", "squeue"}) {
    fs::permissions(bin / tool, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  }
  return bin;
}
constexpr const char* kAccepting = "echo $((100 + n))\n";
constexpr const char* kRefusing =
    "echo 'sbatch: error: Batch job submission failed: Invalid partition name specified' >&2\nexit 1\n";

std::string Submit(const fs::path& bin, const fs::path& methods, const std::string& arguments) {
  return "PATH=" + Quoted(bin) + ":/usr/bin:/bin " + Env(methods) + kVoBench + " submit --scheduler slurm " + arguments;
}

std::string ReadText(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(SubmitCommand, MissingOrRefusingSbatchIsOneLineAndLeavesNothingBehind) {
  const fs::path root = MakeKittiDataset(3, 20);
  const fs::path dir = testing::MakeTempDir("submit_cli_bad");
  const fs::path db = dir / "target.db";
  const std::string run = " --tasks 2 -- --dataset " + Quoted(root) + " --method oracle --db " + Quoted(db);

  const fs::path empty = testing::MakeTempDir("submit_cli_no_path");
  const testing::CommandResult missing =
      RunShell("PATH=" + Quoted(empty) + " " + kVoBench + " submit --scheduler slurm" + run);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_EQ(missing.output, "vo-bench submit: error: sbatch not found in PATH: `vo-bench submit --scheduler slurm` "
                            "needs Slurm's client commands (Debian: slurm-client) on this machine\n");
  EXPECT_FALSE(fs::exists(db));
  EXPECT_FALSE(fs::exists(dir / "target.slurm"));

  const testing::CommandResult refused = RunShell(Submit(FakeSlurm(kRefusing), dir, run));
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_EQ(refused.output, "vo-bench submit: error: sbatch refused the job array: sbatch: error: Batch job submission "
                            "failed: Invalid partition name specified\n");
  EXPECT_FALSE(fs::exists(db));
  EXPECT_FALSE(fs::exists(dir / "target.slurm"));

  // An earlier submission's scripts and record survive a refused one.
  const fs::path accepting = FakeSlurm(kAccepting);
  const testing::CommandResult ok = RunShell(Submit(accepting, dir, run));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("submission 1: Slurm job array 101"));
  EXPECT_THAT(ok.output, HasSubstr("merge job 102"));
  EXPECT_THAT(ReadText(accepting / "sbatch.args"), HasSubstr("--dependency=afterany:101"));
  const std::string script = ReadText(dir / "target.slurm" / "shards.sbatch");
  const testing::CommandResult refused_again = RunShell(Submit(FakeSlurm(kRefusing), dir, run + " --seed 5"));
  EXPECT_EQ(refused_again.exit_code, 1);
  EXPECT_EQ(ReadText(dir / "target.slurm" / "shards.sbatch"), script);
  {
    ResultsStore store(db.string());
    ASSERT_EQ(store.Submissions().size(), 1u);
    EXPECT_EQ(store.Submissions()[0].array_job, "101");
  }

  // The merge job refused: the array already queued is cancelled.
  const fs::path half = FakeSlurm("if [ \"$n\" -eq 1 ]; then echo 301; exit 0; fi\n" + std::string(kRefusing));
  const testing::CommandResult merge_refused = RunShell(Submit(half, dir, run));
  EXPECT_EQ(merge_refused.exit_code, 1);
  EXPECT_THAT(merge_refused.output, HasSubstr("sbatch refused the merge job: sbatch: error: Batch job submission failed"));
  EXPECT_THAT(merge_refused.output, HasSubstr("the job array 301 was cancelled"));
  EXPECT_EQ(ReadText(half / "scancel.args"), "301\n");

  // A password in the target URL would be written into the scripts.
  const testing::CommandResult password = RunShell(
      Submit(accepting, dir, " --tasks 2 -- --dataset " + Quoted(root) + " --method oracle --db postgresql://a:pw-x@h/d"));
  EXPECT_EQ(password.exit_code, 1);
  EXPECT_THAT(password.output, HasSubstr("postgresql://a:***@h/d: the batch scripts would keep this password"));
  EXPECT_THAT(password.output, Not(HasSubstr("pw-x")));

  for (const std::string& bad : {std::string(" --tasks 2 -- --dataset ") + Quoted(root) + " --method oracle --shard 0/2",
                                 std::string(" --tasks 2 -- --dataset ") + Quoted(root) + " --method oracle --resume",
                                 std::string(" --tasks 2 -- --dataset ") + Quoted(dir / "nope") + " --method oracle",
                                 std::string(" --tasks 0 -- --dataset ") + Quoted(root) + " --method oracle",
                                 std::string(" --tasks 2 --sbatch-arg=--array=0-9 -- --dataset ") + Quoted(root) +
                                     " --method oracle"}) {
    const testing::CommandResult r = RunShell(Submit(accepting, dir, bad + " --db " + Quoted(dir / "other.db")));
    EXPECT_EQ(r.exit_code, 1) << bad << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(dir / "other.db")) << bad;
    EXPECT_FALSE(fs::exists(dir / "other.slurm")) << bad;
  }
}

// The scripts `vo-bench submit` writes, run by hand the way Slurm runs them
// (SLURM_ARRAY_TASK_ID set): the shards and the merge give the numbers of
// one single-process run; the merge job records shards that never ran as
// failed, and `vo-bench status` shows each shard's state.
TEST(SubmitCommand, ScriptsDoWhatTheTasksDoAndTheMergeMarksFailedShards) {
  const fs::path root = MakeKittiDataset(7, 40);
  const fs::path dir = testing::MakeTempDir("submit_cli_scripts");
  WriteOracleMethods(dir);
  const fs::path bin = FakeSlurm(kAccepting);
  const fs::path db = dir / "target.db";
  const testing::CommandResult submitted = RunShell(
      Submit(bin, dir, "--tasks 3 --sbatch-arg=--partition=gpu --merge-sbatch-arg=--time=00:10:00 -- --dataset " +
                           Quoted(root) + " --method oracle_noisy --db " + Quoted(db)));
  ASSERT_EQ(submitted.exit_code, 0) << submitted.output;
  const fs::path sub = dir / "target.slurm";
  const std::string shards = ReadText(sub / "shards.sbatch");
  EXPECT_THAT(shards, HasSubstr("#SBATCH --array=0-2\n"));
  EXPECT_THAT(shards, HasSubstr("#SBATCH --requeue\n"));
  EXPECT_THAT(shards, HasSubstr("#SBATCH --partition=gpu\n"));
  EXPECT_THAT(shards, HasSubstr("export VO_BENCH_METHODS_PATH="));
  EXPECT_THAT(ReadText(sub / "merge.sbatch"), HasSubstr("#SBATCH --time=00:10:00\n"));
  EXPECT_THAT(ReadText(sub / "merge.sbatch"), HasSubstr("merge --submission 1 "));

  const std::string path = "PATH=" + Quoted(bin) + ":/usr/bin:/bin ";
  const testing::CommandResult pending = RunShell(path + kVoBench + " status --db " + Quoted(db));
  ASSERT_EQ(pending.exit_code, 0) << pending.output;
  EXPECT_THAT(pending.output, HasSubstr("3 pending, 0 running, 0 done, 0 failed"));
  EXPECT_THAT(pending.output, HasSubstr("squeue not available"));

  // Shards 0 and 2 run; shard 1 never does.
  for (const char* shard : {"0", "2"}) {
    const testing::CommandResult r =
        RunShell("env -u VO_BENCH_METHODS_PATH SLURM_ARRAY_TASK_ID=" + std::string(shard) + " /bin/bash " +
                 Quoted(sub / "shards.sbatch"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const testing::CommandResult merged = RunShell("/bin/bash " + Quoted(sub / "merge.sbatch"));
  ASSERT_EQ(merged.exit_code, 0) << merged.output;
  EXPECT_THAT(merged.output, HasSubstr("submission 1: 2 of 3 shards done, 1 failed"));
  const testing::CommandResult after = RunShell(path + kVoBench + " status --db " + Quoted(db));
  EXPECT_THAT(after.output, HasSubstr("0 pending, 0 running, 2 done, 1 failed"));
  EXPECT_THAT(after.output, HasSubstr("no shard store"));

  // The missing shard runs (a re-submission would run it), the merge
  // completes the target, and shards merged before are not copied again.
  ASSERT_EQ(RunShell("SLURM_ARRAY_TASK_ID=1 /bin/bash " + Quoted(sub / "shards.sbatch")).exit_code, 0);
  const testing::CommandResult again = RunShell("SLURM_ARRAY_TASK_ID=0 /bin/bash " + Quoted(sub / "shards.sbatch"));
  EXPECT_THAT(again.output, HasSubstr("is finished: 3 sequence(s) already stored"));
  EXPECT_THAT(again.output, HasSubstr("0 scored, 0 failed, 3 resumed of 3"));
  const testing::CommandResult remerged = RunShell("/bin/bash " + Quoted(sub / "merge.sbatch"));
  EXPECT_THAT(remerged.output, HasSubstr("3 of 3 shards done"));
  EXPECT_THAT(remerged.output, HasSubstr("shard 0: done: 0 new run(s), 0 sequence(s) copied"));
  EXPECT_THAT(RunShell(path + kVoBench + " status --db " + Quoted(db)).output, HasSubstr("3 done, 0 failed"));
  {
    ResultsStore store(db.string());
    ASSERT_EQ(store.Runs().size(), 3u);
    std::set<std::string> shards_seen;
    for (const RunRecord& r : store.Runs()) shards_seen.insert(r.shard);
    EXPECT_EQ(shards_seen, (std::set<std::string>{"0/3", "1/3", "2/3"}));
  }
  ExpectSameNumbers(ByMethod(db.string()), References(root, dir, {"oracle_noisy"}));
}

}  // namespace
}  // namespace vo
