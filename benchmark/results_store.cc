#include "benchmark/results_store.h"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "util/input_error.h"
#include "util/output_file.h"

namespace vo {
namespace {

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& where) : db_(db), where_(where) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) Fail("prepare");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, std::int64_t v) { return Check(sqlite3_bind_int64(stmt_, i, v)); }
  Statement& Bind(int i, const std::string& v) {
    return Check(sqlite3_bind_text(stmt_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& Bind(int i, const std::optional<double>& v) {
    return Check(v ? sqlite3_bind_double(stmt_, i, *v) : sqlite3_bind_null(stmt_, i));
  }
  Statement& BindDouble(int i, double v) { return Check(sqlite3_bind_double(stmt_, i, v)); }
  Statement& BindBlob(int i, const void* data, std::size_t bytes) {
    // An empty vector's data() may be null, which SQLite would store as NULL.
    if (bytes == 0) return Check(sqlite3_bind_zeroblob(stmt_, i, 0));
    return Check(sqlite3_bind_blob64(stmt_, i, data, bytes, SQLITE_TRANSIENT));
  }
  // True while a row is available.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail("step");
    return false;
  }
  std::int64_t Int(int c) const { return sqlite3_column_int64(stmt_, c); }
  double Double(int c) const { return sqlite3_column_double(stmt_, c); }
  std::optional<double> OptionalDouble(int c) const {
    if (sqlite3_column_type(stmt_, c) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(stmt_, c);
  }
  std::string Text(int c) const {
    const unsigned char* t = sqlite3_column_text(stmt_, c);
    return t == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(t));
  }
  template <typename T>
  std::vector<T> Blob(int c) const {
    const void* data = sqlite3_column_blob(stmt_, c);
    const auto bytes = static_cast<std::size_t>(sqlite3_column_bytes(stmt_, c));
    std::vector<T> out(bytes / sizeof(T));
    if (data != nullptr && !out.empty()) std::memcpy(out.data(), data, out.size() * sizeof(T));
    return out;
  }

 private:
  Statement& Check(int rc) {
    if (rc != SQLITE_OK) Fail("bind");
    return *this;
  }
  [[noreturn]] void Fail(const char* what) const {
    std::string message = sqlite3_errmsg(db_);
    if (const int system = sqlite3_system_errno(db_); system != 0) message += " (" + std::string(std::strerror(system)) + ")";
    throw StoreError(where_ + ": results store " + what + " failed: " + message);
  }
  sqlite3* db_;
  std::string where_;
  sqlite3_stmt* stmt_ = nullptr;
};

// Schema migrations, index i brings the store from version i to i + 1.
const char* const kMigrations[] = {
    R"sql(
CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  method TEXT NOT NULL, method_kind TEXT NOT NULL, translation_scale TEXT NOT NULL,
  dataset TEXT NOT NULL, dataset_root TEXT NOT NULL, protocol TEXT NOT NULL, alignment TEXT NOT NULL,
  intrinsics TEXT NOT NULL, options_json TEXT NOT NULL, config_key TEXT NOT NULL, shard TEXT NOT NULL,
  tool_version TEXT NOT NULL, host TEXT NOT NULL, started_at TEXT NOT NULL, finished_at TEXT NOT NULL,
  status TEXT NOT NULL);
CREATE INDEX runs_config ON runs(config_key, shard);
CREATE TABLE sequences (
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  sequence_id TEXT NOT NULL, status TEXT NOT NULL, reason TEXT NOT NULL, frames INTEGER NOT NULL,
  tags_json TEXT NOT NULL, metadata_json TEXT NOT NULL,
  t_err REAL, r_err REAL, ate REAL, s_err REAL, s_err_printed REAL,
  segments INTEGER NOT NULL, privileged INTEGER NOT NULL, alignment TEXT NOT NULL,
  elapsed_s REAL NOT NULL, frames_per_s REAL NOT NULL,
  PRIMARY KEY (run_id, sequence_id));
-- Per-segment errors as packed little-endian float64 rows of
-- (first, last, length_m, t_err m/m, r_err rad/m, speed m/s): a 1e6-frame
-- sequence has ~8e5 segments, too many for one row each.
CREATE TABLE segment_errors (
  run_id INTEGER NOT NULL, sequence_id TEXT NOT NULL, rows BLOB NOT NULL,
  PRIMARY KEY (run_id, sequence_id),
  FOREIGN KEY (run_id, sequence_id) REFERENCES sequences(run_id, sequence_id) ON DELETE CASCADE);
-- Trajectories as packed float64 3x4 row-major poses, int64 stamps and ids.
CREATE TABLE trajectories (
  run_id INTEGER NOT NULL, sequence_id TEXT NOT NULL, kind TEXT NOT NULL,
  poses BLOB NOT NULL, t_ns BLOB NOT NULL, frame_ids BLOB NOT NULL,
  PRIMARY KEY (run_id, sequence_id, kind),
  FOREIGN KEY (run_id, sequence_id) REFERENCES sequences(run_id, sequence_id) ON DELETE CASCADE);
)sql",
};

