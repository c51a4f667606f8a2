#include <algorithm>

#include "reports/escaping.h"
#include "reports/report.h"

namespace vo::reports {
namespace {

std::string L(const std::string& s) { return EscapeLatex(s); }

// Text for a "%" comment line: one line, whatever it holds.
std::string CommentText(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return out;
}

std::string Value(const std::optional<double>& v, bool best, bool privileged, const Statistics* spread = nullptr) {
  std::string s = CellText(v, spread, "$\\pm$");
  if (best) s = "\\textbf{" + s + "}";
  if (privileged) s = "\\textcolor{gray}{" + s + "}";
  return s;
}

// A column header with its unit (metrics/scores.h), as papers print it:
// "$t_{err}$ [\%]", "$r_{err}$ [$^\circ$/100\,m]", "ATE [m]", "$s_{err}$".
std::string TexMetric(const std::string& m) {
  std::string name = m == "t_err" ? "$t_{err}$" : m == "r_err" ? "$r_{err}$" : m == "ate" ? "ATE" : "$s_{err}$";
  const MetricDefinition* d = FindMetric(m);
  const std::string unit = d != nullptr ? std::string(d->unit) : "";
  if (unit == "%") return name + " [\\%]";
  if (unit == "deg/100m") return name + " [$^\\circ$/100\\,m]";
  if (!unit.empty()) return name + " [" + L(unit) + "]";
  return name;
}

// Provenance is for the reader of the source, not of the paper: comment
// lines below the fragment, never typeset.
void ProvenanceComment(std::string& out, const ReportDocument& doc, const std::vector<std::int64_t>& runs) {
  for (const std::string& line : ProvenanceLines(doc, runs)) out += "% provenance: " + CommentText(line) + "\n";
}

void Notes(std::string& out, const std::vector<std::string>& notes, const ReportDocument& doc,
           const std::vector<std::int64_t>& runs) {
  if (!notes.empty()) {
    out += "\\par\\smallskip\\noindent{\\footnotesize\\setlength{\\parindent}{0pt}\n";
    for (const std::string& n : notes) out += L(n) + "\\par\n";
    out += "}\n";
  }
  ProvenanceComment(out, doc, runs);
}

void LeaderboardSection(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  out += "\\begin{tabular}{l";
  for (std::size_t i = 0; i < lb.datasets.size(); ++i) out += "cccc";
  out += "}\n\\toprule\n\\textbf{Method}";
  for (const std::string& d : lb.datasets) out += " & \\multicolumn{4}{c}{\\textbf{" + L(DatasetTitle(d)) + "}}";
  out += " \\\\\n";
  for (std::size_t i = 0; i < lb.datasets.size(); ++i) {
    out += "\\cmidrule(lr){" + std::to_string(2 + 4 * i) + "-" + std::to_string(5 + 4 * i) + "}";
  }
  out += "\n";
  for (std::size_t i = 0; i < lb.datasets.size(); ++i) {
    for (const std::string& m : MetricNames()) out += " & " + TexMetric(m);
  }
  out += " \\\\\n\\midrule\n";
  for (bool privileged : {false, true}) {
    const std::vector<std::string> methods = OrderedMethods(lb, privileged);
    if (privileged && !methods.empty()) out += "\\midrule\n";
    for (const std::string& method : methods) {
      out += privileged ? "\\textcolor{gray}{" + L(method) + "$^\\dagger$}" : L(method);
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        for (const std::string& m : MetricNames()) {
          if (row == nullptr) {
            out += " & --";
            continue;
          }
          const std::optional<double> v = MetricOf(*row, m);
          out += " & " + Value(v, lb.IsBest(*row, m), privileged, TrialSpreadOf(*row, m));
        }
      }
      out += " \\\\\n";
    }
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  std::vector<std::string> notes = {"Lower is better; bold: best among methods that used no ground truth; n/a: "
                                    "undefined; --: no run. Protocol " + lb.protocol->Id() + "." +
                                    (AnyRepeatedTrials(lb) ? " a +- b: mean +- standard deviation over repeated trials." : "")};
  for (const std::string& n : LeaderboardFootnotes(lb)) notes.push_back(n);
  // The dagger is markup: escape the note text only.
  out += "\\par\\smallskip\\noindent{\\footnotesize\\setlength{\\parindent}{0pt}\n";
  for (std::size_t i = 0; i < notes.size(); ++i) {
    if (notes[i].rfind("\u2020 ", 0) == 0) {  // the dagger of privileged rows
      out += "$^\\dagger$ " + L(notes[i].substr(std::string("\u2020 ").size())) + "\\par\n";
    } else {
      out += L(notes[i]) + "\\par\n";
    }
  }
  out += "}\n";
  ProvenanceComment(out, doc, AllRunIds(lb));
}

std::string TexPoseMetric(const std::string& m) {
  if (m == "ate") return "ATE [m]";
  if (m == "ape_rot") return "APE$_{rot}$ [deg]";
  if (m == "rpe_trans") return "RPE$_{trans}$ [m]";
  return "RPE$_{rot}$ [deg]";
}

void PoseErrors(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  if (!AnyPoseErrors(lb)) return;
  out += "\n\\medskip\\noindent\\textbf{Pose errors (APE, RPE)}\\par\\smallskip\n\\begin{tabular}{ll" +
         std::string(PoseErrorMetricNames().size(), 'c') + "l}\n\\toprule\n\\textbf{Method} & \\textbf{Dataset}";
  for (const std::string& m : PoseErrorMetricNames()) out += " & " + TexPoseMetric(m);
  out += " & RPE pairs \\\\\n\\midrule\n";
  for (bool privileged : {false, true}) {
    for (const std::string& method : OrderedMethods(lb, privileged)) {
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        if (row == nullptr) continue;
        out += (privileged ? "\\textcolor{gray}{" + L(method) + "$^\\dagger$}" : L(method)) + " & " + L(DatasetTitle(d));
        for (const std::string& m : PoseErrorMetricNames()) {
          out += " & " + Value(MetricOf(*row, m), false, privileged, TrialSpreadOf(*row, m));
        }
        out += " & " + L(RpePairsText(*row)) + " \\\\\n";
      }
    }
  }
  out += "\\bottomrule\n\\end{tabular}\n";
  Notes(out, {PoseErrorsNote(*lb.protocol)}, doc, AllRunIds(lb));
}

void Conditions(std::string& out, const ReportDocument& doc) {
  for (const ConditionTable& t : doc.conditions) {
    std::string by;
    for (const std::string& tag : t.tags) by += (by.empty() ? "" : ", ") + tag;
    out += "\n\\medskip\\noindent\\textbf{" + L(MetricLabel(t.metric) + " on " + DatasetTitle(t.dataset) + " by " + by) +
           "}\\par\\smallskip\n\\begin{tabular}{l" + std::string(t.values.size(), 'c') + "}\n\\toprule\n\\textbf{Method}";
    for (std::size_t i = 0; i < t.values.size(); ++i) {
      out += " & \\textbf{" + L(t.values[i]) + "} (" + std::to_string(t.value_sequences[i]) + ")";
    }
    out += " \\\\\n\\midrule\n";
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      out += t.privileged[r] ? "\\textcolor{gray}{" + L(t.methods[r]) + "$^\\dagger$}" : L(t.methods[r]);
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const ConditionCell& cell = t.cells[r][c];
        const bool best = t.IsBest(r, c);
        out += " & " + Value(cell.value, best, t.privileged[r]) + " (" + std::to_string(cell.sequences) + ")";
      }
      out += " \\\\\n";
    }
    out += "\\bottomrule\n\\end{tabular}\n";
    std::vector<std::string> notes = {"Each cell: value (scored sequences with that tag value)."};
    notes.insert(notes.end(), t.notes.begin(), t.notes.end());
    Notes(out, notes, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

// --by-frames: the span ATE table (the paper's Day / Night / Rainy / Light
// layout) and the drift attribution; the share bins stay in md/html/csv/json.
void FrameConditions(std::string& out, const ReportDocument& doc) {
  for (const FrameBreakdownTable& t : doc.frame_conditions) {
    out += "\n\\medskip\\noindent\\textbf{" + L("ATE [m] within spans of frames on " + DatasetTitle(t.dataset) + " by " + t.tag) +
           "}\\par\\smallskip\n\\begin{tabular}{l" + std::string(t.values.size(), 'c') + "}\n\\toprule\n\\textbf{Method}";
    for (std::size_t i = 0; i < t.values.size(); ++i) {
      out += " & \\textbf{" + L(t.values[i]) + "} (" + std::to_string(t.value_frames[i]) + ")";
    }
    out += " \\\\\n\\midrule\n";
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      out += t.privileged[r] ? "\\textcolor{gray}{" + L(t.methods[r]) + "$^\\dagger$}" : L(t.methods[r]);
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        out += " & " + Value(t.spans[r][c].ate, t.IsBestSpan(r, c), t.privileged[r]) + " (" +
               std::to_string(t.spans[r][c].spans) + ")";
      }
      out += " \\\\\n";
    }
    out += "\\bottomrule\n\\end{tabular}\n";
    std::vector<std::string> notes = {FrameSpansNote()};
    notes.insert(notes.end(), t.notes.begin(), t.notes.end());
    Notes(out, notes, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

void Attribution(std::string& out, const ReportDocument& doc) {
  for (const AttributionTable& t : doc.attribution) {
    out += "\n\\medskip\\noindent\\textbf{" + L("Drift attribution on " + DatasetTitle(t.dataset)) +
           "}\\par\\smallskip\n\\begin{tabular}{lcccccccc}\n\\toprule\n\\textbf{Method} & ATE & rot. & scale & heading & "
           "$t_{err}$ & rot. & scale & heading \\\\\n\\midrule\n";
    for (const AttributionRow& r : t.rows) {
      out += r.privileged ? "\\textcolor{gray}{" + L(r.method) + "$^\\dagger$}" : L(r.method);
      for (const DriftAttribution* a : {&r.dataset.ate, &r.dataset.t_err}) {
        out += " & " + FormatOptional(a->total(), kTableDecimals);
        for (std::size_t k = 0; k < kDriftParts; ++k) out += " & " + L(FormatShare(a->shares[k]));
      }
      out += " \\\\\n";
    }
    out += "\\bottomrule\n\\end{tabular}\n";
    std::vector<std::string> notes = {"Share of the error removed by the ground truth's rotation increments, step "
                                      "lengths (scale) or step directions (heading), Shapley-averaged."};
    notes.insert(notes.end(), t.notes.begin(), t.notes.end());
    Notes(out, notes, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

void Sequences(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  for (const std::string& d : lb.datasets) {
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      out += "\n\\medskip\\noindent\\textbf{" + L(DatasetTitle(d) + ": " + method + " per sequence") +
             "}\\par\\smallskip\n\\begin{tabular}{ll" + std::string(SequenceMetricNames().size() + 1, 'r') +
             "l}\n\\toprule\nSequence & Status";
      for (const std::string& m : SequenceMetricNames()) {
        out += " & " + (std::find(MetricNames().begin(), MetricNames().end(), m) != MetricNames().end() ? TexMetric(m)
                                                                                                    : TexPoseMetric(m));
      }
      out += " & Segments & Reason \\\\\n\\midrule\n";
      for (const SequenceRow& s : row->per_sequence) {
        const SequenceRecord& r = s.record;
        out += L(r.sequence_id) + " & " + ToString(r.status);
        for (const std::string& m : SequenceMetricNames()) {
          out += " & " + CellText(MetricOf(r, m), TrialSpreadOf(*row, r.sequence_id, m), "$\\pm$");
        }
        out += " & " + SegmentsCell(s) + " & " + L(r.reason) + " \\\\\n";
      }
      out += "\\bottomrule\n\\end{tabular}\n";
      Notes(out, {}, doc, row->run_ids);
    }
  }
}

}  // namespace

std::string RenderLatex(const ReportDocument& doc) {
  std::string out =
      "% vo-bench report (booktabs fragment). Needs \\usepackage{booktabs} and \\usepackage{xcolor}.\n";
  LeaderboardSection(out, doc);
  PoseErrors(out, doc);
  Conditions(out, doc);
  FrameConditions(out, doc);
  Attribution(out, doc);
  if (doc.options.sequences) Sequences(out, doc);
  return out;
}

}  // namespace vo::reports
