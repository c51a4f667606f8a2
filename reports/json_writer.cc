#include <map>
#include <tuple>

#include <nlohmann/json.hpp>

#include "metrics/evaluation_json.h"
#include "reports/report.h"
#include "vo_bench/version.h"

namespace vo::reports {
namespace {

// metric -> {"mean","std","min","median","max","count"} over trials.
nlohmann::json SpreadJson(const TrialSpread& spread) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [metric, s] : spread) {
    j[metric] = {{"mean", s.mean}, {"std", s.std}, {"min", s.min}, {"median", s.median}, {"max", s.max}, {"count", s.count}};
  }
  return j;
}

}  // namespace

namespace {

nlohmann::json FrameConditionsJson(const ReportDocument& doc) {
  nlohmann::json out = nlohmann::json::array();
  for (const FrameBreakdownTable& t : doc.frame_conditions) {
    nlohmann::json table = {{"dataset", t.dataset}, {"tag", t.tag}, {"notes", t.notes}};
    table["values"] = nlohmann::json::array();
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      table["values"].push_back({{"value", t.values[c]}, {"frames", t.value_frames[c]}});
    }
    table["rows"] = nlohmann::json::array();
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      nlohmann::json cells = nlohmann::json::array();
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const FrameSpanCell& span = t.spans[r][c];
        nlohmann::json bins = nlohmann::json::array();
        for (std::size_t b = 0; b < kShareBins; ++b) {
          const ShareBinCell& bin = t.bins[r][c][b];
          bins.push_back({{"share", ShareBinLabel(b)}, {"t_err", OptionalNumber(bin.t_err)},
                          {"r_err", OptionalNumber(bin.r_err)}, {"segments", bin.segments}, {"frames", bin.frames}});
        }
        cells.push_back({{"value", t.values[c]},
                         {"spans", {{"ate", OptionalNumber(span.ate)}, {"spans", span.spans}, {"frames", span.frames}}},
                         {"segments_by_share", bins}});
      }
      table["rows"].push_back({{"method", t.methods[r]}, {"privileged", t.privileged[r]}, {"cells", cells}});
    }
    out.push_back(std::move(table));
  }
  return out;
}

nlohmann::json AttributionJson(const ReportDocument& doc) {
  nlohmann::json out = nlohmann::json::array();
  for (const AttributionTable& t : doc.attribution) {
    nlohmann::json rows = nlohmann::json::array();
    for (const AttributionRow& r : t.rows) {
      nlohmann::json row = ToJson(r.dataset);
      row["method"] = r.method;
      row["privileged"] = r.privileged;
      row["without_attribution"] = r.without;
      rows.push_back(std::move(row));
    }
    out.push_back({{"dataset", t.dataset}, {"rows", rows}, {"notes", t.notes}});
  }
  return out;
}

// Per-sequence lookups for the sequence entries, built once.
using SequenceKey = std::pair<std::int64_t, std::string>;  // run, sequence
std::map<SequenceKey, const SequenceWorstSpans*> WorstSpansIndex(const ReportDocument& doc) {
  std::map<SequenceKey, const SequenceWorstSpans*> index;
  for (const SequenceWorstSpans& w : doc.worst_spans) index[{w.run_id, w.sequence}] = &w;
  return index;
}
// dataset, method, sequence -> attribution
std::map<std::tuple<std::string, std::string, std::string>, const SequenceDriftAttribution*> AttributionIndex(
    const ReportDocument& doc) {
  std::map<std::tuple<std::string, std::string, std::string>, const SequenceDriftAttribution*> index;
  for (const AttributionTable& t : doc.attribution) {
    for (const AttributionRow& r : t.rows) {
      for (const auto& [id, a] : r.sequences) index[{t.dataset, r.method, id}] = &a;
    }
  }
  return index;
}

}  // namespace

