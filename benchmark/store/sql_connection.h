#pragma once

// The one seam between the results store and a database engine. The store's
// queries (benchmark/results_store.cc) and its migrations
// (benchmark/store/schema.cc) are written once, in the SQL that SQLite and
// PostgreSQL share ('?' placeholders, RETURNING, no engine functions); a
// connection runs them on its engine and says what differs: the column types
// of the schema, where the schema version lives, how a migration is
// serialised against other processes and which failures are worth a retry.

#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "benchmark/results_store.h"

namespace vo::store {

// Raw bytes of a BLOB (SQLite) / BYTEA (PostgreSQL) column or parameter.
struct Blob {
  std::string bytes;
};

template <typename T>
Blob PackBlob(const std::vector<T>& values) {
  Blob b;
  b.bytes.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(b.bytes.data(), values.data(), b.bytes.size());
  return b;
}

// A parameter or a result cell: NULL, 64-bit integer, double, text or bytes.
using Value = std::variant<std::monostate, std::int64_t, double, std::string, Blob>;

inline Value OptionalValue(const std::optional<double>& v) { return v ? Value(*v) : Value(); }

// One result row; the accessors convert what the engine returned to the
// column's type in the schema (a NULL reads as 0, "" or empty).
class Row {
 public:
  explicit Row(std::vector<Value> cells) : cells_(std::move(cells)) {}
  bool IsNull(std::size_t c) const { return std::holds_alternative<std::monostate>(cells_.at(c)); }
  std::int64_t Int(std::size_t c) const;
  double Double(std::size_t c) const;
  std::optional<double> OptionalDouble(std::size_t c) const;
  std::string Text(std::size_t c) const;
  template <typename T>
  std::vector<T> Unpack(std::size_t c) const {
    const std::string* bytes = std::get_if<std::string>(&cells_.at(c));
    if (const Blob* b = std::get_if<Blob>(&cells_.at(c))) bytes = &b->bytes;
    std::vector<T> out(bytes != nullptr ? bytes->size() / sizeof(T) : 0);
    if (!out.empty()) std::memcpy(out.data(), bytes->data(), out.size() * sizeof(T));
    return out;
  }

 private:
  std::vector<Value> cells_;
};

// A failure that another attempt may not meet: SQLite still busy or locked
// after its busy timeout, a PostgreSQL serialization failure or deadlock.
// The store retries the whole transaction on it.
class RetryableStoreError : public StoreError {
 public:
  using StoreError::StoreError;
};

class Connection {
 public:
  virtual ~Connection() = default;

  // What messages name the store by: the file, or the URL with its password
  // masked. Never holds a credential.
  virtual const std::string& description() const = 0;

  // One statement with '?' placeholders bound to `params`, in order; returns
  // every result row. Throws StoreError (RetryableStoreError when worth a
  // retry) naming the store.
  virtual std::vector<Row> Query(const std::string& sql, const std::vector<Value>& params = {}) = 0;
  // Several statements without parameters (a migration).
  virtual void ExecuteScript(const std::string& sql) = 0;

  // A write transaction. Begin takes the write lock at once where the engine
  // has one (SQLite: BEGIN IMMEDIATE), so two writers never deadlock on an
  // upgrade; Rollback never throws.
  virtual void Begin() = 0;
  virtual void Commit() = 0;
  virtual void Rollback() noexcept = 0;

  // Held from before a migration's transaction begins until after it ends:
  // no other process migrates the same store meanwhile (SQLite: nothing to
  // do, BEGIN IMMEDIATE excludes every other writer; PostgreSQL: a
  // session-level advisory lock, taken outside the transaction so that the
  // transaction's first look at the schema sees what the previous holder
  // committed). UnlockSchema never throws.
  virtual void LockSchema() = 0;
  virtual void UnlockSchema() noexcept = 0;
  // The schema version of the store (0 for an empty one) and its update
  // inside the migration's transaction.
  virtual int SchemaVersion() = 0;
  virtual void SetSchemaVersion(int version) = 0;
  // The columns of a table, for the check that every metric has one.
  virtual std::vector<std::string> Columns(const std::string& table) = 0;

  // Column types of the schema on this engine, substituted for the
  // migrations' ${ID}, ${INT}, ${REAL}, ${TEXT} and ${BLOB}.
  struct Types {
    const char* id;    // an auto-assigned integer primary key
    const char* integer;
    const char* real;
    const char* text;
    const char* blob;
  };
  virtual Types types() const = 0;
};

}  // namespace vo::store
