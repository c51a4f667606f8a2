#include "reports/leaderboard.h"

#include <algorithm>
#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo::reports {
namespace {

// Paper order first (Table 1), then whatever else the store holds.
const std::vector<std::string>& KnownDatasetOrder() {
  static const std::vector<std::string> order = {"kitti", "nuscenes", "argoverse2", "gta", "kitti_raw", "youtube"};
  return order;
}

// The seed a run's trial was made with: the method option "seed" when set
// (what `vo-bench run --trials` sets), else the run's --seed.
std::uint64_t RunSeed(const RunRecord& run) {
  const auto seed_in = [](const nlohmann::json& j) -> std::optional<std::uint64_t> {
    if (!j.is_object() || !j.contains("seed") || !j["seed"].is_number_integer() || j["seed"].get<std::int64_t>() < 0) {
      return std::nullopt;
    }
    return j["seed"].get<std::uint64_t>();
  };
  const nlohmann::json& o = run.options;
  if (o.is_object() && o.contains("method_options")) {
    if (const std::optional<std::uint64_t> seed = seed_in(o["method_options"])) return *seed;
  }
  return seed_in(o).value_or(0);
}

bool SameRpeOptions(const RpeOptions& a, const RpeOptions& b) {
  return a.delta == b.delta && a.unit == b.unit && a.pairs == b.pairs && a.pairs_from == b.pairs_from &&
         a.tolerance == b.tolerance;
}

std::size_t DatasetRank(const std::string& d) {
  const auto& order = KnownDatasetOrder();
  const auto it = std::find(order.begin(), order.end(), d);
  return it == order.end() ? order.size() : static_cast<std::size_t>(it - order.begin());
}

}  // namespace

std::string RunProvenance::Describe() const {
  std::string s = "run " + std::to_string(run.id) + " (" + run.method + " on " + run.dataset + "): ";
  const std::string of = selected ? std::to_string(*selected) : "?";
  if (in_progress()) {
    s += "in progress, " + std::to_string(stored) + " of " + of + " sequences stored, " + std::to_string(failed) +
         " failed; ";
  } else if (run.status != "finished") {
    s += run.status + ", " + std::to_string(stored) + " of " + of + " sequences stored, " + std::to_string(failed) +
         " failed; ";
  } else {
    s += std::to_string(ok) + " sequences scored, " + std::to_string(failed) + " failed; ";
  }
  s += "kind " + run.method_kind + ", protocol " + run.protocol + ", alignment " + run.alignment + ", intrinsics " +
       (run.intrinsics.empty() ? "n/a" : run.intrinsics) + ", tool " + run.tool_version + ", started " +
       run.started_at + ", finished " + (run.finished_at.empty() ? "not yet" : run.finished_at);
  if (!run.shard.empty()) s += ", shard " + run.shard;
  return s;
}

const LeaderboardRow* Leaderboard::Find(const std::string& method, const std::string& dataset) const {
  for (const LeaderboardRow& r : rows) {
    if (r.method == method && r.dataset == dataset) return &r;
  }
  return nullptr;
}

double PrintedValue(double value) {
  const double scale = std::pow(10.0, kTableDecimals);
  return std::round(value * scale) / scale;
}

bool Leaderboard::IsBest(const LeaderboardRow& row, const std::string& metric) const {
  if (row.privileged) return false;
  const std::optional<double> v = MetricOf(row, metric);
  const std::optional<double> best = Best(row.dataset, metric);
  return v && best && PrintedValue(*v) == *best;
}

std::optional<double> Leaderboard::Best(const std::string& dataset, const std::string& metric) const {
  std::optional<double> best;
  for (const LeaderboardRow& r : rows) {
    if (r.dataset != dataset || r.privileged) continue;
    const std::optional<double> v = MetricOf(r, metric);
    if (v && (!best || PrintedValue(*v) < *best)) best = PrintedValue(*v);
  }
  return best;
}

const std::vector<std::string>& MetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const MetricDefinition* m : HeadlineMetrics()) out.emplace_back(m->name);
    return out;
  }();
  return names;
}

const std::vector<std::string>& PoseErrorMetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const MetricDefinition* m : PoseErrorMetrics()) out.emplace_back(m->name);
    return out;
  }();
  return names;
}

