#include <algorithm>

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

std::string Value(const std::optional<double>& v, bool best, bool privileged, const Statistics* spread = nullptr) {
  std::string s = CellText(v, spread, " ± ");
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
          out += " " + Value(v, lb.IsBest(*row, m), privileged, TrialSpreadOf(*row, m)) + " |";
        }
      }
      out += "\n";
    }
  }
  out += "\nLower is better; **bold**: best among methods that used no ground truth; n/a: undefined "
         "(e.g. no segment of 100 m or more).";
  if (AnyRepeatedTrials(lb)) out += " a ± b: mean ± standard deviation over repeated trials (see Repeated trials).";
  out += "\n";
  const std::vector<std::string> notes = LeaderboardFootnotes(lb);
  if (!notes.empty()) {
    out += "\n";
    for (const std::string& n : notes) out += "- " + M(n) + "\n";
  }
  Provenance(out, doc, AllRunIds(lb));
}

void PoseErrors(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  if (!AnyPoseErrors(lb)) return;
  out += "## Pose errors (APE, RPE)\n\n| Method | Dataset |";
  std::string rule = "| --- | --- |";
  for (const std::string& m : PoseErrorMetricNames()) {
    out += " " + M(MetricLabel(m)) + " |";
    rule += " ---: |";
  }
  out += " RPE pairs |\n" + rule + " --- |\n";
  for (bool privileged : {false, true}) {
    for (const std::string& method : OrderedMethods(lb, privileged)) {
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        if (row == nullptr) continue;
        out += "| " + (privileged ? "*" + M(method) + "* †" : M(method)) + " | " + M(DatasetTitle(d)) + " |";
        for (const std::string& m : PoseErrorMetricNames()) {
          out += " " + Value(MetricOf(*row, m), false, privileged, TrialSpreadOf(*row, m)) + " |";
        }
        out += " " + M(RpePairsText(*row)) + " |\n";
      }
    }
  }
  out += "\n" + M(PoseErrorsNote(*lb.protocol)) + "\n\n";
}

