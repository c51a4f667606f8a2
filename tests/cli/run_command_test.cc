#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "benchmark/results_store.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/cli/cli_runner.h"
#include "tests/cli/test_methods.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunVoBench;

using testing::Quoted;

fs::path MakeKittiDataset(std::size_t sequences, std::size_t frames) {
  return testing::MakeGeneratedKittiDataset("run_cli_kitti", std::vector<std::size_t>(sequences, frames), 1);
}

TEST(RunCommand, OracleOverAKittiLayoutStoresAndSummarises) {
  const fs::path root = MakeKittiDataset(2, 200);
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult r = RunVoBench("run --dataset " + Quoted(root) + " --method oracle --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 scored, 0 failed"));
  EXPECT_THAT(r.output, HasSubstr("mean"));
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].method, "oracle");
  EXPECT_EQ(store.Sequences(store.Runs()[0].id).size(), 2u);
}

// --trials 3: three runs, seeds 1..3 reach the oracle as its option seed
// (different noise, different ATE), one trial group; --rpe-* is stored with
// every sequence; the report shows the trials.
TEST(RunCommand, TrialsRunTheConfigurationWithSuccessiveSeedsAndRpeOptionsAreStored) {
  const fs::path root = MakeKittiDataset(1, 300);
  const fs::path db = testing::MakeTempDir("run_cli_trials") / "t.db";
  const testing::CommandResult r =
      RunVoBench("run --dataset " + Quoted(root) + " --method oracle --method-option translation_sigma=0.02 --trials 3 "
                 "--rpe-delta 5 --rpe-unit m --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("trial 3 of 3, seed 3"));
  {
    ResultsStore store(db);
    const std::vector<RunRecord> runs = store.Runs();
    ASSERT_EQ(runs.size(), 3u);
    std::set<double> ates;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(runs[k].options["method_options"]["seed"], k + 1);
      EXPECT_EQ(runs[k].options["seed"], k + 1);
      EXPECT_EQ(runs[k].trial_key, runs[0].trial_key);
      EXPECT_NE(runs[k].config_key, runs[(k + 1) % 3].config_key);
      EXPECT_EQ(runs[k].options["rpe"]["unit"], "m");
      const SequenceRecord s = store.Sequences(runs[k].id).at(0);
      ASSERT_TRUE(s.rpe.has_value());
      EXPECT_EQ(s.rpe->options.delta, 5);
      EXPECT_EQ(s.rpe->options.unit, RpeUnit::kMeters);
      EXPECT_EQ(*s.scores.rpe_trans, s.rpe->translation_m.rmse);
      ates.insert(*s.scores.ate);
    }
    EXPECT_EQ(ates.size(), 3u);  // each seed drew its own noise
  }
  const testing::CommandResult report = RunVoBench("report --db " + Quoted(db) + " --format md");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_THAT(report.output, HasSubstr("## Repeated trials"));
  EXPECT_THAT(report.output, HasSubstr("delta 5 (m), consecutive pairs from GT"));

  const testing::CommandResult conflict =
      RunVoBench("run --dataset " + Quoted(root) + " --method oracle --method-option seed=4 --trials 2 --db " + Quoted(db));
  EXPECT_EQ(conflict.exit_code, 2);
  EXPECT_THAT(conflict.output, HasSubstr("--trials 2: sets the method option seed"));
  const testing::CommandResult zero = RunVoBench("run --dataset " + Quoted(root) + " --method oracle --trials 0 --db " + Quoted(db));
  // A count out of its bounds is bad input (exit 1), as --jobs and --snippet (cli/arguments.h AddCount).
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_THAT(zero.output, HasSubstr("--trials 0: expected 1..10000"));
  const testing::CommandResult unit =
      RunVoBench("run --dataset " + Quoted(root) + " --method oracle --rpe-unit meter --db " + Quoted(db));
  EXPECT_EQ(unit.exit_code, 2);
  EXPECT_THAT(unit.output, HasSubstr("--rpe-unit meter: unknown unit"));
}

TEST(RunCommand, MethodOptionsOverrideTheManifestAndBadOnesStopBeforeAnyWork) {
  const fs::path root = MakeKittiDataset(1, 120);
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult noisy = RunVoBench("run --dataset " + Quoted(root) +
                                                  " --method oracle --method-option translation_sigma=0.05 --db " +
                                                  Quoted(db));
  ASSERT_EQ(noisy.exit_code, 0) << noisy.output;
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].options["method_options"]["translation_sigma"], 0.05);
  EXPECT_GT(*store.Sequences(store.Runs()[0].id).at(0).scores.ate, 0.01);
  const testing::CommandResult bad =
      RunVoBench("run --dataset " + Quoted(root) + " --method oracle --method-option sigma=1 --db " + Quoted(db));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("unknown oracle option 'sigma'"));
  EXPECT_EQ(store.Runs().size(), 1u);
}

