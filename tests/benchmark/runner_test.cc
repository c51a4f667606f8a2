#include "benchmark/runner.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <sqlite3.h>

#include "benchmark/backend_factory.h"
#include "benchmark/backends/oracle_backend.h"
#include "metrics/input_error.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

fs::path MakeKittiDataset(const std::vector<std::size_t>& frames) {
  return testing::MakeGeneratedKittiDataset("runner_kitti", frames, 3);
}

MethodManifest OracleManifest() {
  MethodManifest m;
  m.name = "oracle";
  m.kind = "builtin";
  m.builtin = "oracle";
  m.translation = "metric";
  m.file = "/nonexistent/oracle.json";
  return m;
}

RunOptions Options(const fs::path& root) {
  RunOptions o;
  o.dataset_kind = "kitti";
  o.dataset_root = root;
  return o;
}

TEST(Runner, ZeroNoiseOracleScoresZeroOnEveryMetric) {
  const fs::path root = MakeKittiDataset({300, 250});
  ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
  const MethodManifest method = OracleManifest();
  const RunSummary summary = RunBenchmark(Options(root), method, MakeBackendFactory(method), store);
  EXPECT_EQ(summary.selected, 2u);
  EXPECT_EQ(summary.scored, 2u);
  EXPECT_EQ(summary.failed, 0u);
  const std::vector<SequenceRecord> records = store.Sequences(summary.run_id);
  ASSERT_EQ(records.size(), 2u);
  for (const SequenceRecord& r : records) {
    EXPECT_EQ(r.status, SequenceStatus::kOk) << r.reason;
    ASSERT_TRUE(r.t_err && r.r_err && r.ate && r.s_err) << r.sequence_id;
    EXPECT_NEAR(*r.t_err, 0.0, 1e-9);
    EXPECT_NEAR(*r.r_err, 0.0, 1e-4);
    EXPECT_NEAR(*r.ate, 0.0, 1e-9);
    EXPECT_NEAR(*r.s_err, 0.0, 1e-9);
    EXPECT_FALSE(r.privileged);
    EXPECT_GT(r.segments, 0u);
    EXPECT_EQ(r.tags["time_of_day"], "day");
    // Trajectories and segments are kept for re-scoring under another protocol.
    EXPECT_EQ(store.LoadTrajectory(summary.run_id, r.sequence_id, "estimate").size(), r.frames);
    EXPECT_EQ(store.LoadTrajectory(summary.run_id, r.sequence_id, "gt").size(), r.frames);
    EXPECT_EQ(store.Segments(summary.run_id, r.sequence_id).size(), r.segments);
  }
  EXPECT_EQ(store.Runs().back().status, "finished");
}

// A backend that fails on one sequence: that sequence is recorded failed with
// the reason; the run goes on and finishes.
class FailOnSequence : public Backend {
 public:
  explicit FailOnSequence(std::string bad) : bad_(std::move(bad)), oracle_(MakeOracleBackend(OracleOptions{})) {}
  std::string name() const override { return "fail_on"; }
  TranslationScale scale() const override { return TranslationScale::kMetric; }
  void BeginSequence(const SequenceBegin& b) override {
    current_ = b.sequence_id;
    oracle_->BeginSequence(b);
  }
  std::optional<Rigid3d> ProcessFrame(const FrameInput& f) override {
    if (current_ == bad_ && f.index == 5) throw BackendError(BackendFailure::kCrashed, "child exited with signal 11");
    return oracle_->ProcessFrame(f);
  }
  void EndSequence() override { oracle_->EndSequence(); }

 private:
  std::string bad_, current_;
  std::unique_ptr<Backend> oracle_;
};

TEST(Runner, AFailingBackendCostsThatSequenceOnly) {
  const fs::path root = MakeKittiDataset({150, 150, 150});
  ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
  const RunSummary summary = RunBenchmark(Options(root), OracleManifest(),
                                          [] { return std::make_unique<FailOnSequence>("01"); }, store);
  EXPECT_EQ(summary.scored, 2u);
  EXPECT_EQ(summary.failed, 1u);
  for (const SequenceRecord& r : store.Sequences(summary.run_id)) {
    if (r.sequence_id == "01") {
      EXPECT_EQ(r.status, SequenceStatus::kFailed);
      EXPECT_THAT(r.reason, ::testing::HasSubstr("crashed: child exited with signal 11"));
      EXPECT_FALSE(r.ate.has_value());
    } else {
      EXPECT_EQ(r.status, SequenceStatus::kOk);
    }
  }
}

