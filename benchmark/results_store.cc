#include "benchmark/results_store.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <set>
#include <thread>

#include "benchmark/store/postgres_connection.h"
#include "benchmark/store/schema.h"
#include "benchmark/store/sql_connection.h"
#include "benchmark/store/sqlite_connection.h"
#include "benchmark/store/store_location.h"
#include "metrics/evaluation_json.h"
#include "util/input_error.h"
#include "util/output_file.h"
#include "util/utc_time.h"

namespace vo {
namespace {

using store::Row;
using store::Value;

SequenceStatus ParseStatus(const std::string& s) {
  if (s == "failed") return SequenceStatus::kFailed;
  if (s == "timeout") return SequenceStatus::kTimeout;
  return SequenceStatus::kOk;
}

constexpr const char* kRunColumns =
    "id, method, method_kind, translation_scale, dataset, dataset_root, protocol, alignment, intrinsics, "
    "options_json, config_key, shard, tool_version, host, started_at, finished_at, status, trial_key";

RunRecord ReadRun(const Row& q) {
  RunRecord r;
  r.id = q.Int(0);
  r.method = q.Text(1);
  r.method_kind = q.Text(2);
  r.translation_scale = q.Text(3);
  r.dataset = q.Text(4);
  r.dataset_root = q.Text(5);
  r.protocol = q.Text(6);
  r.alignment = q.Text(7);
  r.intrinsics = q.Text(8);
  r.options = nlohmann::json::parse(q.Text(9), nullptr, false);
  r.config_key = q.Text(10);
  r.shard = q.Text(11);
  r.tool_version = q.Text(12);
  r.host = q.Text(13);
  r.started_at = q.Text(14);
  r.finished_at = q.Text(15);
  r.status = q.Text(16);
  r.trial_key = q.Text(17);
  return r;
}

// The sequences table's columns in the order RecordSequence binds and
// Sequences reads them: one REAL column per metric, named as the metric, so a
// new metric needs a migration that adds its column and nothing else here.
std::string SequenceColumns() {
  std::string columns = "run_id, sequence_id, status, reason, frames, tags_json, metadata_json";
  for (const MetricDefinition& m : MetricDefinitions()) columns += ", " + std::string(m.name);
  return columns + ", segments, privileged, alignment, elapsed_s, frames_per_s, pose_errors_json";
}

std::string Placeholders(std::size_t n) {
  std::string out = "?";
  for (std::size_t i = 1; i < n; ++i) out += ",?";
  return out;
}

std::vector<SegmentError> UnpackSegments(const std::vector<double>& rows) {
  std::vector<SegmentError> out;
  out.reserve(rows.size() / 6);
  for (std::size_t i = 0; i + 6 <= rows.size(); i += 6) {
    SegmentError s;
    s.first = static_cast<std::size_t>(rows[i]);
    s.last = static_cast<std::size_t>(rows[i + 1]);
    s.length_m = rows[i + 2];
    s.t_err = rows[i + 3];
    s.r_err = rows[i + 4];
    s.speed_mps = rows[i + 5];
    out.push_back(s);
  }
  return out;
}

// What stands at `path` when it is not a store file vo-bench can open, "" when
// it is a regular file or nothing.
std::string NotAStoreFile(const std::filesystem::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return "";
  if (S_ISREG(st.st_mode)) return "";
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (S_ISFIFO(st.st_mode)) return "is a FIFO (named pipe)";
  return "is not a regular file";
}

std::unique_ptr<store::Connection> Open(const std::string& location, ResultsStore::OpenMode mode) {
  if (store::IsPostgresUrl(location)) return store::OpenPostgres(location);
  // A mistyped scheme would otherwise become a file path SQLite cannot open.
  if (const std::size_t scheme = location.find("://"); scheme != std::string::npos && scheme > 0 &&
                                                       location.find('/') > scheme) {
    throw StoreError(store::MaskPassword(location) +
                     ": not a results store location; expected a SQLite file path or a postgresql:// URL");
  }
  if (const std::string what = NotAStoreFile(location); !what.empty()) {
    throw StoreError(location + ": " + what + "; expected a results store file (SQLite)");
  }
  if (mode == ResultsStore::OpenMode::kCreate) ResultsStore::CreateIfMissing(location);
  return store::OpenSqlite(location);
}

// Runs `attempt` until it does not meet the store busy, for up to `window_s`;
// the pause grows from 10 ms to 1 s, with a per-process offset so that
// writers that collided do not collide again in step.
void RetryWhileBusy(double window_s, const std::function<void()>& attempt) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(window_s);
  auto pause = std::chrono::milliseconds(10 + static_cast<int>(std::hash<std::thread::id>{}(std::this_thread::get_id()) % 10));
  for (;;) {
    try {
      attempt();
      return;
    } catch (const store::RetryableStoreError&) {
      if (std::chrono::steady_clock::now() + pause > deadline) throw;
    }
    std::this_thread::sleep_for(pause);
    pause = std::min(pause * 2, std::chrono::milliseconds(1000));
  }
}

}  // namespace

