#include "benchmark/results_store.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include "benchmark/store/store_location.h"
#include "metrics/drift_attribution.h"
#include "metrics/protocol.h"
#include "metrics/synthetic_drive.h"
#include "tests/support/fixtures.h"
#include "tests/support/store_locations.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// Every case runs on both engines: "sqlite" (a temp file) and "postgres" (a
// new database on the test server; skipped without one).
class StoreTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "postgres") VO_SKIP_WITHOUT_POSTGRES();
  }
  std::string Fresh(const std::string& name) {
    if (GetParam() == "sqlite") return (testing::MakeTempDir("store_" + name) / "s.db").string();
    const std::string url = testing::FreshPostgresDatabase(name);
    EXPECT_FALSE(url.empty()) << "could not create a test database";
    return url;
  }
};

RunRecord TestRun(const std::string& method, const std::string& shard = "") {
  RunRecord run;
  run.method = method;
  run.method_kind = "builtin";
  run.translation_scale = "metric";
  run.dataset = "kitti";
  run.dataset_root = "/data/kitti";
  run.protocol = ZeroVoProtocol().Id();
  run.alignment = "none";
  run.intrinsics = "gt";
  run.options = {{"selected", 3}, {"note", "ünïcode ✓"}};
  run.config_key = "key-" + method;
  run.shard = shard;
  run.tool_version = "test";
  run.host = "host-a";
  run.started_at = "2026-01-02T03:04:05Z";
  return run;
}

struct Scored {
  SequenceRecord record;
  std::vector<SegmentError> segments;
  Trajectory gt, estimate;
};

// A real scored sequence: segments, both trajectories, every metric.
Scored MakeScored(std::int64_t run, const std::string& id, std::uint32_t seed) {
  Scored s;
  s.gt = RandomDrive(1200, seed);
  s.estimate = NoisyEstimate(s.gt, seed + 100);
  const SequenceEvaluation e = EvaluateSequence(s.gt, s.estimate, ZeroVoProtocol(), Alignment::kNone, id);
  s.record.run_id = run;
  s.record.sequence_id = id;
  s.record.frames = s.gt.size();
  s.record.tags = {{"time_of_day", "night"}, {"weather", "rain"}};
  s.record.metadata = {{"scene", "a \"quoted\" name"}};
  s.record.scores = e.scores;
  s.record.ape = e.ape;
  s.record.rpe = e.rpe;
  s.record.segments = e.segments;
  s.record.alignment = "none";
  s.record.elapsed_s = 1.25;
  s.record.frames_per_s = 960;
  s.segments = e.segment_errors;
  return s;
}

void ExpectSameRecord(const SequenceRecord& a, const SequenceRecord& b) {
  EXPECT_EQ(a.sequence_id, b.sequence_id);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.tags, b.tags);
  EXPECT_EQ(a.metadata, b.metadata);
  for (const MetricDefinition& m : MetricDefinitions()) EXPECT_EQ(a.scores.*(m.field), b.scores.*(m.field)) << m.name;
  EXPECT_EQ(a.segments, b.segments);
  EXPECT_EQ(a.privileged, b.privileged);
  EXPECT_EQ(a.alignment, b.alignment);
  EXPECT_EQ(a.elapsed_s, b.elapsed_s);
  EXPECT_EQ(a.frames_per_s, b.frames_per_s);
  // Every statistic of the pose errors and the RPE's options, exactly.
  ASSERT_EQ(a.ape.has_value(), b.ape.has_value());
  ASSERT_EQ(a.rpe.has_value(), b.rpe.has_value());
  const auto same = [](const Statistics& x, const Statistics& y) {
    EXPECT_EQ(x.count, y.count);
    if (x.count == 0) return;
    EXPECT_EQ(x.rmse, y.rmse);
    EXPECT_EQ(x.mean, y.mean);
    EXPECT_EQ(x.median, y.median);
    EXPECT_EQ(x.std, y.std);
    EXPECT_EQ(x.min, y.min);
    EXPECT_EQ(x.max, y.max);
    EXPECT_EQ(x.sse, y.sse);
  };
  if (a.ape) {
    same(a.ape->translation_m, b.ape->translation_m);
    same(a.ape->rotation_deg, b.ape->rotation_deg);
  }
  if (a.rpe) {
    same(a.rpe->translation_m, b.rpe->translation_m);
    same(a.rpe->rotation_deg, b.rpe->rotation_deg);
    EXPECT_EQ(a.rpe->options.delta, b.rpe->options.delta);
    EXPECT_EQ(a.rpe->options.unit, b.rpe->options.unit);
    EXPECT_EQ(a.rpe->options.pairs, b.rpe->options.pairs);
    EXPECT_EQ(a.rpe->options.pairs_from, b.rpe->options.pairs_from);
    EXPECT_EQ(a.rpe->options.tolerance, b.rpe->options.tolerance);
  }
}