// `--dataset gta` without VO_BENCH_GTA_ROOT runs on the built-in sample in
// VO_BENCH_SAMPLE_DIR (here a tiny one rendered beforehand; a missing
// sample is rendered with the synth defaults) and refuses a folder that is
// some other GTA dataset.
TEST(RunCommand, GtaWithoutARootRunsOnTheBuiltInSample) {
  const fs::path dir = testing::MakeTempDir("run_cli_sample");
  const fs::path sample = dir / "sample";
  const testing::CommandResult synth = RunVoBench("synth --out " + Quoted(sample) +
                                                  " --clips 1 --frames 6 --size 96x64 --conditions day,night");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const fs::path db = dir / "r.db";
  const std::string env = "env -u VO_BENCH_GTA_ROOT VO_BENCH_SAMPLE_DIR=" + Quoted(sample) + " ";
  const testing::CommandResult r = RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) +
                                              " run --dataset gta --method oracle --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("using the built-in rendered sample in"));
  EXPECT_THAT(r.output, HasSubstr("2 scored, 0 failed"));
  {
    ResultsStore store(db);
    EXPECT_EQ(store.Runs().at(0).dataset, "gta");
  }
  std::ofstream(sample / "dataset.json") << R"({"format": "vo-gta-capture", "version": 1, "name": "my_captures", "clips": []})";
  const testing::CommandResult foreign = RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) +
                                                    " run --dataset gta --method oracle --db " + Quoted(db));
  EXPECT_EQ(foreign.exit_code, 1);
  EXPECT_THAT(foreign.output, HasSubstr("not the built-in sample"));
}

TEST(RunCommand, MethodsListsTheShippedManifests) {
  const testing::CommandResult r = RunVoBench("methods");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* m : {"oracle", "classical", "zerovo"}) EXPECT_THAT(r.output, HasSubstr(m));
}

TEST(RunCommand, ZerovoWithoutModelStopsBeforeAnyWorkSayingWhatIsMissing) {
  const fs::path root = MakeKittiDataset(1, 20);
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult r =
      RunVoBench("run --dataset " + Quoted(root) + " --method zerovo --db " + Quoted(db));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("needs ZEROVO_CHECKPOINT"));  // the first of the manifest's requires, by name
  EXPECT_FALSE(fs::exists(db));  // nothing was started
}

// What only the adapter can check (here: a code folder without the model
// package) also stops the run before any work: vo-bench starts the method
// once before the first sequence.
TEST(RunCommand, ZerovoAdapterThatCannotStartStopsBeforeAnyWork) {
  if (std::system("python3 -c 'import json' > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 is not installed";
  const fs::path root = MakeKittiDataset(1, 20);
  const fs::path dir = testing::MakeTempDir("run_cli_zerovo");
  fs::create_directories(dir / "not_xvo");
  std::ofstream(dir / "zerovo.pth") << "not a checkpoint";
  const fs::path db = dir / "r.db";
  const testing::CommandResult r =
      RunVoBench("--version && ZEROVO_CODE=" + Quoted(dir / "not_xvo") + " ZEROVO_CHECKPOINT=" +
                 Quoted(dir / "zerovo.pth") + " " + std::string(VO_BENCH_EXECUTABLE) + " run --dataset " +
                 Quoted(root) + " --method zerovo --db " + Quoted(db));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("method zerovo did not start (crashed)"));
  EXPECT_THAT(r.output, HasSubstr("has no model/__init__.py"));
  EXPECT_FALSE(fs::exists(db));
}

TEST(RunCommand, ZerovoPredictionsAreScoredWithoutTheModel) {
  const fs::path root = MakeKittiDataset(2, 150);
  const fs::path predictions = testing::MakeTempDir("run_cli_pred");
  for (const char* id : {"00", "01"}) fs::copy_file(root / "poses" / (std::string(id) + ".txt"), predictions / (std::string(id) + ".txt"));
  const fs::path db = testing::MakeTempDir("run_cli_db") / "r.db";
  const testing::CommandResult r = RunVoBench("run --dataset " + Quoted(root) + " --method zerovo --predictions " +
                                              Quoted(predictions) + " --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 scored"));
  ResultsStore store(db);
  for (const SequenceRecord& s : store.Sequences(store.Runs()[0].id)) EXPECT_NEAR(*s.scores.ate, 0.0, 1e-9);
}

using testing::WriteSlowPythonMethod;

