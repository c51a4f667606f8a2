#pragma once

#include "benchmark/store/sql_connection.h"

namespace vo::store {

// The schema version this vo-bench writes (ResultsStore::kSchemaVersion).
inline constexpr int kSchemaVersion = ResultsStore::kSchemaVersion;

// Brings the store to kSchemaVersion, one migration per version in one
// transaction each, serialised against other processes opening the same
// store at the same moment (so that two first runs into a new store do not
// both create its tables). Throws StoreError for a store of a newer vo-bench
// (nothing is changed then) and when a metric of MetricDefinitions() has no
// column in `sequences` (a migration is missing).
void Migrate(Connection& connection);

}  // namespace vo::store
