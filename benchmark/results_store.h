#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/protocol.h"
#include "metrics/scores.h"
#include "metrics/trajectory.h"
#include "util/input_error.h"

struct sqlite3;

namespace vo {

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
  std::size_t segments = 0;
  bool privileged = false;
  std::string alignment;
  double elapsed_s = 0;
  double frames_per_s = 0;
};

// The store cannot do what was asked: it cannot be opened or migrated, a
// write failed (disk full, locked past the busy timeout), or it was written
// by a newer vo-bench. Distinct from InputError (bad user files) so that the
// runner stops the whole run on it, instead of failing one sequence, and
// never loses results silently. An InputError still, for the command line:
// one line naming the store file.
class StoreError : public InputError {
 public:
  using InputError::InputError;
};

// A stored ok sequence as the protocol's aggregation takes it (metrics,
// segment count, alignment; no segment errors).
SequenceEvaluation ToEvaluation(const SequenceRecord& record);

// The results store: one SQLite file (WAL, one transaction per sequence),
// schema versioned through PRAGMA user_version and migrated on open. Keeps
// runs, per-sequence status and metrics, per-segment errors and the GT and
// estimated trajectories, so reports can be recomputed under another
// protocol without rerunning a method. Several processes may write one file.
class ResultsStore {
 public:
  static constexpr int kSchemaVersion = 1;

  // Opens or creates; throws StoreError naming the file on any failure
  // (not a SQLite file, a newer schema than this tool knows, locked...).
  // Every other member throws StoreError when SQLite fails.
  // How a missing store file comes about: kCreate writes the schema under a
  // temporary name and links it into place (CreateIfMissing); kInPlace lets
  // SQLite create the file at `path` itself, for a store that its caller
  // fills under a temporary name and publishes (import into a new store).
  enum class OpenMode { kCreate, kInPlace };

  // A path that is a directory or a FIFO is refused with a StoreError saying
  // so. A new store is created complete or not at all (CreateIfMissing).
  explicit ResultsStore(const std::filesystem::path& path);
  ResultsStore(const std::filesystem::path& path, OpenMode mode);
  ~ResultsStore();
  // Creates an empty store at `path` (schema included) when nothing is there:
  // written under a temporary name and linked into place.
  static void CreateIfMissing(const std::filesystem::path& path);
  ResultsStore(const ResultsStore&) = delete;
  ResultsStore& operator=(const ResultsStore&) = delete;

  const std::filesystem::path& path() const { return path_; }

  std::int64_t BeginRun(RunRecord run);
  void FinishRun(std::int64_t run_id, const std::string& status);
  // The newest run with this configuration that is not finished, for --resume.
  std::optional<RunRecord> FindResumableRun(const std::string& config_key, const std::string& shard);

  // Stores one scored sequence atomically: its record, its segment errors and
  // both trajectories (either may be empty).
  void RecordSequence(const SequenceRecord& record, const std::vector<SegmentError>& segments,
                      const Trajectory& gt, const Trajectory& estimate);
  // Sequences already stored for a run (ok or failed), for --resume.
  std::vector<std::string> StoredSequences(std::int64_t run_id);

  std::vector<RunRecord> Runs();
  std::vector<SequenceRecord> Sequences(std::int64_t run_id);
  std::vector<SegmentError> Segments(std::int64_t run_id, const std::string& sequence_id);
  // Every stored segment list of a run in one query: sequence id -> segments.
  std::map<std::string, std::vector<SegmentError>> SegmentsOfRun(std::int64_t run_id);
  // kind: "gt" or "estimate"; empty when not stored.
  Trajectory LoadTrajectory(std::int64_t run_id, const std::string& sequence_id, const std::string& kind);

  // Copies every run of `other` (with its sequences, segments, trajectories)
  // into this store under new run ids; returns the number of runs copied.
  // Runs already present (same config_key, shard, started_at and host) are
  // skipped, so merging the same shard twice copies it once.
  std::size_t MergeFrom(const std::filesystem::path& other);

 private:
  void Execute(const std::string& sql);
  void Migrate();

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace vo
