#include "reports/escaping.h"
#include "reports/report.h"

namespace vo::reports {
namespace {

std::string C(const std::string& s) { return EscapeCsv(s); }
std::string N(const std::optional<double>& v) { return v ? FormatFull(*v) : ""; }

struct CsvRow {
  std::string table, method, dataset, sequence, condition, status, privileged, alignment, sequences,
      sequences_with_segments, failed;
  Scores scores;  // one column per headline metric
  std::string note;
};

void Emit(std::string& out, const CsvRow& r) {
  out += C(r.table) + "," + C(r.method) + "," + C(r.dataset) + "," + C(r.sequence) + "," + C(r.condition) + "," +
         C(r.status) + "," + r.privileged + "," + C(r.alignment) + "," + r.sequences + "," + r.sequences_with_segments +
         "," + r.failed + ",";
  for (const MetricDefinition* m : HeadlineMetrics()) out += N(r.scores.*(m->field)) + ",";
  out += C(r.note) + "\n";
}

}  // namespace

// One long table: the first column says what a row is (leaderboard,
// sequence, condition, footnote, provenance). Numbers at full precision
// (shortest round-trip), empty where undefined.
std::string RenderCsv(const ReportDocument& doc) {
  const Leaderboard& lb = doc.leaderboard;
  std::string out =
      "table,method,dataset,sequence,condition,status,privileged,alignment,sequences,sequences_with_segments,failed,";
  for (const MetricDefinition* m : HeadlineMetrics()) out += std::string(m->name) + ",";
  out += "note\n";
  for (const std::string& method : lb.methods) {
    for (const std::string& d : lb.datasets) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      std::string notes;
      for (const std::string& n : row->notes) notes += (notes.empty() ? "" : "; ") + n;
      Emit(out, {"leaderboard", method, d, "", "", "", row->privileged ? "true" : "false", row->alignment,
                 std::to_string(row->sequences), std::to_string(row->sequences_with_segments),
                 std::to_string(row->failed), row->scores, notes});
    }
  }
  for (const ConditionTable& t : doc.conditions) {
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const ConditionCell& cell = t.cells[r][c];
        CsvRow row{"condition", t.methods[r], t.dataset, "", t.values[c], "", t.privileged[r] ? "true" : "false",
                   "", std::to_string(cell.sequences), "", "", {}, "metric " + t.metric};
        if (const MetricDefinition* m = FindMetric(t.metric)) row.scores.*(m->field) = cell.value;
        Emit(out, row);
      }
    }
  }
  if (doc.options.sequences) {
    for (const std::string& method : lb.methods) {
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        if (row == nullptr) continue;
        for (const SequenceRow& s : row->per_sequence) {
          const SequenceRecord& r = s.record;
          Emit(out, {"sequence", method, d, r.sequence_id, "", ToString(r.status), r.privileged ? "true" : "false",
                     r.alignment, "", "", "", r.scores, r.reason});
        }
      }
    }
  }
  for (const std::string& n : LeaderboardFootnotes(lb)) Emit(out, {"footnote", "", "", "", "", "", "", "", "", "", "", {}, n});
  for (const std::string& n : ProvenanceLines(doc, AllRunIds(lb))) {
    Emit(out, {"provenance", "", "", "", "", "", "", "", "", "", "", {}, n});
  }
  return out;
}

}  // namespace vo::reports
