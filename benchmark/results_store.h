#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "benchmark/sequence_diagnostics.h"
#include "metrics/protocol.h"
#include "metrics/scores.h"
#include "metrics/trajectory.h"
#include "util/input_error.h"

namespace vo {

namespace store {
class Connection;  // the engine behind the store (benchmark/store/sql_connection.h)
}  // namespace store

// One `vo-bench run` (or one shard of it).
struct RunRecord {
  std::int64_t id = 0;
  std::string method;
  std::string method_kind;        // builtin, shared_library, process, predictions, imported
  std::string translation_scale;  // metric, up-to-scale
  std::string dataset;
  std::string dataset_root;
  std::string protocol;   // Protocol::Id()
  std::string alignment;  // ToString(Alignment)
  std::string intrinsics; // gt, none, noisy:0.1 ...
  nlohmann::json options = nlohmann::json::object();
  std::string config_key;  // equal for shards of the same configuration
  // Equal for repeated trials: the configuration without its seed (the run's
  // --seed and a method option "seed"). Empty in runs stored before schema
  // version 4, which count as the only trial of their configuration.
  std::string trial_key;
  std::string shard;       // "i/n" or ""
  std::string tool_version;
  std::string host;
  std::string started_at;   // ISO 8601 UTC
  std::string finished_at;  // empty while running
  std::string status;       // running, finished, interrupted
};

enum class SequenceStatus { kOk, kFailed, kTimeout };
std::string ToString(SequenceStatus status);  // ok, failed, timeout

struct SequenceRecord {
  std::int64_t run_id = 0;
  std::string sequence_id;
  SequenceStatus status = SequenceStatus::kOk;
  std::string reason;  // why it failed
  std::size_t frames = 0;
  nlohmann::json tags = nlohmann::json::object();  // key -> value
  nlohmann::json metadata = nlohmann::json::object();
  Scores scores;
  // Full statistics of the pose errors, the RPE with its options; absent for
  // imported results and rows stored before schema version 4.
  std::optional<ApeResult> ape;
  std::optional<RpeResult> rpe;
  std::size_t segments = 0;
  bool privileged = false;
  std::string alignment;
  double elapsed_s = 0;
  double frames_per_s = 0;
};

// The run's trial group: its trial_key, or its config_key for a run stored
// before trial keys existed.
std::string TrialGroup(const RunRecord& run);

// The store cannot do what was asked: it cannot be opened or migrated (a
// file that is not a store, an unreachable or refusing PostgreSQL server,
// wrong credentials), a write failed (disk full, still locked after the busy
// timeout and the retries), or it was written by a newer vo-bench. Distinct
// from InputError (bad user files) so that the runner stops the whole run on
// it, instead of failing one sequence, and never loses results silently. An
// InputError still, for the command line: one line naming the store (a URL's
// password masked).
class StoreError : public InputError {
 public:
  using InputError::InputError;
};

// A stored ok sequence as the protocol's aggregation takes it (metrics,
// segment count, alignment; no segment errors).
SequenceEvaluation ToEvaluation(const SequenceRecord& record);

// A store location that is a PostgreSQL URL (postgresql:// or postgres://)
// rather than a SQLite file.
bool IsStoreUrl(const std::string& location);
// The location as messages and records show it: a file's absolute path, or
// the URL with its password masked.
std::string DescribeStoreLocation(const std::string& location);

// What the merge job of a cluster submission found for one shard.
struct ShardOutcome {
  std::size_t shard = 0;
  std::string store;   // the shard's store
  std::string state;   // done, failed
  std::string detail;  // why it failed ("no shard store", "run interrupted: 2 of 3 sequences stored"...)
  std::size_t stored = 0;                // sequences in the shard's run (ok or failed)
  std::optional<std::size_t> selected;   // sequences the shard set out to score, when recorded
  std::size_t ok = 0;
  std::size_t failed = 0;                // stored failed or timeout
};

// One `vo-bench submit`: a scheduler job array of shard tasks, each with its
// own store in `directory`, and the merge job that depends on it.
struct SubmissionRecord {
  std::int64_t id = 0;
  std::string scheduler;   // slurm
  std::string array_job;   // the scheduler's job id of the array; empty until submitted
  std::string merge_job;   // the merge job's id
  std::size_t tasks = 0;
  std::string directory;   // batch scripts, shards/, logs/
  nlohmann::json run_arguments = nlohmann::json::array();  // of `vo-bench run`, without --db, --shard, --resume
  std::string submitted_at;
  std::string merged_at;   // empty until the merge job has run
  std::vector<ShardOutcome> shards;  // from the newest merge; empty before it
};

// What MergeFrom did.
struct MergeSummary {
  std::size_t runs_copied = 0;   // runs new to this store
  std::size_t runs_updated = 0;  // runs already here that got sequences or a new status
  std::size_t sequences_copied = 0;
};

// The results store, behind one interface for two engines:
//  - a SQLite file (the default; any path): WAL journal, a busy timeout and
//    whole-transaction retries, so several processes on one machine write
//    one file at once without losing or duplicating a row;
//  - a PostgreSQL database (a postgresql:// or postgres:// URL), for a team
//    or a cluster: many writers on many hosts.
// Both hold the same schema (benchmark/store/schema.cc), versioned and
// migrated on open, with one transaction per sequence: runs, per-sequence
// status and metrics, per-segment errors and the GT and estimated
// trajectories, so reports can be recomputed under another protocol without
// rerunning a method and a killed run resumes where it stopped.
class ResultsStore {
 public:
  static constexpr int kSchemaVersion = 4;