const std::vector<std::string>& SequenceMetricNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const MetricDefinition* m : SequenceTableMetrics()) out.emplace_back(m->name);
    return out;
  }();
  return names;
}

const Statistics* TrialSpreadOf(const LeaderboardRow& row, const std::string& metric) {
  const auto it = row.spread.find(metric);
  return it != row.spread.end() && it->second.count > 1 ? &it->second : nullptr;
}

const Statistics* TrialSpreadOf(const LeaderboardRow& row, const std::string& sequence, const std::string& metric) {
  const auto s = row.sequence_spread.find(sequence);
  if (s == row.sequence_spread.end()) return nullptr;
  const auto it = s->second.find(metric);
  return it != s->second.end() && it->second.count > 1 ? &it->second : nullptr;
}

std::string MetricOption(const std::string& typed) {
  const std::vector<std::string>& metrics = MetricNames();
  const auto named = std::find_if(metrics.begin(), metrics.end(),
                                  [&](const std::string& m) { return CanonicalName(m) == CanonicalName(typed); });
  if (named == metrics.end()) throw OptionError("--metric", typed, ExpectedNames(typed, metrics));
  return *named;
}

bool IsMetricName(const std::string& metric) {
  const MetricDefinition* m = FindMetric(metric);
  return m != nullptr && m->headline;
}

std::optional<double> MetricOf(const LeaderboardRow& row, const std::string& metric) {
  return ScoreOf(row.scores, metric);
}

std::optional<double> MetricOf(const SequenceRecord& record, const std::string& metric) {
  return ScoreOf(record.scores, metric);
}

std::string MetricLabel(const std::string& metric) {
  const MetricDefinition* m = FindMetric(metric);
  return m != nullptr ? std::string(m->label) : metric;
}

std::string DatasetTitle(const std::string& dataset) {
  if (dataset == "kitti") return "KITTI";
  if (dataset == "nuscenes") return "nuScenes";
  if (dataset == "argoverse2") return "Argoverse 2";
  if (dataset == "gta") return "GTA";
  if (dataset == "kitti_raw") return "KITTI raw";
  if (dataset == "youtube") return "YouTube";
  return dataset;
}

std::string AlignmentExplanation(const std::string& alignment) {
  if (alignment == "none") return "no alignment beyond first-frame re-basing";
  if (alignment == "scale") return "one least-squares scale fitted to the ground-truth positions";
  if (alignment == "per-frame-scale") return "every relative translation rescaled to the ground-truth step length";
  if (alignment == "se3") return "SE(3) Umeyama alignment to the ground-truth positions";
  if (alignment == "sim3") return "Sim(3) Umeyama alignment (rotation, translation, scale) to the ground truth";
  return "alignment '" + alignment + "'";
}

DatasetEvaluation AggregateRows(const std::vector<const SequenceRow*>& rows, const Protocol& protocol,
                                std::string* note) {
  std::vector<SequenceEvaluation> evaluations;
  evaluations.reserve(rows.size());
  const bool pooled = protocol.aggregation == Aggregation::kPooledSegments;
  std::size_t missing_segments = 0, with_t = 0;
  for (const SequenceRow* row : rows) {
    const SequenceRecord& r = row->record;
    if (r.status != SequenceStatus::kOk) continue;
    SequenceEvaluation e = ToEvaluation(r);
    if (r.scores.t_err) ++with_t;
    if (pooled) {
      e.segment_errors = row->segments;
      e.segments = row->segments.size();
      if (r.scores.t_err && !row->segments_stored) ++missing_segments;
    }
    evaluations.push_back(std::move(e));
  }
  DatasetEvaluation d = AggregateDataset(evaluations, protocol);
  if (pooled && missing_segments > 0) {
    d.scores.t_err.reset();
    d.scores.r_err.reset();
    if (note != nullptr) {
      *note = "t_err/r_err n/a under " + protocol.Id() + ": it pools per-segment errors and " +
              std::to_string(missing_segments) + " of " + std::to_string(with_t) +
              " sequences with a segment have none stored (imported results keep per-sequence values only)";
    }
  }
  // The pooled mean counts sequences with segments from the segment lists;
  // report the sequences that have a t_err either way.
  d.sequences_with_segments = with_t;
  return d;
}