void Trials(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  if (!AnyRepeatedTrials(lb)) return;
  out += "## Repeated trials\n\n| Method | Dataset | Trials |";
  std::string rule = "| --- | --- | ---: |";
  for (const std::string& m : MetricNames()) {
    out += " " + M(MetricLabel(m)) + " mean ± std (min / median / max) |";
    rule += " ---: |";
  }
  out += "\n" + rule + "\n";
  for (const LeaderboardRow& row : lb.rows) {
    if (!row.repeated()) continue;
    out += "| " + M(row.method) + " | " + M(DatasetTitle(row.dataset)) + " | " + std::to_string(row.trials.size()) + " |";
    for (const std::string& m : MetricNames()) {
      const Statistics* s = TrialSpreadOf(row, m);
      out += s == nullptr ? " n/a |"
                          : " " + FormatFixed(s->mean, kTableDecimals) + " ± " + FormatFixed(s->std, kTableDecimals) +
                                " (" + FormatFixed(s->min, kTableDecimals) + " / " + FormatFixed(s->median, kTableDecimals) +
                                " / " + FormatFixed(s->max, kTableDecimals) + ") |";
    }
    out += "\n";
  }
  out += "\nOne entry per configuration: runs that differ only in their seed (`vo-bench run --trials K`). Each "
         "trial is aggregated under the protocol first; the leaderboard shows the mean over trials; std is the "
         "population deviation over trials.\n\n";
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

std::string MethodCell(const std::string& method, bool privileged) {
  return privileged ? "*" + M(method) + "* †" : M(method);
}

// --by-frames: ATE within tagged spans, then t_err by the share of a
// segment's frames carrying each value.
void FrameConditions(std::string& out, const ReportDocument& doc) {
  for (const std::string& n : doc.frame_condition_notes) out += M(n) + "\n\n";
  for (const FrameBreakdownTable& t : doc.frame_conditions) {
    out += "## Frame-level breakdown: ATE [m] within spans of frames on " + M(DatasetTitle(t.dataset)) + " by " +
           M(t.tag) + "\n\n| Method |";
    std::string rule = "| --- |";
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      out += " " + M(t.values[c]) + " (" + std::to_string(t.value_frames[c]) + " frames) |";
      rule += " ---: |";
    }
    out += "\n" + rule + "\n";
    for (std::size_t r = 0; r < t.methods.size(); ++r) {
      out += "| " + MethodCell(t.methods[r], t.privileged[r]) + " |";
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const FrameSpanCell& cell = t.spans[r][c];
        out += " " + Value(cell.ate, t.IsBestSpan(r, c), t.privileged[r]) + " (" + std::to_string(cell.spans) + "/" +
               std::to_string(cell.frames) + ") |";
      }
      out += "\n";
    }
    out += "\n" + M(FrameSpansNote()) + "\n\n";
    bool any_segments = false;
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      if (t.values[c] == kUntaggedFrames || !t.HasSegments(c)) continue;
      any_segments = true;
      out += "t_err [%] by the share of a segment's frames with " + M(t.tag) + "=" + M(t.values[c]) +
             " (segments/frames):\n\n| Method |";
      std::string bins_rule = "| --- |";
      for (std::size_t b = 0; b < kShareBins; ++b) {
        out += " " + M(ShareBinLabel(b)) + " |";
        bins_rule += " ---: |";
      }
      out += "\n" + bins_rule + "\n";
      for (std::size_t r = 0; r < t.methods.size(); ++r) {
        out += "| " + MethodCell(t.methods[r], t.privileged[r]) + " |";
        for (const ShareBinCell& cell : t.bins[r][c]) {
          out += " " + Value(cell.t_err, false, t.privileged[r]) + " (" + std::to_string(cell.segments) + "/" +
                 std::to_string(cell.frames) + ") |";
        }
        out += "\n";
      }
      out += "\n";
    }
    if (!any_segments) out += "No segment of 100 m or more: no t_err by the share of tagged frames.\n\n";
    for (const std::string& n : t.notes) out += "- " + M(n) + "\n";
    Provenance(out, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

void Attribution(std::string& out, const ReportDocument& doc) {
  for (const AttributionTable& t : doc.attribution) {
    out += "## Drift attribution on " + M(DatasetTitle(t.dataset)) +
           "\n\n| Method | ATE [m] | rotation | scale | heading | t_err [%] | rotation | scale | heading |\n"
           "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
    for (const AttributionRow& r : t.rows) {
      out += "| " + MethodCell(r.method, r.privileged) + " |";
      for (const DriftAttribution* a : {&r.dataset.ate, &r.dataset.t_err}) {
        out += " " + FormatOptional(a->total(), kTableDecimals) + " |";
        for (std::size_t k = 0; k < kDriftParts; ++k) out += " " + FormatShare(a->shares[k]) + " |";
      }
      out += "\n";
    }
    out += "\nShare of the error removed by giving the estimate the ground truth's rotation increments, step lengths "
           "(scale) or step directions (heading), averaged over the orders of correction (Shapley); negative: "
           "correcting that part alone makes the error larger.\n";
    for (const std::string& n : t.notes) out += "- " + M(n) + "\n";
    out += "\n";
  }
}

// The sequences whose error grew fastest, per dataset and method.
void WorstSpans(std::string& out, const ReportDocument& doc) {
  if (doc.worst_spans.empty()) return;
  out += "## Where the error grows fastest\n\n";
  std::string group;
  std::vector<const SequenceWorstSpans*> rows;
  auto flush = [&] {
    if (rows.empty()) return;
    std::stable_sort(rows.begin(), rows.end(), [](const SequenceWorstSpans* a, const SequenceWorstSpans* b) {
      return a->spans.front().rate > b->spans.front().rate;
    });
    out += "### " + M(DatasetTitle(rows.front()->dataset)) + ": " + M(rows.front()->method) +
           "\n\n| sequence | frames | peak | growth | tags |\n| --- | --- | ---: | ---: | --- |\n";
    const std::size_t shown = std::min(rows.size(), doc.options.max_plotted_sequences);
    for (std::size_t i = 0; i < shown; ++i) {
      const SequenceWorstSpans& w = *rows[i];
      const WorstSpan& s = w.spans.front();
      out += "| " + M(w.sequence) + " | " + std::to_string(s.first_frame) + "-" + std::to_string(s.last_frame) + " | " +
             std::to_string(s.peak_frame) + " | " + FormatGrowth(s.rate) + " | " + M(w.span_tags.front()) + " |\n";
    }
    if (shown < rows.size()) {
      out += "\n" + std::to_string(rows.size() - shown) + " more sequence(s) (--max-plots sets how many).\n";
    }
    out += "\n";
    rows.clear();
  };
  for (const SequenceWorstSpans& w : doc.worst_spans) {
    if (w.dataset + "\n" + w.method != group) {
      flush();
      group = w.dataset + "\n" + w.method;
    }
    rows.push_back(&w);
  }
  flush();
  out += "Growth: the translation error of a 10 m window around the peak frame per metre of its path (a local t_err).\n\n";
}

void Sequences(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  for (const std::string& d : lb.datasets) {
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      out += "### " + M(DatasetTitle(d)) + ": " + M(method) + " per sequence\n\n";
      out += "| sequence | status |";
      std::string rule = "| --- | --- |";
      for (const std::string& m : SequenceMetricNames()) {
        out += " " + M(MetricLabel(m)) + " |";
        rule += " ---: |";
      }
      out += " segments | tags | reason |\n" + rule + " ---: | --- | --- |\n";
      for (const SequenceRow& s : row->per_sequence) {
        const SequenceRecord& r = s.record;
        std::string tags;
        if (r.tags.is_object()) {
          for (const auto& [k, v] : r.tags.items()) tags += (tags.empty() ? "" : ", ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
        }
        out += "| " + M(r.sequence_id) + " | " + ToString(r.status) + " |";
        for (const std::string& m : SequenceMetricNames()) {
          out += " " + CellText(MetricOf(r, m), TrialSpreadOf(*row, r.sequence_id, m), " ± ") + " |";
        }
        out += " " + SegmentsCell(s) + " | " + M(tags) + " | " + M(r.reason) + " |\n";
      }
      Provenance(out, doc, row->run_ids);
    }
  }
}

}  // namespace

std::string RenderMarkdown(const ReportDocument& doc) {
  std::string out = "# vo-bench report\n\n";
  LeaderboardSection(out, doc);
  PoseErrors(out, doc);
  Trials(out, doc);
  Conditions(out, doc);
  FrameConditions(out, doc);
  Attribution(out, doc);
  if (doc.options.sequences) WorstSpans(out, doc);
  if (doc.options.sequences) Sequences(out, doc);
  return out;
}

}  // namespace vo::reports
