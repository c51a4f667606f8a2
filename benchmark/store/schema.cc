#include "benchmark/store/schema.h"

#include <algorithm>
#include <iterator>

#include "metrics/scores.h"

namespace vo::store {
namespace {

// Schema migrations: index i brings the store from version i to i + 1. One
// text for every engine: ${ID}, ${INT}, ${REAL}, ${TEXT} and ${BLOB} become
// the engine's types (Connection::types). A shipped migration never changes;
// a new column or table is a new entry (and kSchemaVersion + 1).
const char* const kMigrations[] = {
    // 1: runs, sequences (one REAL column per metric, named as the metric),
    // segment errors and trajectories.
    R"sql(
CREATE TABLE runs (
  id ${ID},
  method ${TEXT} NOT NULL, method_kind ${TEXT} NOT NULL, translation_scale ${TEXT} NOT NULL,
  dataset ${TEXT} NOT NULL, dataset_root ${TEXT} NOT NULL, protocol ${TEXT} NOT NULL, alignment ${TEXT} NOT NULL,
  intrinsics ${TEXT} NOT NULL, options_json ${TEXT} NOT NULL, config_key ${TEXT} NOT NULL, shard ${TEXT} NOT NULL,
  tool_version ${TEXT} NOT NULL, host ${TEXT} NOT NULL, started_at ${TEXT} NOT NULL, finished_at ${TEXT} NOT NULL,
  status ${TEXT} NOT NULL);
CREATE INDEX runs_config ON runs(config_key, shard);
CREATE TABLE sequences (
  run_id ${INT} NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  sequence_id ${TEXT} NOT NULL, status ${TEXT} NOT NULL, reason ${TEXT} NOT NULL, frames ${INT} NOT NULL,
  tags_json ${TEXT} NOT NULL, metadata_json ${TEXT} NOT NULL,
  t_err ${REAL}, r_err ${REAL}, ate ${REAL}, s_err ${REAL}, s_err_printed ${REAL},
  segments ${INT} NOT NULL, privileged ${INT} NOT NULL, alignment ${TEXT} NOT NULL,
  elapsed_s ${REAL} NOT NULL, frames_per_s ${REAL} NOT NULL,
  PRIMARY KEY (run_id, sequence_id));
-- Per-segment errors as packed little-endian float64 rows of
-- (first, last, length_m, t_err m/m, r_err rad/m, speed m/s): a 1e6-frame
-- sequence has ~8e5 segments, too many for one row each.
CREATE TABLE segment_errors (
  run_id ${INT} NOT NULL, sequence_id ${TEXT} NOT NULL, rows ${BLOB} NOT NULL,
  PRIMARY KEY (run_id, sequence_id),
  FOREIGN KEY (run_id, sequence_id) REFERENCES sequences(run_id, sequence_id) ON DELETE CASCADE);
-- Trajectories as packed float64 3x4 row-major poses, int64 stamps and ids.
CREATE TABLE trajectories (
  run_id ${INT} NOT NULL, sequence_id ${TEXT} NOT NULL, kind ${TEXT} NOT NULL,
  poses ${BLOB} NOT NULL, t_ns ${BLOB} NOT NULL, frame_ids ${BLOB} NOT NULL,
  PRIMARY KEY (run_id, sequence_id, kind),
  FOREIGN KEY (run_id, sequence_id) REFERENCES sequences(run_id, sequence_id) ON DELETE CASCADE);
)sql",
    // 2: cluster submissions (`vo-bench submit`): the scheduler's job ids,
    // where the batch scripts and shard stores are, and per shard what the
    // merge job found, so that `vo-bench status` can tell pending, running,
    // done and failed shards apart after the scheduler has forgotten them.
    R"sql(
CREATE TABLE submissions (
  id ${ID},
  scheduler ${TEXT} NOT NULL, array_job ${TEXT} NOT NULL, merge_job ${TEXT} NOT NULL, tasks ${INT} NOT NULL,
  directory ${TEXT} NOT NULL, run_arguments_json ${TEXT} NOT NULL, submitted_at ${TEXT} NOT NULL,
  merged_at ${TEXT} NOT NULL);
CREATE TABLE submission_shards (
  submission_id ${INT} NOT NULL REFERENCES submissions(id) ON DELETE CASCADE, shard ${INT} NOT NULL,
  store ${TEXT} NOT NULL, state ${TEXT} NOT NULL, detail ${TEXT} NOT NULL,
  stored ${INT} NOT NULL, selected ${INT}, ok ${INT} NOT NULL, failed ${INT} NOT NULL,
  PRIMARY KEY (submission_id, shard));
)sql",
    // 3: sequence diagnostics (benchmark/sequence_diagnostics.h): the frame
    // tags as runs of frames, the drift attribution (the score of every
    // recomposition) and the worst spans of the error growth, as JSON; a
    // small JPEG of each worst span's peak frame.
    R"sql(
CREATE TABLE sequence_diagnostics (
  run_id ${INT} NOT NULL, sequence_id ${TEXT} NOT NULL,
  frame_tags_json ${TEXT} NOT NULL, attribution_json ${TEXT} NOT NULL, worst_spans_json ${TEXT} NOT NULL,
  PRIMARY KEY (run_id, sequence_id),
  FOREIGN KEY (run_id, sequence_id) REFERENCES sequences(run_id, sequence_id) ON DELETE CASCADE);
CREATE TABLE span_thumbnails (
  run_id ${INT} NOT NULL, sequence_id ${TEXT} NOT NULL, span ${INT} NOT NULL, frame ${INT} NOT NULL,
  jpeg ${BLOB} NOT NULL,
  PRIMARY KEY (run_id, sequence_id, span),
  FOREIGN KEY (run_id, sequence_id) REFERENCES sequences(run_id, sequence_id) ON DELETE CASCADE);
)sql",
    // 4: the pose errors of every sequence (issue 14): the RMSEs as metric
    // columns (rotation APE, RPE translation and rotation; the translation
    // APE is ate), their full statistics with the RPE's pairs as JSON, and
    // per run the configuration without its seed, so that repeated trials of
    // one configuration are found together. Rows written before stay valid:
    // NULL metrics (undefined), '{}' statistics, '' trial key (the run is a
    // trial of its own configuration).
    R"sql(