TEST_P(StoreTest, KeepsRunsSequencesSegmentsAndTrajectoriesExactly) {
  const std::string location = Fresh("roundtrip");
  ResultsStore store(location);
  const std::int64_t run = store.BeginRun(TestRun("m"));
  const Scored a = MakeScored(run, "00", 1);
  ASSERT_TRUE(a.record.scores.t_err.has_value());  // long enough for segments
  SequenceRecord failed;
  failed.run_id = run;
  failed.sequence_id = "01";
  failed.status = SequenceStatus::kTimeout;
  failed.reason = "timeout: no answer to frame 12 within 60 s";
  failed.alignment = "none";
  store.RecordSequence(a.record, a.segments, a.gt, a.estimate);
  store.RecordSequence(failed, {}, Trajectory{}, Trajectory{});

  const std::vector<RunRecord> runs = store.Runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, "running");
  EXPECT_EQ(runs[0].options["note"], "ünïcode ✓");
  const std::vector<SequenceRecord> sequences = store.Sequences(run);
  ASSERT_EQ(sequences.size(), 2u);
  ExpectSameRecord(sequences[0], a.record);
  ExpectSameRecord(sequences[1], failed);
  EXPECT_FALSE(sequences[1].scores.ate.has_value());
  const std::vector<SegmentError> segments = store.Segments(run, "00");
  ASSERT_EQ(segments.size(), a.segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i) {
    EXPECT_EQ(segments[i].first, a.segments[i].first);
    EXPECT_EQ(segments[i].t_err, a.segments[i].t_err);
    EXPECT_EQ(segments[i].r_err, a.segments[i].r_err);
  }
  EXPECT_EQ(store.SegmentsOfRun(run).size(), 1u);
  const Trajectory est = store.LoadTrajectory(run, "00", "estimate");
  ASSERT_EQ(est.size(), a.estimate.size());
  EXPECT_EQ(est.t_ns, a.estimate.t_ns);
  for (std::size_t i = 0; i < est.size(); ++i) {
    ASSERT_EQ(est.poses[i].translation, a.estimate.poses[i].translation);
    ASSERT_EQ(est.poses[i].rotation, a.estimate.poses[i].rotation);
  }
  EXPECT_TRUE(store.LoadTrajectory(run, "01", "gt").empty());

  // Stored again: replaced, not duplicated.
  store.RecordSequence(a.record, a.segments, a.gt, a.estimate);
  EXPECT_EQ(store.Sequences(run).size(), 2u);
  EXPECT_EQ(store.StoredSequences(run), (std::vector<std::string>{"00", "01"}));

  EXPECT_EQ(store.LatestRun("key-m", "")->status, "running");
  store.FinishRun(run, "finished");
  const std::optional<RunRecord> latest = store.LatestRun("key-m", "");
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->status, "finished");
  EXPECT_FALSE(latest->finished_at.empty());
  EXPECT_FALSE(store.LatestRun("key-m", "0/2").has_value());
}