nlohmann::json ReportJson(const ReportDocument& doc) {
  const Leaderboard& lb = doc.leaderboard;
  nlohmann::json out;
  out["tool"] = "vo-bench";
  out["tool_version"] = kToolVersion;
  out["generated_at"] = doc.generated_at;
  out["protocol"] = ToJson(*lb.protocol);
  out["leaderboard"] = nlohmann::json::array();
  for (const std::string& method : lb.methods) {
    for (const std::string& d : lb.datasets) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      nlohmann::json entry = {{"method", method},
                                    {"dataset", d},
                                    {"sequences", row->sequences},
                                    {"sequences_with_segments", row->sequences_with_segments},
                                    {"failed", row->failed},
                                    {"privileged", row->privileged},
                                    {"alignment", row->alignment},
                                    {"method_kind", row->method_kind},
                                    {"runs", row->run_ids},
                                    {"notes", row->notes}};
      AddScores(entry, row->scores);
      entry["rpe"] = row->rpe ? ToJson(*row->rpe) : nlohmann::json(nullptr);
      entry["trials"] = nlohmann::json::array();
      for (const TrialRuns& trial : row->trials) {
        nlohmann::json t = {{"seed", trial.seed}, {"runs", trial.run_ids}, {"sequences", trial.sequences}};
        AddScores(t, trial.scores);
        entry["trials"].push_back(std::move(t));
      }
      entry["trial_spread"] = SpreadJson(row->spread);
      out["leaderboard"].push_back(std::move(entry));
    }
  }
  out["conditions"] = nlohmann::json::array();
  for (const ConditionTable& t : doc.conditions) {
    nlohmann::json table = {{"dataset", t.dataset}, {"tags", t.tags}, {"metric", t.metric}, {"notes", t.notes}};
    table["values"] = nlohmann::json::array();
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      table["values"].push_back({{"value", t.values[c]}, {"sequences", t.value_sequences[c]}});
    }
    table["rows"] = nlohmann::json::array();
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      nlohmann::json cells = nlohmann::json::array();
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        cells.push_back({{"value", t.values[c]},
                         {t.metric, OptionalNumber(t.cells[r][c].value)},
                         {"sequences", t.cells[r][c].sequences}});
      }
      table["rows"].push_back({{"method", t.methods[r]}, {"privileged", t.privileged[r]}, {"cells", cells}});
    }
    out["conditions"].push_back(std::move(table));
  }
  out["frame_conditions"] = FrameConditionsJson(doc);
  out["attribution"] = AttributionJson(doc);
  if (doc.options.sequences) {
    out["sequences"] = nlohmann::json::array();
    const auto worst_spans = WorstSpansIndex(doc);
    const auto attribution = AttributionIndex(doc);
    for (const LeaderboardRow& row : lb.rows) {
      for (const SequenceRow& s : row.per_sequence) {
        const SequenceRecord& r = s.record;
        nlohmann::json entry = {{"method", row.method},
                                    {"dataset", row.dataset},
                                    {"run", s.run_id},
                                    {"sequence", r.sequence_id},
                                    {"status", ToString(r.status)},
                                    {"reason", r.reason},
                                    {"segments", s.segment_count_known ? nlohmann::json(r.segments) : nlohmann::json(nullptr)},
                                    {"privileged", r.privileged},
                                    {"alignment", r.alignment},
                                    {"tags", r.tags}};
        AddScores(entry, r.scores);
        entry["ape"] = r.ape ? ToJson(*r.ape) : nlohmann::json(nullptr);
        entry["rpe"] = r.rpe ? ToJson(*r.rpe) : nlohmann::json(nullptr);
        const auto spread = row.sequence_spread.find(r.sequence_id);
        entry["trial_spread"] = spread == row.sequence_spread.end() ? nlohmann::json::object() : SpreadJson(spread->second);
        const auto a = attribution.find({row.dataset, row.method, r.sequence_id});
        entry["attribution"] = a != attribution.end() ? ToJson(*a->second) : nlohmann::json(nullptr);
        nlohmann::json spans = nlohmann::json::array();
        if (const auto w_it = worst_spans.find({s.run_id, r.sequence_id}); w_it != worst_spans.end()) {
          const SequenceWorstSpans* w = w_it->second;
          spans = ToJson(w->spans);
          for (std::size_t k = 0; k < spans.size(); ++k) spans[k]["tags"] = w->span_tags[k];
        }
        entry["worst_spans"] = std::move(spans);
        out["sequences"].push_back(std::move(entry));
      }
    }
  }
  out["footnotes"] = LeaderboardFootnotes(lb);
  out["pose_errors_note"] = PoseErrorsNote(*lb.protocol);
  out["provenance"] = ProvenanceLines(doc, AllRunIds(lb));
  out["runs"] = nlohmann::json::array();
  for (const RunProvenance& p : lb.runs) {
    out["runs"].push_back({{"id", p.run.id},
                           {"method", p.run.method},
                           {"dataset", p.run.dataset},
                           {"method_kind", p.run.method_kind},
                           {"protocol", p.run.protocol},
                           {"alignment", p.run.alignment},
                           {"intrinsics", p.run.intrinsics},
                           {"tool_version", p.run.tool_version},
                           {"status", p.run.status},
                           {"in_progress", p.in_progress()},
                           {"started_at", p.run.started_at},
                           {"finished_at", p.run.finished_at},
                           {"stored", p.stored},
                           {"ok", p.ok},
                           {"failed", p.failed},
                           {"selected", p.selected ? nlohmann::json(*p.selected) : nlohmann::json(nullptr)},
                           {"description", p.Describe()}});
  }
  return out;
}

// Numbers are written by nlohmann::json, which prints the shortest text that
// reads back to the same double; undefined values are null.
std::string RenderJson(const ReportDocument& doc) {
  return DumpFiniteJson(ReportJson(doc), 2) + "\n";
}

}  // namespace vo::reports