bool IsStoreUrl(const std::string& location) { return store::IsPostgresUrl(location); }

std::string DescribeStoreLocation(const std::string& location) {
  if (location.find("://") != std::string::npos) return store::MaskPassword(location);
  return std::filesystem::absolute(location).string();
}

std::string ToString(SequenceStatus status) {
  switch (status) {
    case SequenceStatus::kOk: return "ok";
    case SequenceStatus::kFailed: return "failed";
    case SequenceStatus::kTimeout: return "timeout";
  }
  return "failed";
}

SequenceEvaluation ToEvaluation(const SequenceRecord& r) {
  SequenceEvaluation e;
  e.sequence = r.sequence_id;
  e.alignment = ParseAlignment(r.alignment).value_or(Alignment::kNone);
  e.privileged = r.privileged;
  e.frames = r.frames;
  e.scores = r.scores;
  e.segments = r.segments;
  if (r.ape) e.ape = *r.ape;
  if (r.rpe) e.rpe = *r.rpe;
  return e;
}

std::string TrialGroup(const RunRecord& run) { return run.trial_key.empty() ? run.config_key : run.trial_key; }

bool ResultsStore::CreateStaged(const std::filesystem::path& path, const std::function<void(ResultsStore&)>& fill) {
  std::error_code ec;
  const std::filesystem::path temporary = TemporarySibling(path);
  const auto remove_staged = [&] {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) std::filesystem::remove(temporary.string() + suffix, ec);
  };
  bool published = true;
  try {
    try {
      ResultsStore staged(temporary.string(), OpenMode::kInPlace);
      fill(staged);
    } catch (const StoreError& e) {
      throw StoreError(path.string() + ": cannot create the results store; nothing was written (" + e.what() + ")");
    }
    if (::link(temporary.c_str(), path.c_str()) != 0) {
      if (errno != EEXIST) throw StoreError(path.string() + ": cannot create the results store: " + std::strerror(errno));
      published = false;
    }
  } catch (...) {
    remove_staged();
    throw;
  }
  remove_staged();
  return published;
}

void ResultsStore::CreateIfMissing(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec) || std::filesystem::is_symlink(path, ec)) return;
  CreateStaged(path, [](ResultsStore&) {});
}

void ResultsStore::Write(const std::string& location, const std::function<void(ResultsStore&)>& write) {
  std::error_code ec;
  if (!IsStoreUrl(location) && !std::filesystem::exists(location, ec) && !std::filesystem::is_symlink(location, ec)) {
    if (!CreateStaged(location, write)) {
      throw StoreError(location + ": cannot create the results store: another process created it meanwhile; "
                       "nothing was written, run the command again");
    }
    return;
  }
  ResultsStore store(location);
  write(store);
}

