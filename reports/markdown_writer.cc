#include "reports/escaping.h"
#include "reports/report.h"

namespace vo::reports {
namespace {

std::string M(const std::string& s) { return EscapeMarkdown(s); }

void Provenance(std::string& out, const ReportDocument& doc, const std::vector<std::int64_t>& runs) {
  out += "\n<sub>Provenance:</sub>\n\n";
  for (const std::string& line : ProvenanceLines(doc, runs)) out += "- <sub>" + M(line) + "</sub>\n";
  out += "\n";
}

std::string Value(const std::optional<double>& v, bool best, bool privileged) {
  std::string s = FormatOptional(v, kTableDecimals);
  if (best) s = "**" + s + "**";
  if (privileged) s = "*" + s + "*";
  return s;
}

void LeaderboardSection(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  out += "## Leaderboard (" + M(lb.protocol->Id()) + ")\n\n| Method |";
  std::string rule = "| --- |";
  for (const std::string& d : lb.datasets) {
    for (const std::string& m : MetricNames()) {
      out += " " + M(DatasetTitle(d) + " " + MetricLabel(m)) + " |";
      rule += " ---: |";
    }
  }
  out += "\n" + rule + "\n";
  for (bool privileged : {false, true}) {
    for (const std::string& method : OrderedMethods(lb, privileged)) {
      out += "| " + (privileged ? "*" + M(method) + "* †" : M(method)) + " |";
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        for (const std::string& m : MetricNames()) {
          if (row == nullptr) {
            out += " no run |";
            continue;
          }
          const std::optional<double> v = MetricOf(*row, m);
          out += " " + Value(v, lb.IsBest(*row, m), privileged) + " |";
        }
      }
      out += "\n";
    }
  }
  out += "\nLower is better; **bold**: best among methods that used no ground truth; n/a: undefined "
         "(e.g. no segment of 100 m or more).\n";
  const std::vector<std::string> notes = LeaderboardFootnotes(lb);
  if (!notes.empty()) {
    out += "\n";
    for (const std::string& n : notes) out += "- " + M(n) + "\n";
  }
  Provenance(out, doc, AllRunIds(lb));
}

void Conditions(std::string& out, const ReportDocument& doc) {
  if (doc.conditions.empty() && !doc.options.by_tags.empty()) {
    std::string by;
    for (const std::string& tag : doc.options.by_tags) by += (by.empty() ? "" : ", ") + tag;
    out += "No scored sequence carries the tag(s) " + M(by) + ": no condition breakdown.\n\n";
  }
  for (const ConditionTable& t : doc.conditions) {
    std::string by;
    for (const std::string& tag : t.tags) by += (by.empty() ? "" : ", ") + tag;
    out += "## Condition breakdown: " + M(MetricLabel(t.metric)) + " on " + M(DatasetTitle(t.dataset)) + " by " +
           M(by) + "\n\n| Method |";
    std::string rule = "| --- |";
    for (std::size_t i = 0; i < t.values.size(); ++i) {
      out += " " + M(t.values[i]) + " (" + std::to_string(t.value_sequences[i]) + ")" +
             (t.value_sequences[i] < kFewSequences ? " ‡" : "") + " |";
      rule += " ---: |";
    }
    out += "\n" + rule + "\n";
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      out += "| " + (t.privileged[r] ? "*" + M(t.methods[r]) + "* †" : M(t.methods[r])) + " |";
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const ConditionCell& cell = t.cells[r][c];
        const bool best = t.IsBest(r, c);
        out += " " + Value(cell.value, best, t.privileged[r]) + " (" + std::to_string(cell.sequences) + ") |";
      }
      out += "\n";
    }
    out += "\nEach cell: value (number of scored sequences with that tag value).";
    if (!t.notes.empty()) out += " ‡ few sequences.";
    out += "\n";
    for (const std::string& n : t.notes) out += "- " + M(n) + "\n";
    Provenance(out, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

void Sequences(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  for (const std::string& d : lb.datasets) {
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      out += "### " + M(DatasetTitle(d)) + ": " + M(method) + " per sequence\n\n";
      out += "| sequence | status | t_err [%] | r_err [deg/100m] | ATE [m] | s_err | segments | tags | reason |\n";
      out += "| --- | --- | ---: | ---: | ---: | ---: | ---: | --- | --- |\n";
      for (const SequenceRow& s : row->per_sequence) {
        const SequenceRecord& r = s.record;
        std::string tags;
        if (r.tags.is_object()) {
          for (const auto& [k, v] : r.tags.items()) tags += (tags.empty() ? "" : ", ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
        }
        out += "| " + M(r.sequence_id) + " | " + ToString(r.status) + " | " + FormatOptional(r.scores.t_err, kTableDecimals) + " | " + FormatOptional(r.scores.r_err, kTableDecimals) +
               " | " + FormatOptional(r.scores.ate, kTableDecimals) + " | " + FormatOptional(r.scores.s_err, kTableDecimals) + " | " + SegmentsCell(s) + " | " + M(tags) +
               " | " + M(r.reason) + " |\n";
      }
      Provenance(out, doc, row->run_ids);
    }
  }
}

}  // namespace

std::string RenderMarkdown(const ReportDocument& doc) {
  std::string out = "# vo-bench report\n\n";
  LeaderboardSection(out, doc);
  Conditions(out, doc);
  if (doc.options.sequences) Sequences(out, doc);
  return out;
}

}  // namespace vo::reports
