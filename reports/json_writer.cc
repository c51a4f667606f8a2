#include <nlohmann/json.hpp>

#include "metrics/evaluation_json.h"
#include "reports/report.h"
#include "vo_bench/version.h"

namespace vo::reports {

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
  if (doc.options.sequences) {
    out["sequences"] = nlohmann::json::array();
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
        out["sequences"].push_back(std::move(entry));
      }
    }
  }
  out["footnotes"] = LeaderboardFootnotes(lb);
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
