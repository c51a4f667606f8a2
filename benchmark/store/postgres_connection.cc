#include "benchmark/store/postgres_connection.h"

#include <endian.h>
#include <libpq-fe.h>

#include <cstring>

#include "benchmark/store/store_location.h"

namespace vo::store {
namespace {

// Type OIDs of the built-in types the schema uses (pg_type.h; fixed since
// PostgreSQL 7 and part of the wire protocol's contract).
constexpr Oid kBoolOid = 16;
constexpr Oid kByteaOid = 17;
constexpr Oid kInt8Oid = 20;
constexpr Oid kInt2Oid = 21;
constexpr Oid kInt4Oid = 23;
constexpr Oid kTextOid = 25;
constexpr Oid kFloat4Oid = 700;
constexpr Oid kFloat8Oid = 701;

// Any 64-bit constant naming "vo-bench migrates this database" for
// pg_advisory_lock; other applications' advisory locks use other keys.
constexpr long long kMigrationLockKey = 0x766f2d62656e6368LL;  // "vo-bench"

// A few seconds, not libpq's default of waiting for the operating system's
// TCP timeout (minutes) on an unreachable host; the URL's connect_timeout
// overrides it.
constexpr const char* kDefaultConnectTimeoutS = "10";

// libpq messages are several lines ("connection to server ... failed:
// Connection refused\n\tIs the server running ...?\n"): one line.
std::string OneLine(const char* message) {
  std::string out;
  bool space = false;
  for (const char* p = message; p != nullptr && *p != '\0'; ++p) {
    const char c = *p;
    if (c == '\n' || c == '\t' || c == '\r') {
      space = !out.empty();
      continue;
    }
    if (space) out += out.back() == ':' || out.back() == '.' || out.back() == '?' ? " " : "; ";
    space = false;
    out += c;
  }
  return out;
}

struct ResultDeleter {
  void operator()(PGresult* r) const { PQclear(r); }
};
using Result = std::unique_ptr<PGresult, ResultDeleter>;

// '?' placeholders as PostgreSQL's $1, $2 ... (the store's SQL has no '?'
// inside string literals).
std::string NumberedPlaceholders(const std::string& sql) {
  std::string out;
  out.reserve(sql.size() + 16);
  int n = 0;
  for (const char c : sql) {
    if (c == '?') {
      out += '$' + std::to_string(++n);
    } else {
      out += c;
    }
  }
  return out;
}

std::uint64_t BigEndian64(const char* p) {
  std::uint64_t v = 0;
  std::memcpy(&v, p, 8);
  return be64toh(v);
}

class PostgresConnection final : public Connection {
 public:
  explicit PostgresConnection(const std::string& url) : url_(url), description_(MaskPassword(url)) {
    const char* keywords[] = {"connect_timeout", "application_name", "dbname", nullptr};
    const char* values[] = {kDefaultConnectTimeoutS, "vo-bench", url.c_str(), nullptr};
    conn_ = PQconnectdbParams(keywords, values, 1);
    if (conn_ == nullptr) throw StoreError(description_ + ": cannot connect to the results store: out of memory");
    if (PQstatus(conn_) != CONNECTION_OK) {
      const std::string message = RedactPassword(OneLine(PQerrorMessage(conn_)), url_);
      PQfinish(conn_);
      conn_ = nullptr;
      throw StoreError(description_ + ": cannot connect to the results store: " + message);
    }
    // NOTICEs (CREATE ... IF NOT EXISTS on an existing table) would go to
    // stderr in the middle of a run's output.
    PQsetNoticeProcessor(conn_, [](void*, const char*) {}, nullptr);
    ExecuteScript("SET client_min_messages = warning");
  }
  ~PostgresConnection() override { PQfinish(conn_); }
  PostgresConnection(const PostgresConnection&) = delete;
  PostgresConnection& operator=(const PostgresConnection&) = delete;

  const std::string& description() const override { return description_; }

  std::vector<Row> Query(const std::string& sql, const std::vector<Value>& params) override {
    std::vector<Oid> types(params.size(), 0);
    std::vector<const char*> values(params.size(), nullptr);
    std::vector<int> lengths(params.size(), 0), formats(params.size(), 1);
    std::vector<std::uint64_t> numbers(params.size());  // big-endian int8/float8 parameters
    for (std::size_t i = 0; i < params.size(); ++i) {
      const Value& v = params[i];
      if (const auto* n = std::get_if<std::int64_t>(&v)) {
        numbers[i] = htobe64(static_cast<std::uint64_t>(*n));
        types[i] = kInt8Oid;
      } else if (const auto* d = std::get_if<double>(&v)) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, d, 8);
        numbers[i] = htobe64(bits);
        types[i] = kFloat8Oid;
      } else if (const auto* s = std::get_if<std::string>(&v)) {
        values[i] = s->data();
        lengths[i] = static_cast<int>(s->size());
        types[i] = kTextOid;
      } else if (const auto* b = std::get_if<Blob>(&v)) {
        values[i] = b->bytes.data();
        lengths[i] = static_cast<int>(b->bytes.size());
        types[i] = kByteaOid;
      }
      if (types[i] == kInt8Oid || types[i] == kFloat8Oid) {
        values[i] = reinterpret_cast<const char*>(&numbers[i]);
        lengths[i] = 8;
      }
    }
    const std::string text = NumberedPlaceholders(sql);
    Result r(PQexecParams(conn_, text.c_str(), static_cast<int>(params.size()), types.data(), values.data(),
                          lengths.data(), formats.data(), 1));
    Check(r.get(), sql);
    std::vector<Row> rows;
    const int n = PQntuples(r.get()), columns = PQnfields(r.get());
    rows.reserve(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      std::vector<Value> cells;
      cells.reserve(static_cast<std::size_t>(columns));
      for (int c = 0; c < columns; ++c) cells.push_back(Cell(r.get(), i, c));
      rows.emplace_back(std::move(cells));
    }
    return rows;
  }

