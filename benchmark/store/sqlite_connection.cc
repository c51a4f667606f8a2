#include "benchmark/store/sqlite_connection.h"

#include <sqlite3.h>

#include <chrono>
#include <cstring>
#include <thread>
#include <unordered_map>

namespace vo::store {
namespace {

// How long one statement waits for another process's write lock before it
// fails as busy (the store then retries the whole transaction, see
// ResultsStore::Transaction). Each of the store's transactions holds the lock
// for one sequence's rows, milliseconds, so this is only reached under heavy
// contention or a writer stuck inside a transaction.
constexpr int kBusyTimeoutMs = 30000;

bool IsBusy(int rc) {
  const int primary = rc & 0xff;
  return primary == SQLITE_BUSY || primary == SQLITE_LOCKED;
}

class SqliteConnection final : public Connection {
 public:
  explicit SqliteConnection(const std::string& path) : description_(path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX,
                        nullptr) != SQLITE_OK) {
      const std::string message = db_ != nullptr ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw StoreError(path + ": cannot open the results store (" + message + ")");
    }
    sqlite3_extended_result_codes(db_, 1);
    sqlite3_busy_timeout(db_, kBusyTimeoutMs);
    try {
      // Switching a new file to WAL takes an exclusive lock for a moment;
      // several processes creating one store at once can meet it busy.
      for (int attempt = 0;; ++attempt) {
        try {
          ExecuteScript("PRAGMA journal_mode=WAL");
          break;
        } catch (const RetryableStoreError&) {
          if (attempt >= 50) throw;
          std::this_thread::sleep_for(std::chrono::milliseconds(20 * (attempt + 1)));
        }
      }
      ExecuteScript("PRAGMA foreign_keys=ON");
      // In WAL mode NORMAL still never corrupts the file; a power loss may
      // lose the last transactions, which --resume runs again.
      ExecuteScript("PRAGMA synchronous=NORMAL");
    } catch (...) {
      Close();
      throw;
    }
  }
  ~SqliteConnection() override { Close(); }
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;

  const std::string& description() const override { return description_; }

  std::vector<Row> Query(const std::string& sql, const std::vector<Value>& params) override {
    sqlite3_stmt* stmt = Prepared(sql);
    sqlite3_reset(stmt);
    sqlite3_clear_bindings(stmt);
    for (std::size_t i = 0; i < params.size(); ++i) Bind(stmt, static_cast<int>(i + 1), params[i]);
    std::vector<Row> rows;
    const int columns = sqlite3_column_count(stmt);
    for (;;) {
      const int rc = sqlite3_step(stmt);
      if (rc == SQLITE_DONE) break;
      if (rc != SQLITE_ROW) {
        sqlite3_reset(stmt);
        Fail("step", rc);
      }
      std::vector<Value> cells;
      cells.reserve(static_cast<std::size_t>(columns));
      for (int c = 0; c < columns; ++c) cells.push_back(Column(stmt, c));
      rows.emplace_back(std::move(cells));
    }
    sqlite3_reset(stmt);
    return rows;
  }

