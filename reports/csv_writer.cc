#include <array>

#include "reports/escaping.h"
#include "reports/report.h"

namespace vo::reports {
namespace {

std::string C(const std::string& s) { return EscapeCsv(s); }
std::string N(const std::optional<double>& v) { return v ? FormatFull(*v) : ""; }

// The frame-level and attribution columns, after the note (so that the
// columns before it keep their places): counts of frame_condition rows and
// the attribution shares of attribution rows.
struct CsvExtra {
  std::string spans, segments, frames;
  std::array<std::optional<double>, kDriftParts> ate_shares, t_err_shares;
};

struct CsvRow {
  std::string table, method, dataset, sequence, condition, status, privileged, alignment, sequences,
      sequences_with_segments, failed;
  Scores scores;  // one column per metric
  std::string note;
  std::string trial;  // the trial's seed (trial rows), the number of trials (leaderboard rows of repeated trials)
  std::string rpe;    // the RPE's pairs
};

std::string ExtraHeader() {
  std::string h = ",spans,segments,frames";
  for (const char* measure : {"ate", "t_err"}) {
    for (std::size_t k = 0; k < kDriftParts; ++k) {
      h += std::string(",") + measure + "_share_" + ToString(static_cast<DriftPart>(k));
    }
  }
  return h;
}

void Emit(std::string& out, const CsvRow& r, const CsvExtra& extra = {}) {
  out += C(r.table) + "," + C(r.method) + "," + C(r.dataset) + "," + C(r.sequence) + "," + C(r.condition) + "," +
         C(r.status) + "," + r.privileged + "," + C(r.alignment) + "," + r.sequences + "," + r.sequences_with_segments +
         "," + r.failed + ",";
  for (const MetricDefinition& m : MetricDefinitions()) out += N(r.scores.*(m.field)) + ",";
  out += C(r.trial) + "," + C(r.rpe) + "," + C(r.note) + "," + extra.spans + "," + extra.segments + "," + extra.frames;
  for (const auto* shares : {&extra.ate_shares, &extra.t_err_shares}) {
    for (const std::optional<double>& v : *shares) out += "," + N(v);
  }
  out += "\n";
}

void FrameConditionRows(std::string& out, const ReportDocument& doc) {
  for (const FrameBreakdownTable& t : doc.frame_conditions) {
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      const std::string privileged = t.privileged[r] ? "true" : "false";
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const FrameSpanCell& cell = t.spans[r][c];
        CsvRow row{"frame_condition", t.methods[r], t.dataset, "", t.values[c], "", privileged, "", "", "", "", {},
                   "tag " + t.tag + ": ATE within spans of frames carrying the value", "", ""};
        row.scores.ate = cell.ate;
        CsvExtra extra;
        extra.spans = std::to_string(cell.spans);
        extra.frames = std::to_string(cell.frames);
        Emit(out, row, extra);
        if (t.values[c] == kUntaggedFrames) continue;
        for (std::size_t b = 0; b < kShareBins; ++b) {
          const ShareBinCell& bin = t.bins[r][c][b];
          CsvRow binned{"frame_condition_share", t.methods[r], t.dataset, "", t.values[c] + " " + ShareBinLabel(b),
                        "", privileged, "", "", "", "", {},
                        "tag " + t.tag + ": segments with this share of their frames carrying the value", "", ""};
          binned.scores.t_err = bin.t_err;
          binned.scores.r_err = bin.r_err;
          CsvExtra counts;
          counts.segments = std::to_string(bin.segments);
          counts.frames = std::to_string(bin.frames);
          Emit(out, binned, counts);
        }
      }
    }
  }
}