// A slow external backend; vo-bench is killed with SIGKILL mid-run and
// --resume completes the rest.
TEST(RunCommand, KillNineLosesOnlyTheSequencesInFlightAndResumeCompletes) {
  const fs::path root = MakeKittiDataset(5, 30);
  const fs::path dir = testing::MakeTempDir("run_cli_kill");
  WriteSlowPythonMethod(dir, 0.05);
  const fs::path db = dir / "r.db";
  const std::string run = "run --dataset " + Quoted(root) + " --method slow --db " + Quoted(db);
  const std::string env = "VO_BENCH_METHODS_PATH=" + Quoted(dir) + " ";
  // 5 sequences x 30 frames x 50 ms: ~7.5 s; killed once the first sequence
  // is stored (its progress line is out), whatever the machine's load.
  const testing::CommandResult killed =
      RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) + " " + run + " > " +
                 Quoted(dir / "out.txt") + " 2>&1 & pid=$!; for i in $(seq 600); do grep -q '^\\[1/5\\]' " +
                 Quoted(dir / "out.txt") + " && break; sleep 0.05; done; kill -KILL $pid; wait $pid; echo exit=$?");
  EXPECT_THAT(killed.output, HasSubstr("exit=137")) << killed.output;
  std::size_t stored_before = 0;
  {
    ResultsStore store(db);
    ASSERT_EQ(store.Runs().size(), 1u);
    EXPECT_EQ(store.Runs()[0].status, "running");  // never finished
    stored_before = store.Sequences(store.Runs()[0].id).size();
  }
  EXPECT_LT(stored_before, 5u);
  const testing::CommandResult resumed = RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) + " " +
                                                    run + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(std::to_string(stored_before) + " resumed of 5"));
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].status, "finished");
  const std::vector<SequenceRecord> all = store.Sequences(store.Runs()[0].id);
  ASSERT_EQ(all.size(), 5u);
  for (const SequenceRecord& s : all) EXPECT_EQ(s.status, SequenceStatus::kOk) << s.reason;
}


// Ctrl-C on a terminal signals the whole foreground process group: vo-bench
// and the backend's child. The run stops, keeps the finished sequences, is
// marked interrupted and exits 130; --resume completes it.
TEST(RunCommand, CtrlCKeepsFinishedSequencesMarksTheRunInterruptedAndExits130) {
  const fs::path root = MakeKittiDataset(5, 30);
  const fs::path dir = testing::MakeTempDir("run_cli_sigint");
  WriteSlowPythonMethod(dir, 0.05);
  const fs::path db = dir / "r.db";
  const std::string run = "run --dataset " + Quoted(root) + " --method slow --db " + Quoted(db);
  const std::string env = "VO_BENCH_METHODS_PATH=" + Quoted(dir) + " ";
  // setsid makes vo-bench the leader of its own group, so `kill -INT -PID`
  // reaches it and its child as a terminal's Ctrl-C would.
  // 5 sequences x 30 frames x 50 ms: ~7.5 s; interrupted once the first
  // sequence is stored (its progress line is out), whatever the machine's load.
  const testing::CommandResult interrupted =
      RunVoBench("--version && " + env + "setsid " + std::string(VO_BENCH_EXECUTABLE) + " " + run +
                 " > " + Quoted(dir / "out.txt") + " 2>&1 & pid=$!; for i in $(seq 600); do grep -q '^\\[1/5\\]' " +
                 Quoted(dir / "out.txt") + " && break; sleep 0.05; done; kill -INT -$pid; wait $pid; "
                 "echo exit=$?; cat " + Quoted(dir / "out.txt"));
  EXPECT_THAT(interrupted.output, HasSubstr("exit=130")) << interrupted.output;
  EXPECT_THAT(interrupted.output, HasSubstr("interrupted: --resume continues")) << interrupted.output;
  std::size_t stored = 0;
  {
    ResultsStore store(db);
    ASSERT_EQ(store.Runs().size(), 1u);
    EXPECT_EQ(store.Runs()[0].status, "interrupted");
    EXPECT_FALSE(store.Runs()[0].finished_at.empty());
    const std::vector<SequenceRecord> kept = store.Sequences(store.Runs()[0].id);
    stored = kept.size();
    // The sequence in flight when the signal came is not stored as a failure.
    for (const SequenceRecord& s : kept) EXPECT_EQ(s.status, SequenceStatus::kOk) << s.sequence_id << ": " << s.reason;
  }
  EXPECT_GE(stored, 1u);
  EXPECT_LT(stored, 5u);
  const testing::CommandResult resumed =
      RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) + " " + run + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.output;
  EXPECT_THAT(resumed.output, HasSubstr(std::to_string(stored) + " resumed of 5"));
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].status, "finished");
  EXPECT_EQ(store.Sequences(store.Runs()[0].id).size(), 5u);
}