// Merging the same shard twice copies it once; merging it again after it was
// resumed adds only what it lacked and takes its new status.
TEST_P(StoreTest, MergeCopiesARunOnceAndCompletesItAfterAResume) {
  const std::string shard_location = (testing::MakeTempDir("store_merge_shard") / "shard.db").string();
  const std::string target_location = Fresh("merge");
  std::int64_t shard_run = 0;
  {
    ResultsStore shard(shard_location);
    shard_run = shard.BeginRun(TestRun("m", "1/4"));
    const Scored a = MakeScored(shard_run, "a", 3);
    shard.RecordSequence(a.record, a.segments, a.gt, a.estimate);
    shard.FinishRun(shard_run, "interrupted");
  }
  ResultsStore target(target_location);
  MergeSummary summary;
  EXPECT_EQ(target.MergeFrom(shard_location, &summary), 1u);
  EXPECT_EQ(summary.sequences_copied, 1u);
  EXPECT_EQ(target.MergeFrom(shard_location, &summary), 0u);
  EXPECT_EQ(summary.sequences_copied, 0u);
  EXPECT_EQ(summary.runs_updated, 0u);
  ASSERT_EQ(target.Runs().size(), 1u);
  EXPECT_EQ(target.Runs()[0].status, "interrupted");
  {
    ResultsStore shard(shard_location);
    const Scored b = MakeScored(shard_run, "b", 4);
    shard.RecordSequence(b.record, b.segments, b.gt, b.estimate);
    shard.FinishRun(shard_run, "finished");
  }
  EXPECT_EQ(target.MergeFrom(shard_location, &summary), 0u);
  EXPECT_EQ(summary.runs_updated, 1u);
  EXPECT_EQ(summary.sequences_copied, 1u);
  const std::vector<RunRecord> runs = target.Runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, "finished");
  EXPECT_EQ(runs[0].shard, "1/4");
  EXPECT_EQ(target.StoredSequences(runs[0].id), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(target.Segments(runs[0].id, "b").size(), MakeScored(0, "b", 4).segments.size());
}

TEST_P(StoreTest, RecordsSubmissionsAndTheirShardOutcomes) {
  ResultsStore store(Fresh("submissions"));
  SubmissionRecord s;
  s.scheduler = "slurm";
  s.tasks = 2;
  s.directory = "/work/x.slurm";
  s.run_arguments = {"--dataset", "d", "--method", "oracle"};
  const std::int64_t id = store.BeginSubmission(s);
  store.SetSubmissionJobs(id, "17", "18");
  ShardOutcome done{0, "/work/x.slurm/shards/shard-0.db", "done", "", 3, 3, 3, 0};
  ShardOutcome failed{1, "/work/x.slurm/shards/shard-1.db", "failed", "no shard store", 0, std::nullopt, 0, 0};
  store.RecordShardOutcomes(id, {done, failed});
  std::vector<SubmissionRecord> all = store.Submissions();
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].array_job, "17");
  EXPECT_EQ(all[0].merge_job, "18");
  EXPECT_EQ(all[0].run_arguments, s.run_arguments);
  EXPECT_FALSE(all[0].merged_at.empty());
  ASSERT_EQ(all[0].shards.size(), 2u);
  EXPECT_EQ(all[0].shards[0].selected, std::optional<std::size_t>(3));
  EXPECT_EQ(all[0].shards[1].detail, "no shard store");
  EXPECT_FALSE(all[0].shards[1].selected.has_value());
  EXPECT_THROW(store.RecordShardOutcomes(id + 1, {}), StoreError);
  store.DeleteSubmission(id);
  EXPECT_TRUE(store.Submissions().empty());
}

