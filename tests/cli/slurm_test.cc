// `vo-bench submit` on a real one-node Slurm cluster (munged, slurmctld and
// slurmd started by tests/cluster/with_slurm.sh; CTest label `slurm`): a
// 4-task array over the built-in sample gives a single-process run's
// numbers exactly; a task cancelled mid-way is marked failed by the merge
// job, a requeued one resumes, and a re-submission completes the store
// without losing or duplicating a sequence.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "benchmark/results_store.h"
#include "tests/cli/cli_runner.h"
#include "tests/cli/test_methods.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::Quoted;
using testing::RunShell;

const std::string kVoBench = VO_BENCH_EXECUTABLE;

struct Jobs {
  std::string array, merge;
};

Jobs ParseJobs(const std::string& output) {
  std::smatch m;
  if (!std::regex_search(output, m, std::regex("Slurm job array (\\d+) .* and merge job (\\d+) after it"))) return {};
  return {m[1], m[2]};
}

// Slurm's state of a job ("" once the controller forgot it).
std::string JobState(const std::string& job) {
  std::string out = RunShell("squeue --noheader --states=all --jobs=" + job + " --format=%T").output;
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

bool Ended(const std::string& state) {
  return state == "COMPLETED" || state == "FAILED" || state == "CANCELLED" || state == "TIMEOUT" ||
         state == "NODE_FAIL" || state == "OUT_OF_MEMORY";
}

// Waits for `done` for up to `seconds`; true when it came.
template <typename F>
bool WaitFor(double seconds, F done) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  return done();
}

std::size_t StoredIn(const fs::path& shard_store) {
  std::error_code ec;
  if (!fs::is_regular_file(shard_store, ec)) return 0;
  try {
    ResultsStore store(shard_store.string());
    std::size_t n = 0;
    for (const RunRecord& r : store.Runs()) n += store.Sequences(r.id).size();
    return n;
  } catch (const StoreError&) {
    return 0;
  }
}

// sequence -> record, over every run of the store; each sequence once.
std::map<std::string, SequenceRecord> BySequence(const fs::path& db) {
  ResultsStore store(db.string());
  std::map<std::string, SequenceRecord> out;
  for (const RunRecord& r : store.Runs()) {
    for (const SequenceRecord& s : store.Sequences(r.id)) {
      EXPECT_TRUE(out.emplace(s.sequence_id, s).second) << s.sequence_id << " stored twice";
    }
  }
  return out;
}

void ExpectSameNumbers(const std::map<std::string, SequenceRecord>& got,
                       const std::map<std::string, SequenceRecord>& expected) {
  ASSERT_EQ(got.size(), expected.size());
  for (const auto& [id, e] : expected) {
    ASSERT_TRUE(got.count(id)) << id;
    const SequenceRecord& g = got.at(id);
    EXPECT_EQ(g.status, SequenceStatus::kOk) << id << ": " << g.reason;
    EXPECT_EQ(g.frames, e.frames) << id;
    for (const MetricDefinition& m : MetricDefinitions()) {
      EXPECT_EQ(g.scores.*(m.field), e.scores.*(m.field)) << id << " " << m.name;
    }
  }
}