Leaderboard BuildLeaderboard(ResultsStore& store, const LeaderboardOptions& options) {
  Leaderboard lb;
  lb.protocol = options.protocol != nullptr ? options.protocol : &ZeroVoProtocol();
  const std::vector<RunRecord> runs = store.Runs();
  const bool pooled = lb.protocol->aggregation == Aggregation::kPooledSegments;

  // Orders: --methods / --datasets as given, else first run / paper order.
  std::vector<std::string> methods = options.methods, datasets = options.datasets;
  if (methods.empty()) {
    for (const RunRecord& r : runs) {
      if (std::find(methods.begin(), methods.end(), r.method) == methods.end()) methods.push_back(r.method);
    }
  }
  if (datasets.empty()) {
    for (const RunRecord& r : runs) {
      if (std::find(datasets.begin(), datasets.end(), r.dataset) == datasets.end()) datasets.push_back(r.dataset);
    }
    std::stable_sort(datasets.begin(), datasets.end(),
                     [](const std::string& a, const std::string& b) { return DatasetRank(a) < DatasetRank(b); });
  }

  for (const std::string& method : methods) {
    bool any = false;
    for (const std::string& dataset : datasets) {
      std::vector<const RunRecord*> group;
      for (const RunRecord& r : runs) {
        if (r.method == method && r.dataset == dataset) group.push_back(&r);
      }
      if (group.empty()) continue;
      any = true;
      // The newest configuration, all its trials (configurations that differ
      // in the seed only); per trial its newest run per shard.
      const std::string trial_group = TrialGroup(*group.back());
      std::vector<std::string> trial_order;  // config keys, oldest first
      std::map<std::string, std::map<std::string, const RunRecord*>> by_trial;
      std::set<std::int64_t> other_configs;
      for (const RunRecord* r : group) {
        if (TrialGroup(*r) != trial_group) {
          other_configs.insert(r->id);
          continue;
        }
        if (by_trial.find(r->config_key) == by_trial.end()) trial_order.push_back(r->config_key);
        by_trial[r->config_key][r->shard] = r;
      }
      LeaderboardRow row;
      row.method = method;
      row.dataset = dataset;
      bool rpe_disagree = false;
      std::vector<std::string> trial_notes;
      for (const std::string& config : trial_order) {
        TrialRuns trial;
        std::map<std::string, SequenceRow> sequences;
        for (const auto& [shard, run] : by_trial[config]) {
          row.run_ids.push_back(run->id);
          trial.run_ids.push_back(run->id);
          trial.seed = RunSeed(*run);
          row.method_kind = run->method_kind;
          row.alignment = run->alignment;
          RunProvenance provenance;
          provenance.run = *run;
          if (run->options.is_object() && run->options.contains("selected") && run->options["selected"].is_number()) {
            provenance.selected = run->options["selected"].get<std::size_t>();
          }
          std::map<std::string, std::vector<SegmentError>> segments;
          if (pooled) segments = store.SegmentsOfRun(run->id);
          for (SequenceRecord& s : store.Sequences(run->id)) {
            ++provenance.stored;
            if (s.status == SequenceStatus::kOk) {
              ++provenance.ok;
            } else {
              ++provenance.failed;
            }
            if (s.rpe) {
              if (row.rpe && !SameRpeOptions(*row.rpe, s.rpe->options)) rpe_disagree = true;
              if (!row.rpe) row.rpe = s.rpe->options;
            }
            SequenceRow seq;
            seq.run_id = run->id;
            seq.segment_count_known = run->method_kind != "imported" ||
                                      (s.metadata.is_object() && s.metadata.value("segments_known", false));
            if (const auto it = segments.find(s.sequence_id); it != segments.end()) {
              seq.segments = std::move(it->second);
              seq.segments_stored = true;
            }
            seq.record = std::move(s);
            std::string id = seq.record.sequence_id;
            sequences[id] = std::move(seq);
          }
          lb.runs.push_back(std::move(provenance));
        }
        trial.per_sequence.reserve(sequences.size());
        for (auto& [id, seq] : sequences) trial.per_sequence.push_back(std::move(seq));
        std::vector<const SequenceRow*> pointers;
        pointers.reserve(trial.per_sequence.size());
        for (const SequenceRow& s : trial.per_sequence) pointers.push_back(&s);
        std::string note;
        const DatasetEvaluation d = AggregateRows(pointers, *lb.protocol, &note);
        trial.scores = d.scores;
        trial.sequences = d.sequences;
        row.sequences = d.sequences;
        row.sequences_with_segments = d.sequences_with_segments;
        if (!note.empty() && std::find(trial_notes.begin(), trial_notes.end(), note) == trial_notes.end()) {
          trial_notes.push_back(note);
        }
        row.trials.push_back(std::move(trial));
      }
      row.per_sequence = row.trials.back().per_sequence;
      for (const TrialRuns& trial : row.trials) {
        for (const SequenceRow& seq : trial.per_sequence) {
          if (seq.record.status == SequenceStatus::kOk) {
            row.privileged = row.privileged || seq.record.privileged;
          } else {
            ++row.failed;
          }
        }
      }
      if (const std::optional<Alignment> a = ParseAlignment(row.alignment)) row.privileged |= IsPrivileged(*a);
      if (row.repeated()) {
        // Mean over trials; the spread of the trial aggregates and, per
        // sequence, of its scores over the trials that scored it.
        std::map<std::string, std::map<std::string, std::vector<double>>> per_sequence;
        std::map<std::string, std::vector<double>> per_trial;
        for (const TrialRuns& trial : row.trials) {
          for (const MetricDefinition& m : MetricDefinitions()) {
            if (const std::optional<double> v = trial.scores.*(m.field)) per_trial[std::string(m.name)].push_back(*v);
          }
          for (const SequenceRow& seq : trial.per_sequence) {
            if (seq.record.status != SequenceStatus::kOk) continue;
            for (const MetricDefinition& m : MetricDefinitions()) {
              if (const std::optional<double> v = seq.record.scores.*(m.field)) {
                per_sequence[seq.record.sequence_id][std::string(m.name)].push_back(*v);
              }
            }
          }
        }
        for (const MetricDefinition& m : MetricDefinitions()) {
          const auto it = per_trial.find(std::string(m.name));
          if (it == per_trial.end()) continue;
          row.spread[it->first] = ComputeStatistics(it->second);
          row.scores.*(m.field) = row.spread[it->first].mean;
        }
        for (auto& [id, metrics] : per_sequence) {
          for (auto& [metric, values] : metrics) row.sequence_spread[id][metric] = ComputeStatistics(std::move(values));
        }
        // A sequence's values are its means over the trials that scored it,
        // as the dataset's are (the record otherwise stays the newest trial's:
        // its run, trajectories and segments).
        for (SequenceRow& seq : row.per_sequence) {
          const auto spread = row.sequence_spread.find(seq.record.sequence_id);
          if (spread == row.sequence_spread.end()) continue;
          for (const MetricDefinition& m : MetricDefinitions()) {
            const auto it = spread->second.find(std::string(m.name));
            if (it != spread->second.end()) seq.record.scores.*(m.field) = it->second.mean;
          }
        }
        std::size_t fewest = row.trials.front().sequences, most = fewest;
        for (const TrialRuns& trial : row.trials) {
          fewest = std::min(fewest, trial.sequences);
          most = std::max(most, trial.sequences);
        }
        if (fewest != most) {
          row.notes.push_back("the " + std::to_string(row.trials.size()) + " trials scored " + std::to_string(fewest) +
                              " to " + std::to_string(most) + " sequences; each trial's mean is over its own");
        }
      } else {
        row.scores = row.trials.front().scores;
      }
      for (const std::string& n : trial_notes) row.notes.push_back(n);
      if (rpe_disagree) {
        row.notes.push_back("the sequences were stored with different RPE options; RPE values are not comparable");
      }
      if (!other_configs.empty()) {
        std::string n = "other configurations of " + method + " on " + dataset + " not shown (runs";
        for (std::int64_t id : other_configs) n += " " + std::to_string(id);
        row.notes.push_back(n + "); the newest configuration is used");
      }
      lb.rows.push_back(std::move(row));
    }
    if (any) lb.methods.push_back(method);
  }
  for (const std::string& d : datasets) {
    for (const LeaderboardRow& r : lb.rows) {
      if (r.dataset == d) {
        lb.datasets.push_back(d);
        break;
      }
    }
  }
  std::sort(lb.runs.begin(), lb.runs.end(),
            [](const RunProvenance& a, const RunProvenance& b) { return a.run.id < b.run.id; });
  return lb;
}

}  // namespace vo::reports