SequenceStatus ParseStatus(const std::string& s) {
  if (s == "failed") return SequenceStatus::kFailed;
  if (s == "timeout") return SequenceStatus::kTimeout;
  return SequenceStatus::kOk;
}

RunRecord ReadRun(const Statement& q) {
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
  return r;
}

// The sequences table's columns in the order RecordSequence binds and
// Sequences reads them: one REAL column per metric, named as the metric, so a
// new metric needs a migration that adds its column and nothing else here.
std::string SequenceColumns() {
  std::string columns = "run_id, sequence_id, status, reason, frames, tags_json, metadata_json";
  for (const MetricDefinition& m : MetricDefinitions()) columns += ", " + std::string(m.name);
  return columns + ", segments, privileged, alignment, elapsed_s, frames_per_s";
}
std::size_t SequenceColumnCount() { return 7 + MetricDefinitions().size() + 5; }

constexpr const char* kRunColumns =
    "id, method, method_kind, translation_scale, dataset, dataset_root, protocol, alignment, intrinsics, "
    "options_json, config_key, shard, tool_version, host, started_at, finished_at, status";

}  // namespace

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
  return e;
}

namespace {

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

}  // namespace

void ResultsStore::CreateIfMissing(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return;
  // The schema is written under a temporary name and linked into place, so
  // that a store file at `path` is always a complete store: a full disk or a
  // crash while creating it leaves nothing (not an empty file that the next
  // command takes for a store). link() keeps a store another process created
  // meanwhile.
  const std::filesystem::path temporary = TemporarySibling(path);
  try {
    try {
      ResultsStore staged(temporary, OpenMode::kInPlace);
    } catch (const StoreError& e) {
      throw StoreError(path.string() + ": cannot create the results store (" + e.what() + ")");
    }
    std::filesystem::remove(temporary.string() + "-wal", ec);
    std::filesystem::remove(temporary.string() + "-shm", ec);
    if (::link(temporary.c_str(), path.c_str()) != 0 && errno != EEXIST) {
      throw StoreError(path.string() + ": cannot create the results store: " + std::strerror(errno));
    }
  } catch (...) {
    std::filesystem::remove(temporary, ec);
    throw;
  }
  std::filesystem::remove(temporary, ec);
}

ResultsStore::ResultsStore(const std::filesystem::path& path) : ResultsStore(path, OpenMode::kCreate) {}

ResultsStore::ResultsStore(const std::filesystem::path& path, OpenMode mode) : path_(path) {
  if (const std::string what = NotAStoreFile(path); !what.empty()) {
    throw StoreError(path.string() + ": " + what + "; expected a results store file (SQLite)");
  }
  if (mode == OpenMode::kCreate) CreateIfMissing(path);
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                      nullptr) != SQLITE_OK) {
    const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw StoreError(path.string() + ": cannot open the results store (" + message + ")");
  }
  sqlite3_busy_timeout(db_, 30000);
  try {
    Execute("PRAGMA journal_mode=WAL");
    Execute("PRAGMA foreign_keys=ON");
    Execute("PRAGMA synchronous=NORMAL");
    Migrate();
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

ResultsStore::~ResultsStore() { sqlite3_close(db_); }

void ResultsStore::Execute(const std::string& sql) {
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    std::string message = error != nullptr ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    // SQLite's "disk I/O error" says nothing of the cause; the system's does.
    if (const int system = sqlite3_system_errno(db_); system != 0) message += " (" + std::string(std::strerror(system)) + ")";
    throw StoreError(path_.string() + ": results store: " + message);
  }
}