// One external backend, a different fault per sequence (real child
// processes): each costs its own sequence only, with the reason stored, and
// the run finishes.
TEST(RunCommand, EachBackendFaultCostsOnlyItsSequenceAndTheRunFinishes) {
  const fs::path root = MakeKittiDataset(7, 20);
  const fs::path dir = testing::MakeTempDir("run_cli_faults");
  std::ofstream(dir / "faulty.py") << R"(import json, os, signal, sys, time
sequence = None
def send(m):
    sys.stdout.write(json.dumps(m) + "\n"); sys.stdout.flush()
for line in sys.stdin:
    m = json.loads(line)
    if m["type"] == "hello":
        send({"type": "hello", "protocol": 1, "name": "faulty", "translation": "metric"})
    elif m["type"] == "sequence_begin":
        sequence = m["id"]
    elif m["type"] == "frame":
        i = m["index"]
        if i == 5:
            if sequence == "01": os.kill(os.getpid(), signal.SIGSEGV)
            if sequence == "02": time.sleep(60)
            if sequence == "03": sys.stdout.write('{"type":"pose","index":5,"T":[NaN,0,0,0,0,1,0,0,0,0,1,0]}\n'); sys.stdout.flush(); continue
            if sequence == "04": sys.stdout.write("loading weights... 100%\n"); sys.stdout.flush(); continue
            if sequence == "05": sys.exit(3)
        send({"type": "pose", "index": i, "T": None if i == 0 else [1,0,0,0, 0,1,0,0, 0,0,1,0.9]})
    elif m["type"] == "bye":
        break
)";
  std::ofstream(dir / "faulty.json") << R"({"name": "faulty", "kind": "process", "command": ["python3", "faulty.py"],
      "translation": "metric", "intrinsics": "none", "timeouts": {"frame_s": 1.5}})";
  const fs::path db = dir / "r.db";
  const testing::CommandResult r =
      RunVoBench("--version && VO_BENCH_METHODS_PATH=" + Quoted(dir) + " " + std::string(VO_BENCH_EXECUTABLE) +
                 " run --dataset " + Quoted(root) + " --method faulty --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 scored, 5 failed"));
  ResultsStore store(db);
  ASSERT_EQ(store.Runs().size(), 1u);
  EXPECT_EQ(store.Runs()[0].status, "finished");
  std::map<std::string, SequenceRecord> by_id;
  for (const SequenceRecord& s : store.Sequences(store.Runs()[0].id)) by_id[s.sequence_id] = s;
  ASSERT_EQ(by_id.size(), 7u);
  EXPECT_EQ(by_id["00"].status, SequenceStatus::kOk) << by_id["00"].reason;
  EXPECT_EQ(by_id["06"].status, SequenceStatus::kOk) << by_id["06"].reason;  // a fresh child after the faults
  EXPECT_EQ(by_id["01"].status, SequenceStatus::kFailed);
  EXPECT_THAT(by_id["01"].reason, HasSubstr("crashed:"));
  EXPECT_THAT(by_id["01"].reason, HasSubstr("signal 11"));
  EXPECT_EQ(by_id["02"].status, SequenceStatus::kTimeout);
  EXPECT_THAT(by_id["02"].reason, HasSubstr("timeout:"));
  EXPECT_EQ(by_id["03"].status, SequenceStatus::kFailed);
  EXPECT_THAT(by_id["03"].reason, HasSubstr("invalid_pose:"));
  EXPECT_EQ(by_id["04"].status, SequenceStatus::kFailed);
  EXPECT_THAT(by_id["04"].reason, HasSubstr("protocol:"));
  EXPECT_THAT(by_id["04"].reason, HasSubstr("loading weights"));
  EXPECT_EQ(by_id["05"].status, SequenceStatus::kFailed);
  EXPECT_THAT(by_id["05"].reason, HasSubstr("crashed:"));
  EXPECT_THAT(by_id["05"].reason, HasSubstr("status 3"));
  for (const char* id : {"01", "02", "03", "04", "05"}) EXPECT_FALSE(by_id[id].scores.ate.has_value()) << id;
}

std::string Number(double value) {
  std::ostringstream s;
  s.precision(17);
  s << value;
  return s.str();
}

