#include "reports/leaderboard.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "util/input_error.h"

namespace vo::reports {
namespace {

// Paper order first (Table 1), then whatever else the store holds.
const std::vector<std::string>& KnownDatasetOrder() {
  static const std::vector<std::string> order = {"kitti", "nuscenes", "argoverse2", "gta", "kitti_raw", "youtube"};
  return order;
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
      // The newest configuration; its newest run per shard.
      const std::string& config = group.back()->config_key;
      std::map<std::string, const RunRecord*> by_shard;
      std::set<std::int64_t> other_configs;
      for (const RunRecord* r : group) {
        if (r->config_key == config) {
          by_shard[r->shard] = r;
        } else {
          other_configs.insert(r->id);
        }
      }
      LeaderboardRow row;
      row.method = method;
      row.dataset = dataset;
      std::map<std::string, SequenceRow> sequences;
      for (const auto& [shard, run] : by_shard) {
        row.run_ids.push_back(run->id);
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
      row.per_sequence.reserve(sequences.size());
      for (auto& [id, seq] : sequences) {
        if (seq.record.status == SequenceStatus::kOk) {
          row.privileged = row.privileged || seq.record.privileged;
        } else {
          ++row.failed;
        }
        row.per_sequence.push_back(std::move(seq));
      }
      if (const std::optional<Alignment> a = ParseAlignment(row.alignment)) row.privileged |= IsPrivileged(*a);
      std::vector<const SequenceRow*> pointers;
      pointers.reserve(row.per_sequence.size());
      for (const SequenceRow& s : row.per_sequence) pointers.push_back(&s);
      std::string note;
      const DatasetEvaluation d = AggregateRows(pointers, *lb.protocol, &note);
      row.scores = d.scores;
      row.sequences = d.sequences;
      row.sequences_with_segments = d.sequences_with_segments;
      if (!note.empty()) row.notes.push_back(note);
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