ResultsStore::ResultsStore(const std::string& location, OpenMode mode) : connection_(Open(location, mode)) {
  RetryWhileBusy(kRetryWindowS, [&] { store::Migrate(*connection_); });
}

ResultsStore::~ResultsStore() = default;

const std::string& ResultsStore::description() const { return connection_->description(); }
bool ResultsStore::is_postgres() const { return store::IsPostgresUrl(connection_->description()); }

void ResultsStore::Transaction(const std::function<void()>& body) {
  RetryWhileBusy(kRetryWindowS, [&] {
    connection_->Begin();
    try {
      body();
      connection_->Commit();
    } catch (...) {
      connection_->Rollback();
      throw;
    }
  });
}

std::int64_t ResultsStore::BeginRun(RunRecord run) {
  std::int64_t id = 0;
  Transaction([&] {
    id = connection_->Query(
                        "INSERT INTO runs (method, method_kind, translation_scale, dataset, dataset_root, protocol, "
                        "alignment, intrinsics, options_json, config_key, shard, tool_version, host, started_at, "
                        "finished_at, status, trial_key) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?) RETURNING id",
                        {run.method, run.method_kind, run.translation_scale, run.dataset, run.dataset_root, run.protocol,
                         run.alignment, run.intrinsics, run.options.dump(), run.config_key, run.shard,
                         run.tool_version, run.host, run.started_at, run.finished_at,
                         run.status.empty() ? std::string("running") : run.status, run.trial_key})
             .at(0)
             .Int(0);
  });
  return id;
}

void ResultsStore::FinishRun(std::int64_t run_id, const std::string& status) {
  Transaction([&] {
    connection_->Query("UPDATE runs SET status = ?, finished_at = ? WHERE id = ?", {status, UtcTimestamp(), run_id});
  });
}

std::optional<RunRecord> ResultsStore::LatestRun(const std::string& config_key, const std::string& shard) {
  const std::vector<Row> rows =
      connection_->Query(std::string("SELECT ") + kRunColumns +
                             " FROM runs WHERE config_key = ? AND shard = ? ORDER BY id DESC LIMIT 1",
                         {config_key, shard});
  if (rows.empty()) return std::nullopt;
  return ReadRun(rows[0]);
}

void ResultsStore::RecordSequence(const SequenceRecord& r, const std::vector<SegmentError>& segments,
                                  const Trajectory& gt, const Trajectory& estimate) {
  RecordSequence(r, segments, gt, estimate, SequenceDiagnostics{});
}