ALTER TABLE sequences ADD COLUMN ape_rot ${REAL};
ALTER TABLE sequences ADD COLUMN rpe_trans ${REAL};
ALTER TABLE sequences ADD COLUMN rpe_rot ${REAL};
ALTER TABLE sequences ADD COLUMN pose_errors_json ${TEXT} NOT NULL DEFAULT '{}';
ALTER TABLE runs ADD COLUMN trial_key ${TEXT} NOT NULL DEFAULT '';
)sql",
};
static_assert(std::size(kMigrations) == kSchemaVersion, "one migration per schema version");

std::string Expand(const char* migration, const Connection::Types& types) {
  std::string sql = migration;
  const std::pair<const char*, const char*> tokens[] = {
      {"${ID}", types.id}, {"${INT}", types.integer}, {"${REAL}", types.real}, {"${TEXT}", types.text},
      {"${BLOB}", types.blob}};
  for (const auto& [token, type] : tokens) {
    const std::string t = token;
    for (std::size_t pos = sql.find(t); pos != std::string::npos; pos = sql.find(t, pos)) sql.replace(pos, t.size(), type);
  }
  return sql;
}

[[noreturn]] void NewerSchema(const Connection& c, int version) {
  throw StoreError(c.description() + ": results store schema version " + std::to_string(version) +
                   " is newer than this vo-bench knows (" + std::to_string(kSchemaVersion) +
                   "); expected a store written by this or an older version");
}

}  // namespace

void Migrate(Connection& c) {
  int version = c.SchemaVersion();
  if (version > kSchemaVersion) NewerSchema(c, version);
  while (version < kSchemaVersion) {
    c.LockSchema();
    try {
      c.Begin();
      // Another process may have migrated since the version was read.
      version = c.SchemaVersion();
      if (version > kSchemaVersion) NewerSchema(c, version);
      if (version < kSchemaVersion) {
        c.ExecuteScript(Expand(kMigrations[version], c.types()));
        c.SetSchemaVersion(++version);
      }
      c.Commit();
    } catch (...) {
      c.Rollback();
      c.UnlockSchema();
      throw;
    }
    c.UnlockSchema();
  }
  // A metric added to Scores without the migration that adds its column
  // would fail on the first write, after a method has run: say so at open.
  const std::vector<std::string> columns = c.Columns("sequences");
  for (const MetricDefinition& m : MetricDefinitions()) {
    if (std::find(columns.begin(), columns.end(), m.name) == columns.end()) {
      throw StoreError(c.description() + ": results store schema version " + std::to_string(kSchemaVersion) +
                       " has no column for metric " + std::string(m.name) + " (a migration is missing)");
    }
  }
}

}  // namespace vo::store