// Where the test's time goes, in the CTest log.
void Phase(const char* what) {
  static const auto start = std::chrono::steady_clock::now();
  std::fprintf(stderr, "slurm test: %6.1f s: %s\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), what);
}

class Slurm : public ::testing::Test {
 protected:
  void SetUp() override {
    if (std::getenv("VO_BENCH_TEST_SLURM") == nullptr) {
      GTEST_SKIP() << "VO_BENCH_TEST_SLURM is not set: run through tests/cluster/with_slurm.sh (CTest label slurm)";
    }
    dir_ = testing::MakeTempDir("slurm");
    sample_ = dir_ / "sample";
    const testing::CommandResult synth =
        RunShell(kVoBench + " synth --out " + Quoted(sample_) + " --clips 1 --frames 40 --size 160x96");
    ASSERT_EQ(synth.exit_code, 0) << synth.output;
    testing::WriteSlowPythonMethod(dir_, 0.02, "steady");
    testing::WriteSlowPythonMethod(dir_, 0.15, "slow");
    const testing::CommandResult ref = RunShell(Env() + kVoBench + " run --dataset " + Quoted(sample_) +
                                                " --method steady --db " + Quoted(dir_ / "single.db"));
    ASSERT_EQ(ref.exit_code, 0) << ref.output;
    single_ = BySequence(dir_ / "single.db");
    ASSERT_EQ(single_.size(), 9u);  // one clip per condition
  }
  std::string Env() const { return "VO_BENCH_METHODS_PATH=" + Quoted(dir_) + " "; }
  Jobs Submit(const std::string& method, const fs::path& db) {
    const testing::CommandResult r =
        RunShell("cd " + Quoted(dir_) + " && " + Env() + kVoBench + " submit --scheduler slurm --tasks 4 -- --dataset " +
                 Quoted(sample_) + " --method " + method + " --db " + Quoted(db));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const Jobs jobs = ParseJobs(r.output);
    EXPECT_FALSE(jobs.merge.empty()) << r.output;
    return jobs;
  }
  std::string Status(const fs::path& db) { return RunShell(kVoBench + " status --db " + Quoted(db)).output; }

  fs::path dir_, sample_;
  std::map<std::string, SequenceRecord> single_;
};

TEST_F(Slurm, ArrayMergesToTheSingleProcessNumbersAndSurvivesCancelRequeueAndResubmission) {
  // A 4-task array and its merge job.
  Phase("set up (sample, single-process run)");
  const fs::path first = dir_ / "first.db";
  const Jobs a = Submit("steady", first);
  ASSERT_TRUE(WaitFor(600, [&] { return Ended(JobState(a.merge)); })) << Status(first);
  EXPECT_EQ(JobState(a.merge), "COMPLETED");
  ExpectSameNumbers(BySequence(first), single_);
  {
    ResultsStore store(first.string());
    std::set<std::string> shards;
    for (const RunRecord& r : store.Runs()) {
      shards.insert(r.shard);
      EXPECT_EQ(r.status, "finished");
    }
    EXPECT_EQ(shards, (std::set<std::string>{"0/4", "1/4", "2/4", "3/4"}));
  }
  EXPECT_THAT(Status(first), HasSubstr("0 pending, 0 running, 4 done, 0 failed"));

  Phase("first array merged");
  // Slow tasks (6 s a clip): task 1 is cancelled and task 2 requeued once
  // each has stored a sequence.
  const fs::path second = dir_ / "second.db";
  const Jobs b = Submit("slow", second);
  const fs::path shards = dir_ / "second.slurm" / "shards";
  ASSERT_TRUE(WaitFor(600, [&] { return StoredIn(shards / "shard-1.db") >= 1; })) << Status(second);
  const std::string running = Status(second);
  EXPECT_THAT(running, HasSubstr("running")) << running;
  Phase("shard 1 stored a sequence: scancel");
  ASSERT_EQ(RunShell("scancel " + b.array + "_1").exit_code, 0);
  ASSERT_TRUE(WaitFor(600, [&] { return StoredIn(shards / "shard-2.db") >= 1; })) << Status(second);
  Phase("shard 2 stored a sequence: requeue");
  const testing::CommandResult requeue = RunShell("scontrol requeue " + b.array + "_2");
  ASSERT_EQ(requeue.exit_code, 0) << requeue.output;
  ASSERT_TRUE(WaitFor(900, [&] { return Ended(JobState(b.merge)); })) << Status(second);
  Phase("second array merged");
  const std::string after = Status(second);
  EXPECT_THAT(after, HasSubstr("0 pending, 0 running, 3 done, 1 failed")) << after;
  EXPECT_THAT(after, HasSubstr("CANCELLED")) << after;
  {
    // The requeued task resumed its run: one run in its store, finished.
    ResultsStore store((shards / "shard-2.db").string());
    ASSERT_EQ(store.Runs().size(), 1u);
    EXPECT_EQ(store.Runs()[0].status, "finished");
  }
  EXPECT_THAT(RunShell("cat " + Quoted(shards / "shard-2.log") + " " + Quoted(dir_ / "second.slurm" / "logs") +
                       "/shard-2.out").output,
              HasSubstr("resuming run 1"));
  std::size_t cancelled_stored = 0;
  {
    ResultsStore store((shards / "shard-1.db").string());
    ASSERT_EQ(store.Runs().size(), 1u);
    EXPECT_EQ(store.Runs()[0].status, "interrupted");  // SIGTERM from scancel: a clean stop
    cancelled_stored = store.Sequences(store.Runs()[0].id).size();
  }
  EXPECT_GE(cancelled_stored, 1u);
  EXPECT_LT(cancelled_stored, 2u);  // shard 1 has clips 1 and 5

  // Re-submitted: shard 1 resumes, the finished shards have nothing to do,
  // the merge completes the target.
  Phase("re-submitting");
  const Jobs c = Submit("slow", second);
  ASSERT_TRUE(WaitFor(900, [&] { return Ended(JobState(c.merge)); })) << Status(second);
  Phase("re-submission merged");
  EXPECT_THAT(Status(second), HasSubstr("0 pending, 0 running, 4 done, 0 failed"));
  ExpectSameNumbers(BySequence(second), single_);
  {
    ResultsStore store(second.string());
    std::map<std::string, int> runs_per_shard;
    for (const RunRecord& r : store.Runs()) {
      ++runs_per_shard[r.shard];
      EXPECT_EQ(r.status, "finished") << r.shard;
    }
    EXPECT_EQ(runs_per_shard, (std::map<std::string, int>{{"0/4", 1}, {"1/4", 1}, {"2/4", 1}, {"3/4", 1}}));
    EXPECT_EQ(store.Submissions().size(), 2u);
  }
}

}  // namespace
}  // namespace vo