void ResultsStore::RecordSequence(const SequenceRecord& r, const std::vector<SegmentError>& segments,
                                  const Trajectory& gt, const Trajectory& estimate,
                                  const SequenceDiagnostics& diagnostics) {
  std::vector<Value> record = {r.run_id, r.sequence_id, ToString(r.status), r.reason,
                               static_cast<std::int64_t>(r.frames), r.tags.dump(), r.metadata.dump()};
  for (const MetricDefinition& m : MetricDefinitions()) record.push_back(store::OptionalValue(r.scores.*(m.field)));
  nlohmann::json pose_errors = nlohmann::json::object();
  if (r.ape) pose_errors["ape"] = ToJson(*r.ape);
  if (r.rpe) pose_errors["rpe"] = ToJson(*r.rpe);
  record.insert(record.end(), {static_cast<std::int64_t>(r.segments), std::int64_t{r.privileged ? 1 : 0}, r.alignment,
                               r.elapsed_s, r.frames_per_s, pose_errors.dump()});
  store::Blob segment_rows;
  if (!segments.empty()) {
    std::vector<double> rows;
    rows.reserve(segments.size() * 6);
    for (const SegmentError& s : segments) {
      rows.insert(rows.end(), {static_cast<double>(s.first), static_cast<double>(s.last), s.length_m, s.t_err, s.r_err,
                               s.speed_mps});
    }
    segment_rows = store::PackBlob(rows);
  }
  std::vector<std::vector<Value>> trajectories;
  for (const auto& [kind, trajectory] : {std::pair<const char*, const Trajectory*>{"gt", &gt}, {"estimate", &estimate}}) {
    if (trajectory->empty()) continue;
    std::vector<double> poses;
    poses.reserve(trajectory->size() * 12);
    for (const Rigid3d& p : trajectory->poses) {
      for (int row = 0; row < 3; ++row) {
        for (int col = 0; col < 4; ++col) poses.push_back(col < 3 ? p.rotation(row, col) : p.translation(row));
      }
    }
    trajectories.push_back({r.run_id, r.sequence_id, std::string(kind), store::PackBlob(poses),
                            store::PackBlob(trajectory->t_ns), store::PackBlob(trajectory->frame_ids)});
  }
  const std::string insert =
      "INSERT INTO sequences (" + SequenceColumns() + ") VALUES (" + Placeholders(record.size()) + ")";
  Transaction([&] {
    // A sequence stored again replaces its rows (the delete cascades to its
    // segments and trajectories): the same statements on both engines.
    connection_->Query("DELETE FROM sequences WHERE run_id = ? AND sequence_id = ?", {r.run_id, r.sequence_id});
    connection_->Query(insert, record);
    if (!segments.empty()) {
      connection_->Query("INSERT INTO segment_errors (run_id, sequence_id, rows) VALUES (?,?,?)",
                         {r.run_id, r.sequence_id, segment_rows});
    }
    for (const std::vector<Value>& t : trajectories) {
      connection_->Query(
          "INSERT INTO trajectories (run_id, sequence_id, kind, poses, t_ns, frame_ids) VALUES (?,?,?,?,?,?)", t);
    }
    if (!diagnostics.empty()) InsertDiagnostics(r.run_id, r.sequence_id, diagnostics);
  });
}

void ResultsStore::InsertDiagnostics(std::int64_t run_id, const std::string& sequence_id,
                                     const SequenceDiagnostics& d) {
  const nlohmann::json attribution = d.attribution ? ToJson(*d.attribution) : nlohmann::json(nullptr);
  connection_->Query(
      "INSERT INTO sequence_diagnostics (run_id, sequence_id, frame_tags_json, attribution_json, worst_spans_json) "
      "VALUES (?,?,?,?,?)",
      {run_id, sequence_id, ToJson(d.frame_tags).dump(), attribution.dump(), ToJson(d.worst_spans).dump()});
  for (const SpanThumbnail& t : d.thumbnails) {
    connection_->Query("INSERT INTO span_thumbnails (run_id, sequence_id, span, frame, jpeg) VALUES (?,?,?,?,?)",
                       {run_id, sequence_id, static_cast<std::int64_t>(t.span), t.frame, store::PackBlob(t.jpeg)});
  }
}

std::map<std::string, SequenceDiagnostics> ResultsStore::DiagnosticsOfRun(std::int64_t run_id, bool with_thumbnails) {
  std::map<std::string, SequenceDiagnostics> out;
  for (const Row& r : connection_->Query("SELECT sequence_id, frame_tags_json, attribution_json, worst_spans_json "
                                         "FROM sequence_diagnostics WHERE run_id = ?",
                                         {run_id})) {
    const std::string where = description() + ": run " + std::to_string(run_id) + ", sequence " + r.Text(0);
    auto parse = [&](std::size_t c, const char* column) {
      const nlohmann::json j = nlohmann::json::parse(r.Text(c), nullptr, false);
      if (j.is_discarded()) throw StoreError(where + ": " + column + " is not JSON");
      return j;
    };
    SequenceDiagnostics d;
    try {
      d.frame_tags = FrameTagsFromJson(parse(1, "frame_tags_json"), where);
      const nlohmann::json attribution = parse(2, "attribution_json");
      if (!attribution.is_null()) d.attribution = SequenceDriftAttributionFromJson(attribution, where);
      d.worst_spans = WorstSpansFromJson(parse(3, "worst_spans_json"), where);
    } catch (const StoreError&) {
      throw;
    } catch (const InputError& e) {
      throw StoreError(e.what());
    }
    out[r.Text(0)] = std::move(d);
  }
  if (with_thumbnails) {
    for (const Row& r : connection_->Query(
             "SELECT sequence_id, span, frame, jpeg FROM span_thumbnails WHERE run_id = ? ORDER BY sequence_id, span",
             {run_id})) {
      SpanThumbnail t;
      t.span = static_cast<std::size_t>(r.Int(1));
      t.frame = r.Int(2);
      t.jpeg = r.Unpack<std::uint8_t>(3);
      out[r.Text(0)].thumbnails.push_back(std::move(t));
    }
  }
  return out;
}