  // How a missing store file comes about: kCreate writes the schema under a
  // temporary name and links it into place (CreateIfMissing), so that a file
  // at the location is always a complete store; kInPlace lets SQLite create
  // the file itself, for a store that its caller fills under a temporary name
  // and publishes (import into a new store). A PostgreSQL URL ignores it.
  enum class OpenMode { kCreate, kInPlace };

  // Opens or creates the store at `location` (a file path or a PostgreSQL
  // URL); throws StoreError naming it on any failure (a directory or a FIFO,
  // not a SQLite file, a newer schema than this tool knows, a server that
  // cannot be reached or refuses the credentials...). Every other member
  // throws StoreError when the engine fails; SQLite's errors carry the
  // system's reason ("disk I/O error (No space left on device)").
  explicit ResultsStore(const std::string& location, OpenMode mode = OpenMode::kCreate);
  ~ResultsStore();
  // Creates the SQLite store at `path` complete or not at all: `fill` gets
  // the store opened under a temporary name beside `path` (schema included);
  // when it returns, the file is linked into place, so a full disk or a crash
  // leaves nothing (not an empty file that the next command takes for a
  // store). False when another process created `path` meanwhile (link()
  // keeps theirs; what `fill` wrote is dropped). StoreError naming `path`
  // with the reason otherwise; nothing remains then either.
  static bool CreateStaged(const std::filesystem::path& path, const std::function<void(ResultsStore&)>& fill);
  // An empty store at `path` when nothing is there (CreateStaged).
  static void CreateIfMissing(const std::filesystem::path& path);
  // Runs `write` on the store at `location`: an existing store (or a
  // PostgreSQL URL) is opened and written in place; a new SQLite file is
  // created by CreateStaged, so a failure half-way leaves no store file
  // (import and eval --db). StoreError when another process created the
  // file meanwhile: nothing was written then, the command can be rerun.
  static void Write(const std::string& location, const std::function<void(ResultsStore&)>& write);
  ResultsStore(const ResultsStore&) = delete;
  ResultsStore& operator=(const ResultsStore&) = delete;

  // The location for messages: the path, or the URL with its password masked.
  const std::string& description() const;
  bool is_postgres() const;

  std::int64_t BeginRun(RunRecord run);
  void FinishRun(std::int64_t run_id, const std::string& status);
  // The newest run with this configuration and shard, whatever its status,
  // for --resume: an unfinished one is continued, a finished one has nothing
  // left to do.
  std::optional<RunRecord> LatestRun(const std::string& config_key, const std::string& shard);

  // Stores one scored sequence atomically: its record, its segment errors and
  // both trajectories (either may be empty). A sequence stored again replaces
  // the earlier rows.
  void RecordSequence(const SequenceRecord& record, const std::vector<SegmentError>& segments,
                      const Trajectory& gt, const Trajectory& estimate);
  // The same with the sequence's diagnostics (frame tags, drift
  // attribution, worst spans, thumbnails), in the same transaction.
  void RecordSequence(const SequenceRecord& record, const std::vector<SegmentError>& segments,
                      const Trajectory& gt, const Trajectory& estimate, const SequenceDiagnostics& diagnostics);
  // Sequences already stored for a run (ok or failed), for --resume.
  std::vector<std::string> StoredSequences(std::int64_t run_id);

  std::vector<RunRecord> Runs();
  std::vector<SequenceRecord> Sequences(std::int64_t run_id);
  std::vector<SegmentError> Segments(std::int64_t run_id, const std::string& sequence_id);
  // Every stored segment list of a run in one query: sequence id -> segments.
  std::map<std::string, std::vector<SegmentError>> SegmentsOfRun(std::int64_t run_id);
  // Every stored diagnostics of a run: sequence id -> diagnostics (sequences
  // stored without any are missing). Thumbnails only when asked for.
  // Throws StoreError naming the sequence for an entry this version cannot
  // read.
  std::map<std::string, SequenceDiagnostics> DiagnosticsOfRun(std::int64_t run_id, bool with_thumbnails);
  // kind: "gt" or "estimate"; empty when not stored.
  Trajectory LoadTrajectory(std::int64_t run_id, const std::string& sequence_id, const std::string& kind);

  // Copies every run of the store at `other` (with its sequences, segments,
  // trajectories) into this store under new run ids; returns the number of
  // runs new to this store. A run already here (same config_key, shard,
  // started_at and host: the same run merged before) gets the sequences it
  // lacks and the source's status, so merging a shard again after it was
  // resumed completes it without duplicating a row.
  std::size_t MergeFrom(const std::string& other, MergeSummary* summary = nullptr);

  // Cluster submissions (`vo-bench submit`, `vo-bench status`).
  std::int64_t BeginSubmission(const SubmissionRecord& submission);
  void SetSubmissionJobs(std::int64_t id, const std::string& array_job, const std::string& merge_job);
  void DeleteSubmission(std::int64_t id);  // a submission the scheduler refused
  // The merge job's findings, replacing earlier ones; sets merged_at.
  void RecordShardOutcomes(std::int64_t id, const std::vector<ShardOutcome>& shards);
  std::vector<SubmissionRecord> Submissions();

 private:
  // Runs `body` as one write transaction: committed when it returns, rolled
  // back when it throws. A transaction that meets the store busy (SQLite
  // locked past its busy timeout, a PostgreSQL serialization failure) is
  // rolled back and run again, with a growing pause, for up to
  // kRetryWindowS; `body` must therefore only write through the store.
  void Transaction(const std::function<void()>& body);
  // Inside RecordSequence's transaction.
  void InsertDiagnostics(std::int64_t run_id, const std::string& sequence_id, const SequenceDiagnostics& diagnostics);
  static constexpr double kRetryWindowS = 600;

  std::unique_ptr<store::Connection> connection_;
};

}  // namespace vo