// Several connections (as several processes would) open a new store at the
// same moment and write into it at once: every store opens (one of them
// migrates, the others wait for it), no write is lost or duplicated and none
// fails as busy or locked.
TEST_P(StoreTest, ConcurrentWritersLoseAndDuplicateNothing) {
  const std::string location = Fresh("concurrent");
  constexpr int kWriters = 4, kSequences = 25;
  std::atomic<int> failures{0};
  std::vector<std::string> errors(kWriters);
  std::vector<std::thread> threads;
  const Scored sample = MakeScored(0, "x", 9);
  for (int w = 0; w < kWriters; ++w) {
    threads.emplace_back([&, w] {
      try {
        ResultsStore store(location);
        const std::int64_t run = store.BeginRun(TestRun("writer" + std::to_string(w)));
        for (int i = 0; i < kSequences; ++i) {
          SequenceRecord r = sample.record;
          r.run_id = run;
          r.sequence_id = "seq" + std::to_string(i);
          store.RecordSequence(r, sample.segments, sample.gt, sample.estimate);
        }
        store.FinishRun(run, "finished");
      } catch (const std::exception& e) {
        errors[static_cast<std::size_t>(w)] = e.what();
        ++failures;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  for (const std::string& e : errors) EXPECT_EQ(e, "");
  ASSERT_EQ(failures.load(), 0);
  ResultsStore store(location);
  const std::vector<RunRecord> runs = store.Runs();
  ASSERT_EQ(runs.size(), static_cast<std::size_t>(kWriters));
  std::set<std::string> methods;
  for (const RunRecord& r : runs) {
    methods.insert(r.method);
    EXPECT_EQ(r.status, "finished");
    const std::vector<SequenceRecord> sequences = store.Sequences(r.id);
    EXPECT_EQ(sequences.size(), static_cast<std::size_t>(kSequences));
    EXPECT_EQ(store.SegmentsOfRun(r.id).size(), static_cast<std::size_t>(kSequences));
    for (const SequenceRecord& s : sequences) ExpectSameRecord(s, [&] {
        SequenceRecord e = sample.record;
        e.sequence_id = s.sequence_id;
        return e;
      }());
  }
  EXPECT_EQ(methods.size(), static_cast<std::size_t>(kWriters));
}

TEST_P(StoreTest, RefusesASchemaOfANewerVoBenchAndChangesNothing) {
  const std::string location = Fresh("newer");
  { ResultsStore store(location); }
  if (GetParam() == "sqlite") {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(location.c_str(), &raw), SQLITE_OK);
    sqlite3_exec(raw, "PRAGMA user_version = 99", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
  } else {
    ASSERT_TRUE(testing::PsqlExecute(location, "UPDATE vo_bench_schema SET version = 99"));
  }
  try {
    ResultsStore store(location);
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    EXPECT_THAT(e.what(), HasSubstr("schema version 99 is newer than this vo-bench knows (" +
                                    std::to_string(ResultsStore::kSchemaVersion) + ")"));
    EXPECT_THAT(std::string(e.what()), Not(HasSubstr("\n")));
  }
}

INSTANTIATE_TEST_SUITE_P(Engines, StoreTest, ::testing::Values("sqlite", "postgres"),
                         [](const ::testing::TestParamInfo<std::string>& engine) { return engine.param; });

TEST(ResultsStore, RejectsAFileThatIsNotAStore) {
  const fs::path dir = testing::MakeTempDir("store_bad");
  std::ofstream(dir / "junk.db") << "this is not sqlite, just text that is long enough to have a header........";
  try {
    ResultsStore store((dir / "junk.db").string());
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    EXPECT_THAT(e.what(), HasSubstr("junk.db"));
    EXPECT_THAT(e.what(), HasSubstr("not a database"));
  }
}

// What schema version 4 added, taken away again: a version 3 store, as the
// vo-bench before pose errors and trial keys wrote it (sequence diagnostics
// included).
constexpr const char* kDropVersion4 =
    "ALTER TABLE sequences DROP COLUMN ape_rot; ALTER TABLE sequences DROP COLUMN rpe_trans; "
    "ALTER TABLE sequences DROP COLUMN rpe_rot; ALTER TABLE sequences DROP COLUMN pose_errors_json; "
    "ALTER TABLE runs DROP COLUMN trial_key; PRAGMA user_version = 3";

SequenceDiagnostics MakeDiagnostics(const Scored& s);

// A store of schema version 3 (before pose errors and trial keys) is migrated
// on open: its sequences read back with undefined pose errors and their
// diagnostics, its runs as the only trial of their configuration.
TEST(ResultsStore, MigratesAVersionThreeStore) {
  const fs::path db = testing::MakeTempDir("store_v3") / "v3.db";
  const Scored a = MakeScored(1, "00", 3);
  {
    ResultsStore store(db.string());
    const std::int64_t run = store.BeginRun(TestRun("old"));
    ASSERT_EQ(run, 1);
    store.RecordSequence(a.record, a.segments, a.gt, a.estimate, MakeDiagnostics(a));
    store.FinishRun(run, "finished");
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, kDropVersion4, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_close(raw);
  ResultsStore store(db.string());
  EXPECT_EQ(store.DiagnosticsOfRun(1, true).at("00").worst_spans, MakeDiagnostics(a).worst_spans);
  const std::vector<RunRecord> runs = store.Runs();
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].trial_key, "");
  EXPECT_EQ(TrialGroup(runs[0]), runs[0].config_key);
  const std::vector<SequenceRecord> sequences = store.Sequences(1);
  ASSERT_EQ(sequences.size(), 1u);
  EXPECT_EQ(sequences[0].scores.ate, a.record.scores.ate);
  EXPECT_FALSE(sequences[0].scores.ape_rot.has_value());
  EXPECT_FALSE(sequences[0].ape.has_value());
  EXPECT_FALSE(sequences[0].rpe.has_value());
  // New writes carry them.
  RunRecord next = TestRun("new");
  next.trial_key = "trial-group";
  const std::int64_t run = store.BeginRun(next);
  Scored b = MakeScored(run, "00", 4);
  store.RecordSequence(b.record, b.segments, b.gt, b.estimate);
  ExpectSameRecord(store.Sequences(run)[0], b.record);
  EXPECT_EQ(store.Runs()[1].trial_key, "trial-group");
}

// A store of schema version 1 (before submissions) is migrated on open and
// keeps its runs.
TEST(ResultsStore, MigratesAVersionOneStore) {
  const fs::path db = testing::MakeTempDir("store_v1") / "v1.db";
  {
    ResultsStore store(db.string());
    const std::int64_t run = store.BeginRun(TestRun("old"));
    store.FinishRun(run, "finished");
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, kDropVersion4, nullptr, nullptr, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw,
                         "DROP TABLE span_thumbnails; DROP TABLE sequence_diagnostics; DROP TABLE submission_shards; "
                         "DROP TABLE submissions; PRAGMA user_version = 1",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  ResultsStore store(db.string());
  EXPECT_EQ(store.Runs().size(), 1u);
  EXPECT_TRUE(store.Submissions().empty());
}

SequenceDiagnostics MakeDiagnostics(const Scored& s) {
  SequenceDiagnostics d;
  d.frame_tags = MakeFrameTags("vo-bench-conditions/1", {0, 1, 2, 3, 5},
                               {{"glare", {"no", "yes", "yes", "", "no"}}, {"time_of_day", {"day", "day", "day", "day", "dusk"}}});
  d.attribution = AttributeSequenceDrift(s.gt, s.estimate, ZeroVoProtocol(), Alignment::kNone);
  d.worst_spans = {{100, 112, 106, 0.031, 10.5}, {400, 411, 405, 0.02, 10.1}};
  d.thumbnails = {{0, 106, {0xff, 0xd8, 0x00, 0x01, 0xff, 0xd9}}, {1, 405, {0xff, 0xd8, 0xff, 0xd9}}};
  return d;
}

TEST_P(StoreTest, KeepsSequenceDiagnosticsAndMergesThem) {
  const std::string location = Fresh("diagnostics");
  const std::string shard = Fresh("diagnostics_shard");
  {
    ResultsStore store(shard);
    const std::int64_t run = store.BeginRun(TestRun("m"));
    const Scored a = MakeScored(run, "00", 3);
    const SequenceDiagnostics d = MakeDiagnostics(a);
    store.RecordSequence(a.record, a.segments, a.gt, a.estimate, d);
    const Scored b = MakeScored(run, "01", 4);
    store.RecordSequence(b.record, b.segments, b.gt, b.estimate);  // none

    std::map<std::string, SequenceDiagnostics> back = store.DiagnosticsOfRun(run, true);
    ASSERT_EQ(back.size(), 1u);
    const SequenceDiagnostics& got = back["00"];
    EXPECT_EQ(got.frame_tags, d.frame_tags);
    EXPECT_EQ(got.frame_tags.ValueAt("glare", 2), "yes");
    EXPECT_FALSE(got.frame_tags.ValueAt("glare", 3).has_value());
    EXPECT_EQ(got.worst_spans, d.worst_spans);
    EXPECT_EQ(got.thumbnails, d.thumbnails);
    ASSERT_TRUE(got.attribution.has_value());
    EXPECT_EQ(got.attribution->subsets, d.attribution->subsets);
    EXPECT_TRUE(store.DiagnosticsOfRun(run, false)["00"].thumbnails.empty());
    store.FinishRun(run, "finished");
  }
  ResultsStore merged(location);
  merged.MergeFrom(shard);
  const std::int64_t run = merged.Runs().at(0).id;
  std::map<std::string, SequenceDiagnostics> copied = merged.DiagnosticsOfRun(run, true);
  ASSERT_EQ(copied.size(), 1u);
  EXPECT_EQ(copied["00"].thumbnails.size(), 2u);
  EXPECT_EQ(copied["00"].worst_spans.size(), 2u);
  // Stored again without diagnostics: the old ones go with the old rows.
  const Scored again = MakeScored(run, "00", 3);
  merged.RecordSequence(again.record, again.segments, again.gt, again.estimate);
  EXPECT_TRUE(merged.DiagnosticsOfRun(run, true).empty());
}

// A store of schema version 2 (before sequence diagnostics) is migrated on
// open; its sequences read back without diagnostics.
TEST(ResultsStore, MigratesAVersionTwoStore) {
  const fs::path db = testing::MakeTempDir("store_v2") / "v2.db";
  std::int64_t run = 0;
  {
    ResultsStore store(db.string());
    run = store.BeginRun(TestRun("old"));
    const Scored a = MakeScored(run, "00", 5);
    store.RecordSequence(a.record, a.segments, a.gt, a.estimate);
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, kDropVersion4, nullptr, nullptr, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "DROP TABLE span_thumbnails; DROP TABLE sequence_diagnostics; PRAGMA user_version = 2",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  ResultsStore store(db.string());
  EXPECT_EQ(store.Sequences(run).size(), 1u);
  EXPECT_TRUE(store.DiagnosticsOfRun(run, true).empty());
  const Scored b = MakeScored(run, "01", 6);
  store.RecordSequence(b.record, b.segments, b.gt, b.estimate, MakeDiagnostics(b));
  EXPECT_EQ(store.DiagnosticsOfRun(run, false).size(), 1u);
}

TEST(ResultsStore, UnreadableDiagnosticsNameTheSequence) {
  const fs::path db = testing::MakeTempDir("store_bad_diagnostics") / "s.db";
  std::int64_t run = 0;
  {
    ResultsStore store(db.string());
    run = store.BeginRun(TestRun("m"));
    const Scored a = MakeScored(run, "scene-7", 7);
    store.RecordSequence(a.record, a.segments, a.gt, a.estimate, MakeDiagnostics(a));
  }
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw, "UPDATE sequence_diagnostics SET worst_spans_json = '[{\"rate\": 1}]'", nullptr, nullptr,
                         nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  ResultsStore store(db.string());
  try {
    store.DiagnosticsOfRun(run, false);
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sequence scene-7"));
    EXPECT_THAT(e.what(), HasSubstr("first_frame"));
  }
}

// A stored pose-error statistic that is not one (a hand edit, a foreign
// writer) is a StoreError naming the run, the sequence and the field.
TEST(ResultsStore, UnreadablePoseErrorsNameTheSequence) {
  const fs::path db = testing::MakeTempDir("store_bad_pose_errors") / "s.db";
  std::int64_t run = 0;
  {
    ResultsStore store(db.string());
    run = store.BeginRun(TestRun("m"));
    const Scored a = MakeScored(run, "scene-8", 8);
    store.RecordSequence(a.record, a.segments, a.gt, a.estimate);
  }
  for (const char* stored : {"'[1, 2]'", "'{\"ape\": {\"trans\": {\"count\": 2, \"rmse\": \"x\"}, \"rot\": {}}}'"}) {
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(raw, (std::string("UPDATE sequences SET pose_errors_json = ") + stored).c_str(), nullptr,
                           nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(raw);
    ResultsStore store(db.string());
    try {
      store.Sequences(run);
      FAIL() << "expected StoreError for " << stored;
    } catch (const StoreError& e) {
      EXPECT_THAT(e.what(), HasSubstr("run " + std::to_string(run) + ", sequence scene-8: pose_errors_json"));
    }
  }
}

TEST(ResultsStore, PostgresServerThatRefusesOrIsUnreachableIsOneLineWithThePasswordMasked) {
  for (const std::string& url : {std::string("postgresql://me:s3cret-pw@127.0.0.1:1/vobench"),
                                std::string("postgres://me@127.0.0.1:1/vobench?password=s3cret-pw&sslmode=disable")}) {
    try {
      ResultsStore store(url);
      FAIL() << "expected StoreError";
    } catch (const StoreError& e) {
      const std::string message = e.what();
      EXPECT_THAT(message, HasSubstr("cannot connect to the results store"));
      EXPECT_THAT(message, HasSubstr("127.0.0.1"));
      EXPECT_THAT(message, HasSubstr("***"));
      EXPECT_THAT(message, Not(HasSubstr("s3cret")));
      EXPECT_THAT(message, Not(HasSubstr("\n")));
    }
  }
}

TEST(ResultsStore, PostgresWrongPasswordIsOneLineWithoutThePassword) {
  VO_SKIP_WITHOUT_POSTGRES();
  const std::string url = testing::PostgresTestUrl();
  const std::string wrong = url.substr(0, url.find('@')) + ":not-the-password@" + url.substr(url.find('@') + 1);
  try {
    ResultsStore store(wrong);
    FAIL() << "expected StoreError";
  } catch (const StoreError& e) {
    EXPECT_THAT(e.what(), HasSubstr("password authentication failed"));
    EXPECT_THAT(e.what(), Not(HasSubstr("not-the-password")));
  }
}

TEST(StoreLocation, MasksPasswordsInUrlsOnly) {
  using store::HasPassword;
  using store::MaskPassword;
  EXPECT_EQ(MaskPassword("postgresql://u:p%40ss@db.lab:5432/vo"), "postgresql://u:***@db.lab:5432/vo");
  EXPECT_EQ(MaskPassword("postgresql://u@db.lab/vo?sslmode=require&password=x"),
            "postgresql://u@db.lab/vo?sslmode=require&password=***");
  EXPECT_EQ(MaskPassword("postgres://u:a@b@h/vo"), "postgres://u:***@h/vo");
  EXPECT_EQ(MaskPassword("postgresql://u@h/vo"), "postgresql://u@h/vo");
  EXPECT_EQ(MaskPassword("results/user:pw@x.db"), "results/user:pw@x.db");  // a file name, not a URL
  EXPECT_TRUE(HasPassword("postgresql://u:p@h/vo"));
  EXPECT_TRUE(HasPassword("postgresql://u@h/vo?password=p"));
  EXPECT_FALSE(HasPassword("postgresql://u@h/vo"));
  EXPECT_FALSE(HasPassword("postgresql://u:@h/vo"));
  EXPECT_EQ(store::RedactPassword("auth failed for p@ss and p%40ss", "postgresql://u:p%40ss@h/vo"),
            "auth failed for *** and ***");
}

}  // namespace
}  // namespace vo
