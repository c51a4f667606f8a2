#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "benchmark/results_store.h"
#include "metrics/protocol.h"

namespace vo::reports {

// Decimals of every metric cell in md, tex and html tables (FormatOptional);
// "best" (bold) is decided on the values as printed at this precision, so
// two cells that read the same are both bold.
inline constexpr int kTableDecimals = 2;
// `value` as a table prints it.
double PrintedValue(double value);

// Which runs and how to aggregate them.
struct LeaderboardOptions {
  const Protocol* protocol = &ZeroVoProtocol();
  std::vector<std::string> datasets;  // empty: all, in the store's order (known datasets first)
  std::vector<std::string> methods;   // empty: all, in the order first run
};

// One stored run as the report uses it: its record and what it holds.
struct RunProvenance {
  RunRecord run;
  std::size_t stored = 0;  // sequences stored (ok or failed)
  std::size_t ok = 0;
  std::size_t failed = 0;  // failed or timeout
  std::optional<std::size_t> selected;  // sequences the run set out to score, when recorded
  bool in_progress() const { return run.status == "running" || run.finished_at.empty(); }
  // "run 3: ZeroVO on kitti, imported, protocol zerovo/v1, ... 11 scored, 0 failed"
  std::string Describe() const;
};

// One stored sequence of a chosen run.
struct SequenceRow {
  std::int64_t run_id = 0;
  SequenceRecord record;
  std::vector<SegmentError> segments;  // only when the protocol pools segments
  bool segments_stored = false;
  // Whether record.segments is a count the run knew (a run, an eval; an
  // imported file that gave it), not the 0 of an import without it.
  bool segment_count_known = true;
};

// One trial of a repeated configuration: its runs (one per shard), its
// sequences and their aggregate under the report's protocol.
struct TrialRuns {
  std::uint64_t seed = 0;  // the run's --seed, or the method option "seed" when set
  std::vector<std::int64_t> run_ids;
  std::vector<SequenceRow> per_sequence;
  Scores scores;
  std::size_t sequences = 0;
};

// Per metric name (MetricDefinition::name), the spread of a value over the
// trials that define it (count = those trials): mean, std (population, as
// every Statistics), min, median, max.
using TrialSpread = std::map<std::string, Statistics>;

// One method on one dataset.
struct LeaderboardRow {
  std::string method;
  std::string dataset;
  std::string method_kind;
  std::string alignment;
  bool privileged = false;
  // The dataset aggregate under the report's protocol; with repeated trials,
  // the mean over trials of each trial's aggregate.
  Scores scores;
  std::size_t sequences = 0;                // scored (status ok)
  std::size_t sequences_with_segments = 0;  // of those, with a t_err
  std::size_t failed = 0;
  std::vector<std::int64_t> run_ids;
  std::vector<std::string> notes;  // why a value is n/a, other configurations...
  // Every stored sequence, ok and failed, of the newest trial; with repeated
  // trials each one's scores are its means over the trials that scored it.
  std::vector<SequenceRow> per_sequence;
  // Runs of the same configuration with different seeds (vo-bench run
  // --trials K), oldest first; one entry for a configuration run once.
  std::vector<TrialRuns> trials;
  TrialSpread spread;  // of the trial aggregates; empty for one trial
  std::map<std::string, TrialSpread> sequence_spread;  // per sequence id, over the trials that scored it
  // The RPE's pairs (delta, unit, pairs, from) of the stored sequences; a
  // note says so when they disagree. nullopt: none stored (imported results).
  std::optional<RpeOptions> rpe;
  bool repeated() const { return trials.size() > 1; }
};

struct Leaderboard {
  const Protocol* protocol = nullptr;
  std::vector<std::string> methods;   // row order
  std::vector<std::string> datasets;  // column-group order
  std::vector<LeaderboardRow> rows;   // method-major; only pairs that have runs
  std::vector<RunProvenance> runs;    // the runs used, by id
  const LeaderboardRow* Find(const std::string& method, const std::string& dataset) const;
  // Smallest value of `metric` among non-privileged rows of `dataset`, as printed (PrintedValue).
  std::optional<double> Best(const std::string& dataset, const std::string& metric) const;
  // Whether `row` holds that best value as printed (bold in every format);
  // never for a privileged row.
  bool IsBest(const LeaderboardRow& row, const std::string& metric) const;
};

// Builds the leaderboard from the store. Per method x dataset the newest
// configuration (config_key) is chosen; its shards are combined (newest run
// per shard). Runs of other configurations are named in the row's notes.
Leaderboard BuildLeaderboard(ResultsStore& store, const LeaderboardOptions& options);

// Aggregates scored sequences under `protocol` through AggregateDataset.
// Sets `note` when a value cannot be computed (no stored segments for the
// pooled kitti mean).
DatasetEvaluation AggregateRows(const std::vector<const SequenceRow*>& rows, const Protocol& protocol,
                                std::string* note);

// Metric access by name (metrics/scores.h defines the names and labels).
std::optional<double> MetricOf(const LeaderboardRow& row, const std::string& metric);
std::optional<double> MetricOf(const SequenceRecord& record, const std::string& metric);
bool IsMetricName(const std::string& metric);
// "t_err [%]", "r_err [deg/100m]", "ATE [m]", "s_err".
std::string MetricLabel(const std::string& metric);
// The four headline metrics in Table 1 order.
const std::vector<std::string>& MetricNames();
// The pose-error metrics (ate, ape_rot, rpe_trans, rpe_rot), in table order.
const std::vector<std::string>& PoseErrorMetricNames();
// The per-sequence tables' columns: the headline metrics, then the pose
// errors beyond ATE.
const std::vector<std::string>& SequenceMetricNames();
// The spread of `metric` over trials: the row's, or one sequence's. nullptr
// without repeated trials or when fewer than 2 trials define it.
const Statistics* TrialSpreadOf(const LeaderboardRow& row, const std::string& metric);
const Statistics* TrialSpreadOf(const LeaderboardRow& row, const std::string& sequence, const std::string& metric);
// The headline metric named `typed` in any case ("ATE" is ate), for `report
// --metric` and Store.report; OptionError "--metric X: expected ate, ...;
// did you mean ..." otherwise.
std::string MetricOption(const std::string& typed);

// Display name of a dataset ("kitti" -> "KITTI", "nuscenes" -> "nuScenes").
std::string DatasetTitle(const std::string& dataset);
// What an alignment used of the ground truth, for the footnote.
std::string AlignmentExplanation(const std::string& alignment);

}  // namespace vo::reports