  void ExecuteScript(const std::string& sql) override {
    char* error = nullptr;
    const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error);
    if (rc != SQLITE_OK) {
      const std::string message = error != nullptr ? error : sqlite3_errmsg(db_);
      sqlite3_free(error);
      Throw(rc, description_ + ": results store: " + message + SystemReason(rc));
    }
  }

  void Begin() override { ExecuteScript("BEGIN IMMEDIATE"); }
  void Commit() override { ExecuteScript("COMMIT"); }
  void Rollback() noexcept override {
    if (!sqlite3_get_autocommit(db_)) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  void LockSchema() override {}  // BEGIN IMMEDIATE takes the write lock
  void UnlockSchema() noexcept override {}

  int SchemaVersion() override { return static_cast<int>(Query("PRAGMA user_version", {}).at(0).Int(0)); }
  void SetSchemaVersion(int version) override { ExecuteScript("PRAGMA user_version = " + std::to_string(version)); }
  std::vector<std::string> Columns(const std::string& table) override {
    std::vector<std::string> out;
    for (const Row& r : Query("PRAGMA table_info(" + table + ")", {})) out.push_back(r.Text(1));
    return out;
  }
  Types types() const override { return {"INTEGER PRIMARY KEY", "INTEGER", "REAL", "TEXT", "BLOB"}; }

 private:
  sqlite3_stmt* Prepared(const std::string& sql) {
    if (const auto it = statements_.find(sql); it != statements_.end()) return it->second;
    sqlite3_stmt* stmt = nullptr;
    const int rc = sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr);
    if (rc != SQLITE_OK) Fail("prepare", rc);
    statements_.emplace(sql, stmt);
    return stmt;
  }

  void Bind(sqlite3_stmt* stmt, int i, const Value& v) {
    int rc = SQLITE_OK;
    if (std::holds_alternative<std::monostate>(v)) {
      rc = sqlite3_bind_null(stmt, i);
    } else if (const auto* n = std::get_if<std::int64_t>(&v)) {
      rc = sqlite3_bind_int64(stmt, i, *n);
    } else if (const auto* d = std::get_if<double>(&v)) {
      rc = sqlite3_bind_double(stmt, i, *d);
    } else if (const auto* s = std::get_if<std::string>(&v)) {
      rc = sqlite3_bind_text64(stmt, i, s->data(), s->size(), SQLITE_TRANSIENT, SQLITE_UTF8);
    } else {
      const Blob& b = std::get<Blob>(v);
      // An empty string's data() may be null, which SQLite would store as NULL.
      rc = b.bytes.empty() ? sqlite3_bind_zeroblob(stmt, i, 0)
                           : sqlite3_bind_blob64(stmt, i, b.bytes.data(), b.bytes.size(), SQLITE_TRANSIENT);
    }
    if (rc != SQLITE_OK) Fail("bind", rc);
  }

  static Value Column(sqlite3_stmt* stmt, int c) {
    switch (sqlite3_column_type(stmt, c)) {
      case SQLITE_NULL: return {};
      case SQLITE_INTEGER: return static_cast<std::int64_t>(sqlite3_column_int64(stmt, c));
      case SQLITE_FLOAT: return sqlite3_column_double(stmt, c);
      case SQLITE_TEXT: {
        const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(stmt, c));
        return std::string(t, static_cast<std::size_t>(sqlite3_column_bytes(stmt, c)));
      }
      default: {
        const auto* data = static_cast<const char*>(sqlite3_column_blob(stmt, c));
        Blob b;
        if (data != nullptr) b.bytes.assign(data, static_cast<std::size_t>(sqlite3_column_bytes(stmt, c)));
        return b;
      }
    }
  }

  [[noreturn]] void Fail(const char* what, int rc) const {
    Throw(rc, description_ + ": results store " + what + " failed: " + sqlite3_errmsg(db_) + SystemReason(rc));
  }
  // SQLite's "disk I/O error" says nothing of the cause; the system's does
  // (" (No space left on device)"). Only for errors that come from the
  // system: sqlite3_system_errno keeps the last failed call's errno, which
  // may be an unrelated probe by the time of a constraint error.
  std::string SystemReason(int rc) const {
    const int primary = rc & 0xff;
    if (primary != SQLITE_IOERR && primary != SQLITE_CANTOPEN && primary != SQLITE_FULL) return "";
    const int system = sqlite3_system_errno(db_);
    return system != 0 ? " (" + std::string(std::strerror(system)) + ")" : "";
  }
  [[noreturn]] static void Throw(int rc, const std::string& message) {
    if (IsBusy(rc)) throw RetryableStoreError(message);
    throw StoreError(message);
  }

  void Close() {
    for (auto& [sql, stmt] : statements_) sqlite3_finalize(stmt);
    statements_.clear();
    sqlite3_close(db_);
    db_ = nullptr;
  }

  std::string description_;
  sqlite3* db_ = nullptr;
  std::unordered_map<std::string, sqlite3_stmt*> statements_;
};

}  // namespace

std::unique_ptr<Connection> OpenSqlite(const std::string& path) { return std::make_unique<SqliteConnection>(path); }

}  // namespace vo::store