void AttributionRows(std::string& out, const ReportDocument& doc) {
  for (const AttributionTable& t : doc.attribution) {
    for (const AttributionRow& r : t.rows) {
      CsvRow row{"attribution", r.method, t.dataset, "", "", "", r.privileged ? "true" : "false", "",
                 std::to_string(r.dataset.sequences), "", "", {}, "shares of ATE and t_err by part", "", ""};
      row.scores.ate = r.dataset.ate.total();
      row.scores.t_err = r.dataset.t_err.total();
      CsvExtra shares;
      shares.ate_shares = r.dataset.ate.shares;
      shares.t_err_shares = r.dataset.t_err.shares;
      Emit(out, row, shares);
      if (!doc.options.sequences) continue;
      for (const auto& [id, a] : r.sequences) {
        CsvRow seq{"sequence_attribution", r.method, t.dataset, id, "", "", r.privileged ? "true" : "false", "", "",
                   "", "", {}, "", "", ""};
        seq.scores.ate = a.ate.total();
        seq.scores.t_err = a.t_err.total();
        CsvExtra seq_shares;
        seq_shares.ate_shares = a.ate.shares;
        seq_shares.t_err_shares = a.t_err.shares;
        Emit(out, seq, seq_shares);
      }
    }
  }
}

}  // namespace

// One long table: the first column says what a row is (leaderboard,
// sequence, condition, footnote, provenance). Numbers at full precision
// (shortest round-trip), empty where undefined.
std::string RenderCsv(const ReportDocument& doc) {
  const Leaderboard& lb = doc.leaderboard;
  std::string out =
      "table,method,dataset,sequence,condition,status,privileged,alignment,sequences,sequences_with_segments,failed,";
  for (const MetricDefinition& m : MetricDefinitions()) out += std::string(m.name) + ",";
  out += "trial,rpe,note" + ExtraHeader() + "\n";
  for (const std::string& method : lb.methods) {
    for (const std::string& d : lb.datasets) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      std::string notes;
      for (const std::string& n : row->notes) notes += (notes.empty() ? "" : "; ") + n;
      const std::string rpe = row->rpe ? DescribeRpeOptions(*row->rpe) : "";
      Emit(out, {"leaderboard", method, d, "", "", "", row->privileged ? "true" : "false", row->alignment,
                 std::to_string(row->sequences), std::to_string(row->sequences_with_segments),
                 std::to_string(row->failed), row->scores, notes,
                 row->repeated() ? std::to_string(row->trials.size()) + " trials" : "", rpe});
      if (!row->repeated()) continue;
      for (const TrialRuns& trial : row->trials) {
        Emit(out, {"trial", method, d, "", "", "", row->privileged ? "true" : "false", row->alignment,
                   std::to_string(trial.sequences), "", "", trial.scores, "", "seed " + std::to_string(trial.seed), rpe});
      }
    }
  }
  for (const ConditionTable& t : doc.conditions) {
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const ConditionCell& cell = t.cells[r][c];
        CsvRow row{"condition", t.methods[r], t.dataset, "", t.values[c], "", t.privileged[r] ? "true" : "false",
                   "", std::to_string(cell.sequences), "", "", {}, "metric " + t.metric, "", ""};
        if (const MetricDefinition* m = FindMetric(t.metric)) row.scores.*(m->field) = cell.value;
        Emit(out, row);
      }
    }
  }
  FrameConditionRows(out, doc);
  AttributionRows(out, doc);
  if (doc.options.sequences) {
    for (const std::string& method : lb.methods) {
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        if (row == nullptr) continue;
        for (const SequenceRow& s : row->per_sequence) {
          const SequenceRecord& r = s.record;
          Emit(out, {"sequence", method, d, r.sequence_id, "", ToString(r.status), r.privileged ? "true" : "false",
                     r.alignment, "", "", "", r.scores, r.reason, "", r.rpe ? DescribeRpeOptions(r.rpe->options) : ""});
        }
      }
    }
  }
  for (const std::string& n : LeaderboardFootnotes(lb)) Emit(out, {"footnote", "", "", "", "", "", "", "", "", "", "", {}, n, "", ""});
  if (AnyPoseErrors(lb)) Emit(out, {"footnote", "", "", "", "", "", "", "", "", "", "", {}, PoseErrorsNote(*lb.protocol), "", ""});
  for (const std::string& n : ProvenanceLines(doc, AllRunIds(lb))) {
    Emit(out, {"provenance", "", "", "", "", "", "", "", "", "", "", {}, n, "", ""});
  }
  return out;
}

}  // namespace vo::reports