void ResultsStore::Migrate() {
  int version = 0;
  {
    Statement q(db_, "PRAGMA user_version", path_.string());
    if (q.Step()) version = static_cast<int>(q.Int(0));
  }
  if (version > kSchemaVersion) {
    throw StoreError(path_.string() + ": results store schema version " + std::to_string(version) +
                     " is newer than this vo-bench knows (" + std::to_string(kSchemaVersion) +
                     "); expected a store written by this or an older version");
  }
  for (int v = version; v < kSchemaVersion; ++v) {
    Execute("BEGIN IMMEDIATE");
    try {
      Execute(kMigrations[v]);
      Execute("PRAGMA user_version = " + std::to_string(v + 1));
      Execute("COMMIT");
    } catch (...) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
      throw;
    }
  }
  // A metric added to Scores without the migration that adds its column
  // would fail on the first write, after a method has run: say so at open.
  std::vector<std::string> columns;
  {
    Statement q(db_, "PRAGMA table_info(sequences)", path_.string());
    while (q.Step()) columns.push_back(q.Text(1));
  }
  for (const MetricDefinition& m : MetricDefinitions()) {
    if (std::find(columns.begin(), columns.end(), m.name) == columns.end()) {
      throw StoreError(path_.string() + ": results store schema version " + std::to_string(kSchemaVersion) +
                       " has no column for metric " + std::string(m.name) + " (a migration is missing)");
    }
  }
}

std::int64_t ResultsStore::BeginRun(RunRecord run) {
  Statement q(db_,
              "INSERT INTO runs (method, method_kind, translation_scale, dataset, dataset_root, protocol, alignment, "
              "intrinsics, options_json, config_key, shard, tool_version, host, started_at, finished_at, status) "
              "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
              path_.string());
  q.Bind(1, run.method).Bind(2, run.method_kind).Bind(3, run.translation_scale).Bind(4, run.dataset);
  q.Bind(5, run.dataset_root).Bind(6, run.protocol).Bind(7, run.alignment).Bind(8, run.intrinsics);
  q.Bind(9, run.options.dump()).Bind(10, run.config_key).Bind(11, run.shard).Bind(12, run.tool_version);
  q.Bind(13, run.host).Bind(14, run.started_at).Bind(15, run.finished_at);
  q.Bind(16, run.status.empty() ? std::string("running") : run.status);
  q.Step();
  return sqlite3_last_insert_rowid(db_);
}

void ResultsStore::FinishRun(std::int64_t run_id, const std::string& status) {
  Statement q(db_, "UPDATE runs SET status = ?, finished_at = strftime('%Y-%m-%dT%H:%M:%SZ','now') WHERE id = ?",
              path_.string());
  q.Bind(1, status).Bind(2, run_id);
  q.Step();
}

std::optional<RunRecord> ResultsStore::FindResumableRun(const std::string& config_key, const std::string& shard) {
  Statement q(db_,
              std::string("SELECT ") + kRunColumns +
                  " FROM runs WHERE config_key = ? AND shard = ? AND status != 'finished' ORDER BY id DESC LIMIT 1",
              path_.string());
  q.Bind(1, config_key).Bind(2, shard);
  if (!q.Step()) return std::nullopt;
  return ReadRun(q);
}