// The same noisy oracle three ways, each through `vo-bench run` with its own
// manifest: built in, the example C plugin behind the shared-library ABI, and
// the Python example behind the external-process protocol. The stored
// metrics and trajectories agree.
TEST(RunCommand, PluginAndPythonBackendsGiveTheBuiltInOraclesNumbers) {
  if (std::system("python3 -c 'import json' > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 is not installed";
  const fs::path root = MakeKittiDataset(1, 300);
  const fs::path gt = root / "poses" / "00.txt";
  const fs::path dir = testing::MakeTempDir("run_cli_parity");
  const double rotation_sigma = 0.002, translation_sigma = 0.03, scale = 1.05, yaw_drift = 0.0005;
  const int seed = 42;
  const std::string noise = "\"seed\": " + std::to_string(seed) + ", \"rotation_sigma\": " + Number(rotation_sigma) +
                            ", \"translation_sigma\": " + Number(translation_sigma) + ", \"scale\": " + Number(scale) +
                            ", \"yaw_drift\": " + Number(yaw_drift);
  std::ofstream(dir / "noisy_oracle.json") << R"({"name": "noisy_oracle", "kind": "builtin", "builtin": "oracle",
      "translation": "metric", "intrinsics": "none", "images": "paths", "options": {)" << noise << "}}";
  std::ofstream(dir / "plugin_oracle.json") << R"({"name": "plugin_oracle", "kind": "shared_library", "library": ")"
                                            << VO_EXAMPLE_PLUGIN << R"(", "translation": "metric", "intrinsics": "none",
      "images": "paths", "options": {"gt_path": ")" << gt.string() << "\", " << noise << "}}";
  std::ofstream(dir / "python_oracle.json")
      << R"({"name": "python_oracle", "kind": "process", "translation": "metric", "intrinsics": "none", "command": ["python3", ")"
      << VO_BENCH_PYTHON_DIR << R"(/example_oracle_backend.py", ")" << gt.string() << R"(", "--seed", ")" << seed
      << R"(", "--rotation-sigma", ")" << Number(rotation_sigma) << R"(", "--translation-sigma", ")"
      << Number(translation_sigma) << R"(", "--scale", ")" << Number(scale) << R"(", "--yaw-drift", ")"
      << Number(yaw_drift) << "\"]}";
  const fs::path db = dir / "r.db";
  const std::string env = "VO_BENCH_METHODS_PATH=" + Quoted(dir) + " ";
  for (const char* method : {"noisy_oracle", "plugin_oracle", "python_oracle"}) {
    const testing::CommandResult r = RunVoBench("--version && " + env + std::string(VO_BENCH_EXECUTABLE) +
                                                " run --dataset " + Quoted(root) + " --method " + method + " --db " +
                                                Quoted(db));
    ASSERT_EQ(r.exit_code, 0) << method << "\n" << r.output;
  }
  ResultsStore store(db);
  const std::vector<RunRecord> runs = store.Runs();
  ASSERT_EQ(runs.size(), 3u);
  const SequenceRecord builtin = store.Sequences(runs[0].id).at(0);
  ASSERT_EQ(builtin.status, SequenceStatus::kOk) << builtin.reason;
  ASSERT_TRUE(builtin.scores.ate && builtin.scores.s_err);
  EXPECT_GT(*builtin.scores.ate, 0.1);  // the noise is real
  const Trajectory expected = store.LoadTrajectory(runs[0].id, "00", "estimate");
  for (std::size_t k = 1; k < 3; ++k) {
    const SequenceRecord other = store.Sequences(runs[k].id).at(0);
    ASSERT_EQ(other.status, SequenceStatus::kOk) << runs[k].method << ": " << other.reason;
    EXPECT_NEAR(*other.scores.ate, *builtin.scores.ate, 1e-9) << runs[k].method;
    EXPECT_NEAR(*other.scores.s_err, *builtin.scores.s_err, 1e-9) << runs[k].method;
    EXPECT_EQ(other.scores.t_err.has_value(), builtin.scores.t_err.has_value()) << runs[k].method;
    if (other.scores.t_err && builtin.scores.t_err) {
      EXPECT_NEAR(*other.scores.t_err, *builtin.scores.t_err, 1e-9) << runs[k].method;
      EXPECT_NEAR(*other.scores.r_err, *builtin.scores.r_err, 1e-9) << runs[k].method;
    }
    const Trajectory got = store.LoadTrajectory(runs[k].id, "00", "estimate");
    ASSERT_EQ(got.size(), expected.size());
    double worst = 0;
    for (std::size_t i = 0; i < got.size(); ++i) {
      worst = std::max(worst, (got.poses[i].translation - expected.poses[i].translation).norm());
    }
    EXPECT_LT(worst, 1e-9) << runs[k].method;
  }
}

}  // namespace
}  // namespace vo