  void ExecuteScript(const std::string& sql) override {
    Result r(PQexec(conn_, sql.c_str()));
    Check(r.get(), sql);
  }

  void Begin() override { ExecuteScript("BEGIN"); }
  void Commit() override { ExecuteScript("COMMIT"); }
  void Rollback() noexcept override {
    if (PQtransactionStatus(conn_) != PQTRANS_IDLE) PQclear(PQexec(conn_, "ROLLBACK"));
  }
  void LockSchema() override { ExecuteScript("SELECT pg_advisory_lock(" + std::to_string(kMigrationLockKey) + ")"); }
  void UnlockSchema() noexcept override {
    PQclear(PQexec(conn_, ("SELECT pg_advisory_unlock(" + std::to_string(kMigrationLockKey) + ")").c_str()));
  }

  // The version lives in a one-row table vo_bench_schema, created by the
  // first migration's transaction. Queried through to_regclass so that a
  // missing table does not abort the surrounding transaction.
  int SchemaVersion() override {
    const std::vector<Row> exists = Query("SELECT to_regclass('vo_bench_schema') IS NOT NULL", {});
    if (exists.empty() || exists[0].Int(0) == 0) return 0;
    const std::vector<Row> rows = Query("SELECT MAX(version) FROM vo_bench_schema", {});
    return rows.empty() || rows[0].IsNull(0) ? 0 : static_cast<int>(rows[0].Int(0));
  }
  void SetSchemaVersion(int version) override {
    ExecuteScript("CREATE TABLE IF NOT EXISTS vo_bench_schema (version BIGINT NOT NULL); DELETE FROM vo_bench_schema; "
                  "INSERT INTO vo_bench_schema (version) VALUES (" + std::to_string(version) + ")");
  }
  std::vector<std::string> Columns(const std::string& table) override {
    std::vector<std::string> out;
    for (const Row& r : Query("SELECT column_name::text FROM information_schema.columns "
                              "WHERE table_schema = current_schema() AND table_name = ?",
                              {table})) {
      out.push_back(r.Text(0));
    }
    return out;
  }
  Types types() const override {
    return {"BIGINT GENERATED BY DEFAULT AS IDENTITY PRIMARY KEY", "BIGINT", "DOUBLE PRECISION", "TEXT", "BYTEA"};
  }

 private:
  void Check(PGresult* r, const std::string& sql) {
    const ExecStatusType status = r != nullptr ? PQresultStatus(r) : PGRES_FATAL_ERROR;
    if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return;
    if (PQstatus(conn_) != CONNECTION_OK) {
      throw StoreError(description_ + ": lost the connection to the results store: " +
                       RedactPassword(OneLine(PQerrorMessage(conn_)), url_));
    }
    const char* state = r != nullptr ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
    const std::string message = RedactPassword(OneLine(r != nullptr ? PQresultErrorMessage(r) : PQerrorMessage(conn_)), url_);
    const std::string what = description_ + ": results store: " + message + " (in: " + sql.substr(0, 60) + ")";
    // serialization_failure, deadlock_detected: the transaction may succeed
    // when run again.
    if (state != nullptr && (std::strcmp(state, "40001") == 0 || std::strcmp(state, "40P01") == 0)) {
      throw RetryableStoreError(what);
    }
    throw StoreError(what);
  }

  static Value Cell(const PGresult* r, int row, int c) {
    if (PQgetisnull(r, row, c)) return {};
    const char* p = PQgetvalue(r, row, c);
    const int length = PQgetlength(r, row, c);
    switch (PQftype(r, c)) {
      case kInt8Oid: return static_cast<std::int64_t>(BigEndian64(p));
      case kInt4Oid: {
        std::uint32_t v = 0;
        std::memcpy(&v, p, 4);
        return static_cast<std::int64_t>(static_cast<std::int32_t>(be32toh(v)));
      }
      case kInt2Oid: {
        std::uint16_t v = 0;
        std::memcpy(&v, p, 2);
        return static_cast<std::int64_t>(static_cast<std::int16_t>(be16toh(v)));
      }
      case kBoolOid: return static_cast<std::int64_t>(*p != 0);
      case kFloat8Oid: {
        const std::uint64_t bits = BigEndian64(p);
        double d = 0;
        std::memcpy(&d, &bits, 8);
        return d;
      }
      case kFloat4Oid: {
        std::uint32_t bits = 0;
        std::memcpy(&bits, p, 4);
        bits = be32toh(bits);
        float f = 0;
        std::memcpy(&f, &bits, 4);
        return static_cast<double>(f);
      }
      case kByteaOid: return Blob{std::string(p, static_cast<std::size_t>(length))};
      default: return std::string(p, static_cast<std::size_t>(length));  // text, varchar, name: raw UTF-8
    }
  }

  std::string url_;
  std::string description_;
  PGconn* conn_ = nullptr;
};

}  // namespace

std::unique_ptr<Connection> OpenPostgres(const std::string& url) { return std::make_unique<PostgresConnection>(url); }

}  // namespace vo::store