void ResultsStore::RecordSequence(const SequenceRecord& r, const std::vector<SegmentError>& segments,
                                  const Trajectory& gt, const Trajectory& estimate) {
  Execute("BEGIN IMMEDIATE");
  try {
    {
      std::string placeholders = "?";
      for (std::size_t i = 1; i < SequenceColumnCount(); ++i) placeholders += ",?";
      Statement q(db_, "INSERT OR REPLACE INTO sequences (" + SequenceColumns() + ") VALUES (" + placeholders + ")",
                  path_.string());
      q.Bind(1, r.run_id).Bind(2, r.sequence_id).Bind(3, ToString(r.status)).Bind(4, r.reason);
      q.Bind(5, static_cast<std::int64_t>(r.frames)).Bind(6, r.tags.dump()).Bind(7, r.metadata.dump());
      int c = 8;
      for (const MetricDefinition& m : MetricDefinitions()) q.Bind(c++, r.scores.*(m.field));
      q.Bind(c, static_cast<std::int64_t>(r.segments)).Bind(c + 1, std::int64_t{r.privileged ? 1 : 0});
      q.Bind(c + 2, r.alignment).BindDouble(c + 3, r.elapsed_s).BindDouble(c + 4, r.frames_per_s);
      q.Step();
    }
    if (!segments.empty()) {
      std::vector<double> rows;
      rows.reserve(segments.size() * 6);
      for (const SegmentError& s : segments) {
        rows.insert(rows.end(), {static_cast<double>(s.first), static_cast<double>(s.last), s.length_m, s.t_err,
                                 s.r_err, s.speed_mps});
      }
      Statement q(db_, "INSERT OR REPLACE INTO segment_errors (run_id, sequence_id, rows) VALUES (?,?,?)",
                  path_.string());
      q.Bind(1, r.run_id).Bind(2, r.sequence_id).BindBlob(3, rows.data(), rows.size() * sizeof(double));
      q.Step();
    }
    for (const auto& [kind, trajectory] : {std::pair<const char*, const Trajectory*>{"gt", &gt}, {"estimate", &estimate}}) {
      if (trajectory->empty()) continue;
      std::vector<double> poses;
      poses.reserve(trajectory->size() * 12);
      for (const Rigid3d& p : trajectory->poses) {
        for (int row = 0; row < 3; ++row) {
          for (int col = 0; col < 4; ++col) poses.push_back(col < 3 ? p.rotation(row, col) : p.translation(row));
        }
      }
      Statement q(db_,
                  "INSERT OR REPLACE INTO trajectories (run_id, sequence_id, kind, poses, t_ns, frame_ids) "
                  "VALUES (?,?,?,?,?,?)",
                  path_.string());
      q.Bind(1, r.run_id).Bind(2, r.sequence_id).Bind(3, std::string(kind));
      q.BindBlob(4, poses.data(), poses.size() * sizeof(double));
      q.BindBlob(5, trajectory->t_ns.data(), trajectory->t_ns.size() * sizeof(std::int64_t));
      q.BindBlob(6, trajectory->frame_ids.data(), trajectory->frame_ids.size() * sizeof(std::int64_t));
      q.Step();
    }
    Execute("COMMIT");
  } catch (...) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

std::vector<std::string> ResultsStore::StoredSequences(std::int64_t run_id) {
  Statement q(db_, "SELECT sequence_id FROM sequences WHERE run_id = ? ORDER BY sequence_id", path_.string());
  q.Bind(1, run_id);
  std::vector<std::string> out;
  while (q.Step()) out.push_back(q.Text(0));
  return out;
}

std::vector<RunRecord> ResultsStore::Runs() {
  Statement q(db_, std::string("SELECT ") + kRunColumns + " FROM runs ORDER BY id", path_.string());
  std::vector<RunRecord> out;
  while (q.Step()) out.push_back(ReadRun(q));
  return out;
}

std::vector<SequenceRecord> ResultsStore::Sequences(std::int64_t run_id) {
  Statement q(db_, "SELECT " + SequenceColumns() + " FROM sequences WHERE run_id = ? ORDER BY sequence_id",
              path_.string());
  q.Bind(1, run_id);
  std::vector<SequenceRecord> out;
  while (q.Step()) {
    SequenceRecord r;
    r.run_id = q.Int(0);
    r.sequence_id = q.Text(1);
    r.status = ParseStatus(q.Text(2));
    r.reason = q.Text(3);
    r.frames = static_cast<std::size_t>(q.Int(4));
    r.tags = nlohmann::json::parse(q.Text(5), nullptr, false);
    r.metadata = nlohmann::json::parse(q.Text(6), nullptr, false);
    int c = 7;
    for (const MetricDefinition& m : MetricDefinitions()) r.scores.*(m.field) = q.OptionalDouble(c++);
    r.segments = static_cast<std::size_t>(q.Int(c));
    r.privileged = q.Int(c + 1) != 0;
    r.alignment = q.Text(c + 2);
    r.elapsed_s = q.Double(c + 3);
    r.frames_per_s = q.Double(c + 4);
    out.push_back(std::move(r));
  }
  return out;
}

namespace {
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
}  // namespace

std::vector<SegmentError> ResultsStore::Segments(std::int64_t run_id, const std::string& sequence_id) {
  Statement q(db_, "SELECT rows FROM segment_errors WHERE run_id = ? AND sequence_id = ?", path_.string());
  q.Bind(1, run_id).Bind(2, sequence_id);
  if (!q.Step()) return {};
  return UnpackSegments(q.Blob<double>(0));
}

std::map<std::string, std::vector<SegmentError>> ResultsStore::SegmentsOfRun(std::int64_t run_id) {
  Statement q(db_, "SELECT sequence_id, rows FROM segment_errors WHERE run_id = ?", path_.string());
  q.Bind(1, run_id);
  std::map<std::string, std::vector<SegmentError>> out;
  while (q.Step()) out[q.Text(0)] = UnpackSegments(q.Blob<double>(1));
  return out;
}

Trajectory ResultsStore::LoadTrajectory(std::int64_t run_id, const std::string& sequence_id, const std::string& kind) {
  Statement q(db_, "SELECT poses, t_ns, frame_ids FROM trajectories WHERE run_id = ? AND sequence_id = ? AND kind = ?",
              path_.string());
  q.Bind(1, run_id).Bind(2, sequence_id).Bind(3, kind);
  Trajectory t;
  if (!q.Step()) return t;
  const std::vector<double> poses = q.Blob<double>(0);
  for (std::size_t i = 0; i + 12 <= poses.size(); i += 12) {
    Rigid3d p;
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 3; ++col) p.rotation(row, col) = poses[i + static_cast<std::size_t>(row * 4 + col)];
      p.translation(row) = poses[i + static_cast<std::size_t>(row * 4 + 3)];
    }
    t.poses.push_back(p);
  }
  t.t_ns = q.Blob<std::int64_t>(1);
  t.frame_ids = q.Blob<std::int64_t>(2);
  return t;
}