std::vector<std::string> ResultsStore::StoredSequences(std::int64_t run_id) {
  std::vector<std::string> out;
  for (const Row& r : connection_->Query("SELECT sequence_id FROM sequences WHERE run_id = ? ORDER BY sequence_id",
                                         {run_id})) {
    out.push_back(r.Text(0));
  }
  return out;
}

std::vector<RunRecord> ResultsStore::Runs() {
  std::vector<RunRecord> out;
  for (const Row& r : connection_->Query(std::string("SELECT ") + kRunColumns + " FROM runs ORDER BY id", {})) {
    out.push_back(ReadRun(r));
  }
  return out;
}

std::vector<SequenceRecord> ResultsStore::Sequences(std::int64_t run_id) {
  const std::vector<Row> rows = connection_->Query(
      "SELECT " + SequenceColumns() + " FROM sequences WHERE run_id = ? ORDER BY sequence_id", {run_id});
  std::vector<SequenceRecord> out;
  out.reserve(rows.size());
  for (const Row& q : rows) {
    SequenceRecord r;
    r.run_id = q.Int(0);
    r.sequence_id = q.Text(1);
    r.status = ParseStatus(q.Text(2));
    r.reason = q.Text(3);
    r.frames = static_cast<std::size_t>(q.Int(4));
    r.tags = nlohmann::json::parse(q.Text(5), nullptr, false);
    r.metadata = nlohmann::json::parse(q.Text(6), nullptr, false);
    std::size_t c = 7;
    for (const MetricDefinition& m : MetricDefinitions()) r.scores.*(m.field) = q.OptionalDouble(c++);
    r.segments = static_cast<std::size_t>(q.Int(c));
    r.privileged = q.Int(c + 1) != 0;
    r.alignment = q.Text(c + 2);
    r.elapsed_s = q.Double(c + 3);
    r.frames_per_s = q.Double(c + 4);
    const std::string where = description() + ": run " + std::to_string(r.run_id) + ", sequence " + r.sequence_id;
    const nlohmann::json pose_errors = nlohmann::json::parse(q.Text(c + 5), nullptr, false);
    if (!pose_errors.is_object()) throw StoreError(where + ": pose_errors_json is not a JSON object");
    try {
      if (pose_errors.contains("ape")) r.ape = ApeFromJson(pose_errors["ape"], where + ": pose_errors_json.ape");
      if (pose_errors.contains("rpe")) r.rpe = RpeFromJson(pose_errors["rpe"], where + ": pose_errors_json.rpe");
    } catch (const InputError& e) {
      throw StoreError(e.what());
    }
    out.push_back(std::move(r));
  }
  return out;
}

std::vector<SegmentError> ResultsStore::Segments(std::int64_t run_id, const std::string& sequence_id) {
  const std::vector<Row> rows = connection_->Query(
      "SELECT rows FROM segment_errors WHERE run_id = ? AND sequence_id = ?", {run_id, sequence_id});
  if (rows.empty()) return {};
  return UnpackSegments(rows[0].Unpack<double>(0));
}

