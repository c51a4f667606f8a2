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
#include "metrics/trajectory.h"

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
  std::optional<double> t_err, r_err, ate, s_err, s_err_printed;
  std::size_t segments = 0;
  bool privileged = false;
  std::string alignment;
  double elapsed_s = 0;
  double frames_per_s = 0;
};

// "YYYY-MM-DDTHH:MM:SSZ" now, the form the store keeps times in.
std::string UtcTimestamp();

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

  // Opens or creates; throws InputError naming the file on any failure
  // (not a SQLite file, a newer schema than this tool knows, locked...).
  explicit ResultsStore(const std::filesystem::path& path);
  ~ResultsStore();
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
  // Runs already present (same config_key, shard and started_at) are skipped.
  std::size_t MergeFrom(const std::filesystem::path& other);

 private:
  void Execute(const std::string& sql);
  void Migrate();

  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

}  // namespace vo