std::size_t ResultsStore::MergeFrom(const std::filesystem::path& other) {
  ResultsStore source(other);  // validates and migrates the other store
  std::size_t copied = 0;
  for (const RunRecord& run : source.Runs()) {
    {
      Statement q(db_, "SELECT COUNT(*) FROM runs WHERE config_key = ? AND shard = ? AND started_at = ? AND host = ?",
                  path_.string());
      q.Bind(1, run.config_key).Bind(2, run.shard).Bind(3, run.started_at).Bind(4, run.host);
      if (q.Step() && q.Int(0) > 0) continue;
    }
    const std::int64_t new_id = BeginRun(run);
    {
      Statement q(db_, "UPDATE runs SET status = ?, finished_at = ? WHERE id = ?", path_.string());
      q.Bind(1, run.status).Bind(2, run.finished_at).Bind(3, new_id);
      q.Step();
    }
    for (SequenceRecord s : source.Sequences(run.id)) {
      const std::vector<SegmentError> segments = source.Segments(run.id, s.sequence_id);
      const Trajectory gt = source.LoadTrajectory(run.id, s.sequence_id, "gt");
      const Trajectory est = source.LoadTrajectory(run.id, s.sequence_id, "estimate");
      s.run_id = new_id;
      RecordSequence(s, segments, gt, est);
    }
    ++copied;
  }
  return copied;
}

}  // namespace vo