std::map<std::string, std::vector<SegmentError>> ResultsStore::SegmentsOfRun(std::int64_t run_id) {
  std::map<std::string, std::vector<SegmentError>> out;
  for (const Row& r : connection_->Query("SELECT sequence_id, rows FROM segment_errors WHERE run_id = ?", {run_id})) {
    out[r.Text(0)] = UnpackSegments(r.Unpack<double>(1));
  }
  return out;
}

Trajectory ResultsStore::LoadTrajectory(std::int64_t run_id, const std::string& sequence_id, const std::string& kind) {
  const std::vector<Row> rows = connection_->Query(
      "SELECT poses, t_ns, frame_ids FROM trajectories WHERE run_id = ? AND sequence_id = ? AND kind = ?",
      {run_id, sequence_id, kind});
  Trajectory t;
  if (rows.empty()) return t;
  const std::vector<double> poses = rows[0].Unpack<double>(0);
  for (std::size_t i = 0; i + 12 <= poses.size(); i += 12) {
    Rigid3d p;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) p.rotation(row, col) = poses[i + static_cast<std::size_t>(row * 4 + col)];
      p.translation(row) = poses[i + static_cast<std::size_t>(row * 4 + 3)];
    }
    t.poses.push_back(p);
  }
  t.t_ns = rows[0].Unpack<std::int64_t>(1);
  t.frame_ids = rows[0].Unpack<std::int64_t>(2);
  return t;
}

std::size_t ResultsStore::MergeFrom(const std::string& other, MergeSummary* summary) {
  ResultsStore source(other);  // validates and migrates the other store
  MergeSummary done;
  for (const RunRecord& run : source.Runs()) {
    const std::vector<Row> existing = connection_->Query(
        "SELECT id, status, finished_at FROM runs WHERE config_key = ? AND shard = ? AND started_at = ? AND host = ? "
        "ORDER BY id LIMIT 1",
        {run.config_key, run.shard, run.started_at, run.host});
    std::int64_t id = 0;
    std::set<std::string> present;
    bool changed = false;
    if (existing.empty()) {
      // Created with the source's status only once every sequence is in:
      // a merge killed half-way leaves a run that the next merge completes.
      RunRecord copy = run;
      copy.status = "running";
      copy.finished_at.clear();
      id = BeginRun(copy);
      ++done.runs_copied;
    } else {
      id = existing[0].Int(0);
      for (const std::string& s : StoredSequences(id)) present.insert(s);
      changed = existing[0].Text(1) != run.status || existing[0].Text(2) != run.finished_at;
    }
    // One sequence per transaction, as the runner writes them: a merge of a
    // large shard never holds the write lock for long.
    std::map<std::string, std::vector<SegmentError>> segments_of_run = source.SegmentsOfRun(run.id);
    std::map<std::string, SequenceDiagnostics> diagnostics_of_run = source.DiagnosticsOfRun(run.id, true);
    for (SequenceRecord s : source.Sequences(run.id)) {
      if (present.count(s.sequence_id) > 0) continue;
      const std::vector<SegmentError>& segments = segments_of_run[s.sequence_id];
      const Trajectory gt = source.LoadTrajectory(run.id, s.sequence_id, "gt");
      const Trajectory est = source.LoadTrajectory(run.id, s.sequence_id, "estimate");
      s.run_id = id;
      RecordSequence(s, segments, gt, est, diagnostics_of_run[s.sequence_id]);
      ++done.sequences_copied;
      changed = true;
    }
    Transaction([&] {
      connection_->Query("UPDATE runs SET status = ?, finished_at = ? WHERE id = ?", {run.status, run.finished_at, id});
    });
    if (!existing.empty() && changed) ++done.runs_updated;
  }
  if (summary != nullptr) *summary = done;
  return done.runs_copied;
}