TEST(Runner, ResumeCompletesOnlyTheMissingSequences) {
  const fs::path root = MakeKittiDataset({150, 150, 150});
  const fs::path db = testing::MakeTempDir("runner_db") / "results.db";
  const MethodManifest method = OracleManifest();
  RunOptions o = Options(root);
  {
    // A first run that stored only sequence 00 before it was killed.
    ResultsStore store(db);
    RunOptions first = o;
    first.selection.ids = {"00"};
    RunBenchmark(first, method, MakeBackendFactory(method), store);
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    sqlite3_exec(raw, "UPDATE runs SET status = 'running', finished_at = ''", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
  }
  ResultsStore store(db);
  o.resume = true;
  const RunSummary summary = RunBenchmark(o, method, MakeBackendFactory(method), store);
  EXPECT_EQ(summary.resumed, 1u);
  EXPECT_EQ(summary.scored, 2u);
  EXPECT_EQ(store.Runs().size(), 1u);  // the same run, completed
  EXPECT_EQ(store.Sequences(summary.run_id).size(), 3u);
  EXPECT_EQ(store.Runs().front().status, "finished");
}

TEST(Runner, ShardsSplitSequencesAndMergeIntoOneStore) {
  const fs::path root = MakeKittiDataset({150, 150, 150});
  const fs::path dir = testing::MakeTempDir("runner_shards");
  const MethodManifest method = OracleManifest();
  for (std::size_t shard = 0; shard < 2; ++shard) {
    ResultsStore store(dir / ("shard" + std::to_string(shard) + ".db"));
    RunOptions o = Options(root);
    o.shard_index = shard;
    o.shard_count = 2;
    const RunSummary s = RunBenchmark(o, method, MakeBackendFactory(method), store);
    EXPECT_EQ(s.selected, shard == 0 ? 2u : 1u);
  }
  ResultsStore merged(dir / "all.db");
  EXPECT_EQ(merged.MergeFrom(dir / "shard0.db"), 1u);
  EXPECT_EQ(merged.MergeFrom(dir / "shard1.db"), 1u);
  EXPECT_EQ(merged.MergeFrom(dir / "shard1.db"), 0u);  // already there
  std::size_t sequences = 0;
  for (const RunRecord& run : merged.Runs()) sequences += merged.Sequences(run.id).size();
  EXPECT_EQ(sequences, 3u);
  EXPECT_EQ(merged.Runs()[0].config_key, merged.Runs()[1].config_key);
}

TEST(ResultsStore, RejectsAFileThatIsNotAStoreAndANewerSchema) {
  const fs::path dir = testing::MakeTempDir("store_bad");
  std::ofstream(dir / "junk.db") << "this is not sqlite, just text that is long enough to have a header........";
  EXPECT_THROW(ResultsStore(dir / "junk.db"), InputError);
  {
    ResultsStore store(dir / "new.db");
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "new.db").c_str(), &raw), SQLITE_OK);
  sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
  sqlite3_close(raw);
  try {
    ResultsStore store(dir / "new.db");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("schema version 99 is newer"));
  }
}

TEST(MethodManifest, ShippedManifestsParseAndZerovoSaysWhatIsMissing) {
  const MethodManifest zerovo = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "zerovo.json");
  EXPECT_EQ(zerovo.kind, "process");
  EXPECT_EQ(zerovo.translation, "metric");
  unsetenv("ZEROVO_CHECKPOINT");
  unsetenv("ZEROVO_CODE");
  unsetenv("VO_BENCH_ZEROVO_ADAPTER");
  try {
    MakeBackendFactory(zerovo);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("needs VO_BENCH_ZEROVO_ADAPTER"));
  }
  EXPECT_EQ(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "classical.json").translation,
            "up-to-scale");
  EXPECT_EQ(ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "oracle.json").builtin, "oracle");
}

}  // namespace
}  // namespace vo