std::int64_t ResultsStore::BeginSubmission(const SubmissionRecord& s) {
  std::int64_t id = 0;
  Transaction([&] {
    id = connection_->Query(
                        "INSERT INTO submissions (scheduler, array_job, merge_job, tasks, directory, "
                        "run_arguments_json, submitted_at, merged_at) VALUES (?,?,?,?,?,?,?,?) RETURNING id",
                        {s.scheduler, s.array_job, s.merge_job, static_cast<std::int64_t>(s.tasks), s.directory,
                         s.run_arguments.dump(), s.submitted_at.empty() ? UtcTimestamp() : s.submitted_at, s.merged_at})
             .at(0)
             .Int(0);
  });
  return id;
}

void ResultsStore::SetSubmissionJobs(std::int64_t id, const std::string& array_job, const std::string& merge_job) {
  Transaction([&] {
    connection_->Query("UPDATE submissions SET array_job = ?, merge_job = ? WHERE id = ?", {array_job, merge_job, id});
  });
}

void ResultsStore::DeleteSubmission(std::int64_t id) {
  Transaction([&] {
    connection_->Query("DELETE FROM submission_shards WHERE submission_id = ?", {id});
    connection_->Query("DELETE FROM submissions WHERE id = ?", {id});
  });
}

void ResultsStore::RecordShardOutcomes(std::int64_t id, const std::vector<ShardOutcome>& shards) {
  Transaction([&] {
    if (connection_->Query("SELECT id FROM submissions WHERE id = ?", {id}).empty()) {
      throw StoreError(description() + ": no submission " + std::to_string(id) +
                       " in this store; expected the store that `vo-bench submit` recorded it in");
    }
    connection_->Query("DELETE FROM submission_shards WHERE submission_id = ?", {id});
    for (const ShardOutcome& o : shards) {
      connection_->Query(
          "INSERT INTO submission_shards (submission_id, shard, store, state, detail, stored, selected, ok, failed) "
          "VALUES (?,?,?,?,?,?,?,?,?)",
          {id, static_cast<std::int64_t>(o.shard), o.store, o.state, o.detail, static_cast<std::int64_t>(o.stored),
           o.selected ? Value(static_cast<std::int64_t>(*o.selected)) : Value(), static_cast<std::int64_t>(o.ok),
           static_cast<std::int64_t>(o.failed)});
    }
    connection_->Query("UPDATE submissions SET merged_at = ? WHERE id = ?", {UtcTimestamp(), id});
  });
}

std::vector<SubmissionRecord> ResultsStore::Submissions() {
  std::vector<SubmissionRecord> out;
  for (const Row& r : connection_->Query("SELECT id, scheduler, array_job, merge_job, tasks, directory, "
                                         "run_arguments_json, submitted_at, merged_at FROM submissions ORDER BY id",
                                         {})) {
    SubmissionRecord s;
    s.id = r.Int(0);
    s.scheduler = r.Text(1);
    s.array_job = r.Text(2);
    s.merge_job = r.Text(3);
    s.tasks = static_cast<std::size_t>(r.Int(4));
    s.directory = r.Text(5);
    s.run_arguments = nlohmann::json::parse(r.Text(6), nullptr, false);
    s.submitted_at = r.Text(7);
    s.merged_at = r.Text(8);
    for (const Row& q : connection_->Query("SELECT shard, store, state, detail, stored, selected, ok, failed "
                                           "FROM submission_shards WHERE submission_id = ? ORDER BY shard",
                                           {s.id})) {
      ShardOutcome o;
      o.shard = static_cast<std::size_t>(q.Int(0));
      o.store = q.Text(1);
      o.state = q.Text(2);
      o.detail = q.Text(3);
      o.stored = static_cast<std::size_t>(q.Int(4));
      if (!q.IsNull(5)) o.selected = static_cast<std::size_t>(q.Int(5));
      o.ok = static_cast<std::size_t>(q.Int(6));
      o.failed = static_cast<std::size_t>(q.Int(7));
      s.shards.push_back(std::move(o));
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace vo
