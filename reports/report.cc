#include "reports/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "metrics/alignment.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/utc_time.h"
#include "reports/escaping.h"
#include "reports/figures.h"
#include "reports/stored_pair.h"
#include "vo_bench/version.h"

namespace vo::reports {

std::optional<Format> ParseFormat(const std::string& typed) {
  const std::string name = CanonicalName(typed);
  if (name == "md" || name == "markdown") return Format::kMarkdown;
  if (name == "tex" || name == "latex") return Format::kLatex;
  if (name == "html") return Format::kHtml;
  if (name == "csv") return Format::kCsv;
  if (name == "json") return Format::kJson;
  return std::nullopt;
}


std::string SegmentsCell(const SequenceRow& row) {
  return row.segment_count_known ? std::to_string(row.record.segments) : std::string("n/a");
}

bool MethodPrivileged(const Leaderboard& lb, const std::string& method) {
  for (const LeaderboardRow& r : lb.rows) {
    if (r.method == method && r.privileged) return true;
  }
  return false;
}

std::vector<std::string> OrderedMethods(const Leaderboard& lb, bool privileged) {
  std::vector<std::string> out;
  for (const std::string& m : lb.methods) {
    if (MethodPrivileged(lb, m) == privileged) out.push_back(m);
  }
  return out;
}

std::vector<std::string> LeaderboardFootnotes(const Leaderboard& lb) {
  std::vector<std::string> notes;
  // method -> alignments it used.
  std::map<std::string, std::set<std::string>> used;
  for (const LeaderboardRow& r : lb.rows) {
    if (!r.privileged) continue;
    used[r.method].insert(r.alignment);
    for (const SequenceRow& s : r.per_sequence) {
      if (s.record.privileged && !s.record.alignment.empty()) used[r.method].insert(s.record.alignment);
    }
  }
  for (const std::string& m : OrderedMethods(lb, true)) {
    std::string n = "\u2020 " + m + " used ground truth in its alignment: ";
    bool first = true;
    for (const std::string& a : used[m]) {
      n += (first ? "" : "; ") + a + " (" + AlignmentExplanation(a) + ")";
      first = false;
    }
    notes.push_back(n + "; shown apart and not ranked.");
  }
  for (const LeaderboardRow& r : lb.rows) {
    for (const std::string& note : r.notes) notes.push_back(r.method + " on " + DatasetTitle(r.dataset) + ": " + note);
  }
  return notes;
}

std::vector<std::int64_t> AllRunIds(const Leaderboard& lb) {
  std::vector<std::int64_t> ids;
  for (const RunProvenance& r : lb.runs) ids.push_back(r.run.id);
  return ids;
}

std::vector<std::int64_t> RunIdsOf(const Leaderboard& lb, const std::string& dataset) {
  std::vector<std::int64_t> ids;
  for (const LeaderboardRow& r : lb.rows) {
    if (r.dataset == dataset) ids.insert(ids.end(), r.run_ids.begin(), r.run_ids.end());
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<std::string> ProvenanceLines(const ReportDocument& doc, const std::vector<std::int64_t>& run_ids) {
  const Leaderboard& lb = doc.leaderboard;
  std::size_t scored = 0, failed = 0;
  std::set<std::string> alignments, intrinsics;
  for (const LeaderboardRow& r : lb.rows) {
    if (std::find_first_of(r.run_ids.begin(), r.run_ids.end(), run_ids.begin(), run_ids.end()) == r.run_ids.end()) {
      continue;
    }
    scored += r.sequences;
    failed += r.failed;
  }
  for (const RunProvenance& p : lb.runs) {
    if (std::find(run_ids.begin(), run_ids.end(), p.run.id) == run_ids.end()) continue;
    alignments.insert(p.run.alignment);
    intrinsics.insert(p.run.intrinsics.empty() ? "n/a" : p.run.intrinsics);
  }
  auto join = [](const std::set<std::string>& s) {
    std::string out;
    for (const std::string& v : s) out += (out.empty() ? "" : ", ") + v;
    return out.empty() ? std::string("n/a") : out;
  };
  std::vector<std::string> lines;
  lines.push_back(std::string("vo-bench ") + kToolVersion + ", protocol " + lb.protocol->Id() + " (" + lb.protocol->name +
                  " version " + std::to_string(lb.protocol->version) + "), alignment " + join(alignments) +
                  ", intrinsics " + join(intrinsics) + "; " + std::to_string(scored) + " sequences scored, " +
                  std::to_string(failed) + " failed; generated " + doc.generated_at);
  for (const RunProvenance& p : lb.runs) {
    if (std::find(run_ids.begin(), run_ids.end(), p.run.id) != run_ids.end()) lines.push_back(p.Describe());
  }
  return lines;
}

std::string CellText(const std::optional<double>& value, const Statistics* spread, const std::string& plus_minus) {
  std::string s = FormatOptional(value, kTableDecimals);
  if (value && spread != nullptr) s += plus_minus + FormatFixed(spread->std, kTableDecimals);
  return s;
}

std::string RpePairsText(const LeaderboardRow& row) {
  return row.rpe ? DescribeRpeOptions(*row.rpe) : std::string("not stored (imported or older results)");
}

std::string PoseErrorsNote(const Protocol& protocol) {
  return "ATE and APE rot: RMSE of the per-frame translation (m) and rotation (deg) errors after the run's alignment; "
         "RPE trans and rot: RMSE over the pairs named, E = inv(inv(G_i) G_j) inv(P_i) P_j (" +
         ToString(protocol.pose_inverse) + " inverse, " + ToString(protocol.rotation_angle) +
         " angle); per dataset the mean of the sequences' RMSEs. Every statistic (rmse, mean, median, std, min, max, "
         "sse, count) of every sequence is in the JSON report.";
}

std::string TrialSeedsText(const LeaderboardRow& row) {
  std::string s = "seeds";
  for (std::size_t i = 0; i < row.trials.size(); ++i) s += (i == 0 ? " " : ", ") + std::to_string(row.trials[i].seed);
  return s;
}

bool AnyPoseErrors(const Leaderboard& lb) {
  for (const LeaderboardRow& r : lb.rows) {
    if (r.rpe) return true;
  }
  return false;
}

bool AnyRepeatedTrials(const Leaderboard& lb) {
  for (const LeaderboardRow& r : lb.rows) {
    if (r.repeated()) return true;
  }
  return false;
}

std::string FormatShare(const std::optional<double>& share) {
  if (!share) return "n/a";
  char b[32];
  // No "-0%": a share that rounds to 0 is 0.
  const double percent = std::abs(100.0 * *share) < 0.5 ? 0.0 : 100.0 * *share;
  std::snprintf(b, sizeof b, "%.0f%%", percent);
  return b;
}

std::string FrameSpansNote() {
  return "Each cell: the mean ATE of the spans of consecutive frames carrying the value, each span re-based on its "
         "first frame so that it is charged only the error made within it (spans/frames in them). Headers: every "
         "frame carrying the value; a lone frame is no span (it has no motion to be wrong about).";
}

std::string FormatGrowth(double rate) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f%%", 100.0 * rate);
  return b;
}

namespace {

// The condition a sequence is plotted for: its values of the --by tags, else
// the derived condition (Day / Night / Rainy / ...), else "(untagged)".
std::string PlotCondition(const SequenceRecord& record, const std::vector<std::string>& by_tags) {
  if (!by_tags.empty()) return ConditionKey(record, by_tags);
  return DerivedCondition(record.tags).value_or("(untagged)");
}

// The sequences whose trajectories are drawn: scored ones, taken in turn
// from each condition (round robin, each condition's in row order) so that
// a capped selection still shows every condition; `total` counts every
// scored one, `conditions` the conditions there are.
std::vector<std::string> PlottedSequences(const Leaderboard& lb, const std::string& dataset, std::size_t max,
                                          const std::vector<std::string>& by_tags, std::size_t& total,
                                          std::size_t& conditions) {
  std::vector<std::string> keys;  // in order of first appearance
  std::map<std::string, std::vector<std::string>> ids_of;
  std::set<std::string> seen;
  for (const std::string& m : lb.methods) {
    const LeaderboardRow* row = lb.Find(m, dataset);
    // Imported results keep no trajectories: nothing of theirs to draw.
    if (row == nullptr || row->method_kind == "imported") continue;
    for (const SequenceRow& s : row->per_sequence) {
      if (s.record.status != SequenceStatus::kOk || !seen.insert(s.record.sequence_id).second) continue;
      const std::string key = PlotCondition(s.record, by_tags);
      if (!ids_of.contains(key)) keys.push_back(key);
      ids_of[key].push_back(s.record.sequence_id);
    }
  }
  total = seen.size();
  conditions = keys.size();
  std::vector<std::string> ids;
  for (std::size_t pass = 0; ids.size() < std::min(max, total); ++pass) {
    for (const std::string& key : keys) {
      if (pass < ids_of[key].size() && ids.size() < max) ids.push_back(ids_of[key][pass]);
    }
  }
  return ids;
}

// A stored sequence's GT and estimate as scored (LoadStoredPair: paired as
// the runner pairs them, re-based as the protocol says, after the run's
// alignment); trajectories that no longer pair are plotted as stored,
// re-based on their first frame.
std::pair<Trajectory, Trajectory> ScoredTrajectories(ResultsStore& store, const SequenceRow& s,
                                                     const Protocol& protocol) {
  if (std::optional<StoredPair> p = LoadStoredPair(store, s, protocol)) {
    return {std::move(p->prepared.gt), std::move(p->prepared.est)};
  }
  Trajectory gt = store.LoadTrajectory(s.run_id, s.record.sequence_id, "gt");
  Trajectory est = store.LoadTrajectory(s.run_id, s.record.sequence_id, "estimate");
  if (!gt.empty()) gt = RebasedOnFirstFrame(gt);
  if (!est.empty()) est = RebasedOnFirstFrame(est);
  return {std::move(gt), std::move(est)};
}

// Top-down (x right, z forward in camera-0 axes), thinned to at most
// `max_points` points, the last pose kept.
std::vector<std::pair<double, double>> TopDown(const Trajectory& t, std::size_t max_points = 800) {
  std::vector<std::pair<double, double>> points;
  if (t.empty()) return points;
  const std::size_t stride = std::max<std::size_t>(1, (t.size() + max_points - 1) / max_points);
  for (std::size_t i = 0; i < t.size(); i += stride) points.emplace_back(t.poses[i].translation.x(), t.poses[i].translation.z());
  if ((t.size() - 1) % stride != 0) points.emplace_back(t.poses.back().translation.x(), t.poses.back().translation.z());
  return points;
}

std::string TrajectoryFigureSvg(const std::string& title, const Trajectory& gt,
                                const std::vector<std::pair<std::string, Trajectory>>& estimates,
                                const std::string& subtitle) {
  LineChart chart;
  chart.title = title;
  chart.subtitle = subtitle;
  chart.x_label = "x [m]";
  chart.y_label = "z [m]";
  chart.equal_aspect = true;
  if (!gt.empty()) chart.series.push_back({"ground truth", TopDown(gt), true, false, {}});
  for (const auto& [name, t] : estimates) chart.series.push_back({name, TopDown(t), false, false, {}});
  FigureSize size;
  size.width = 366;
  size.height = 330;
  return RenderFigure(chart, FigureFormat::kSvg, size);
}

std::string PerLengthFigureSvg(const std::string& title, bool rotation,
                               const std::vector<std::pair<std::string, std::vector<LengthErrors>>>& methods) {
  LineChart chart;
  chart.title = title;
  chart.x_label = "segment length [m]";
  chart.y_label = rotation ? "r_err [deg/100m]" : "t_err [%]";
  for (const auto& [name, lengths] : methods) {
    LineSeries s{name, {}, false, true, {}};
    for (const LengthErrors& l : lengths) {
      if (l.segments > 0) s.points.emplace_back(l.length_m, rotation ? ToDegPer100m(l.r_err) : ToPercent(l.t_err));
    }
    chart.series.push_back(std::move(s));
  }
  FigureSize size;
  size.width = 556;
  size.height = 300;
  return RenderFigure(chart, FigureFormat::kSvg, size);
}

// One top-down figure per plotted sequence: GT and every method's estimate.
void AddTrajectoryFigures(ResultsStore& store, const std::string& dataset, ReportDocument& doc) {
  const Leaderboard& lb = doc.leaderboard;
  std::size_t total = 0, conditions = 0;
  const std::vector<std::string> ids =
      PlottedSequences(lb, dataset, doc.options.max_plotted_sequences, doc.options.by_tags, total, conditions);
  std::size_t plotted = 0;
  std::set<std::string> plotted_conditions;
  for (const std::string& id : ids) {
    Trajectory gt;
    std::vector<std::pair<std::string, Trajectory>> estimates;
    std::string ates, condition;
    for (const std::string& m : lb.methods) {
      const LeaderboardRow* row = lb.Find(m, dataset);
      if (row == nullptr) continue;
      for (const SequenceRow& s : row->per_sequence) {
        if (s.record.sequence_id != id || s.record.status != SequenceStatus::kOk) continue;
        auto [run_gt, est] = ScoredTrajectories(store, s, *lb.protocol);
        if (gt.empty()) gt = std::move(run_gt);
        if (est.empty()) continue;
        estimates.emplace_back(m, std::move(est));
        // The ATE each estimate was scored with, as the tables print it; of
        // repeated trials the mean, and which trial is drawn.
        ates += (ates.empty() ? "ATE " : ", ") + m + " " + FormatOptional(s.record.scores.ate, kTableDecimals) + " m";
        if (row->repeated()) {
          ates += " (mean of " + std::to_string(row->trials.size()) + " trials; drawn: seed " +
                  std::to_string(row->trials.back().seed) + ")";
        }
        condition = PlotCondition(s.record, doc.options.by_tags);
      }
    }
    if (gt.empty() && estimates.empty()) continue;
    plotted_conditions.insert(condition);
    const std::string title = DatasetTitle(dataset) + " " + id + " (top-down" +
                              (condition == "(untagged)" ? "" : ", " + condition) + ")";
    doc.trajectories.push_back({dataset, id, TrajectoryFigureSvg(title, gt, estimates, ates),
                                ates.empty() ? title : title + "; " + ates});
    ++plotted;
  }
  if (plotted == 0) {
    bool imported = false;
    for (const LeaderboardRow& r : lb.rows) imported |= r.dataset == dataset && r.method_kind == "imported";
    doc.plot_notes.push_back(DatasetTitle(dataset) + ": no stored trajectories to plot" +
                             (imported ? " (imported results keep per-sequence values only)" : ""));
    return;
  }
  if (total > plotted) {
    doc.plot_notes.push_back(DatasetTitle(dataset) + ": trajectories of " + std::to_string(plotted) + " of " +
                             std::to_string(total) + " scored sequences plotted, taken in turn from each of the " +
                             std::to_string(conditions) + " conditions (" + std::to_string(plotted_conditions.size()) +
                             " shown; --max-plots sets how many)");
  }
  doc.plot_notes.push_back(DatasetTitle(dataset) +
                           (lb.protocol->rebase == Rebase::kFirstFrame ? ": trajectories re-based on their first frame"
                                                                        : ": trajectories as stored") +
                           "; estimates shown after their run's alignment, as scored");
}

// t_err and r_err per segment length from the stored segments, pooled over
// the dataset, one curve per method.
void AddPerLengthCurves(ResultsStore& store, const std::string& dataset, ReportDocument& doc) {
  const Leaderboard& lb = doc.leaderboard;
  std::vector<std::pair<std::string, std::vector<LengthErrors>>> curves;
  std::vector<std::pair<std::string, std::vector<SegmentError>>> segments_of;
  for (const std::string& m : lb.methods) {
    const LeaderboardRow* row = lb.Find(m, dataset);
    if (row == nullptr) continue;
    std::vector<SegmentError> pooled;
    for (std::int64_t run : row->run_ids) {
      for (auto& [seq, segments] : store.SegmentsOfRun(run)) pooled.insert(pooled.end(), segments.begin(), segments.end());
    }
    if (pooled.empty()) continue;
    curves.emplace_back(m, ErrorsPerLength(pooled, lb.protocol->segments));
    segments_of.emplace_back(m + (row->privileged ? " \u2020" : ""), std::move(pooled));
  }
  if (curves.empty()) {
    doc.plot_notes.push_back(DatasetTitle(dataset) + ": no per-segment errors stored, no per-length curves");
    return;
  }
  FigureSize box_size;
  box_size.width = 556;
  box_size.height = 300;
  doc.per_length.push_back(
      {dataset, PerLengthFigureSvg(DatasetTitle(dataset) + ": t_err per segment length", false, curves),
       PerLengthFigureSvg(DatasetTitle(dataset) + ": r_err per segment length", true, curves),
       RenderFigure(SegmentErrorBoxes(DatasetTitle(dataset) + ": t_err of every segment, per length",
                                      segments_of, lb.protocol->segments.lengths_m, false),
                    FigureFormat::kSvg, box_size)});
}

// The report metric's per-sequence values per method: for every dataset
// (imported results have no trajectories, and a mean hides the spread).
void AddDistribution(const std::string& dataset, ReportDocument& doc) {
  const Leaderboard& lb = doc.leaderboard;
  const std::string& metric = doc.options.metric;
  std::vector<std::pair<std::string, std::vector<double>>> methods;
  std::size_t values = 0;
  for (const std::string& m : lb.methods) {
    const LeaderboardRow* row = lb.Find(m, dataset);
    if (row == nullptr) continue;
    std::vector<double> v;
    for (const SequenceRow& s : row->per_sequence) {
      if (s.record.status != SequenceStatus::kOk) continue;
      if (const std::optional<double> x = MetricOf(s.record, metric)) v.push_back(*x);
    }
    values += v.size();
    methods.emplace_back(m + (row->privileged ? " \u2020" : ""), std::move(v));
  }
  if (values == 0) return;
  DotChart chart;
  chart.title = DatasetTitle(dataset) + ": " + MetricLabel(metric) + " per sequence";
  chart.y_label = MetricLabel(metric);
  chart.columns = std::move(methods);
  FigureSize size;
  size.width = std::max(260.0, 70.0 + 90.0 * static_cast<double>(chart.columns.size()));
  size.height = 300;
  std::string counts;
  for (const auto& [name, v] : chart.columns) counts += (counts.empty() ? "" : ", ") + name + " n=" + std::to_string(v.size());
  doc.distributions.push_back(
      {dataset, metric, RenderFigure(chart, FigureFormat::kSvg, size), chart.title + " (" + counts + ")"});
}

// Error timelines of the sequences whose trajectories are plotted.
void AddTimelines(ResultsStore& store, const std::string& dataset, ReportDocument& doc) {
  std::size_t total = 0, conditions = 0;
  const std::vector<std::string> ids =
      PlottedSequences(doc.leaderboard, dataset, doc.options.max_plotted_sequences, doc.options.by_tags, total, conditions);
  for (SequenceTimeline& t : BuildTimelines(store, doc.leaderboard, dataset, ids, doc.plot_notes)) {
    doc.timelines.push_back(std::move(t));
  }
}

void AddPlots(ResultsStore& store, ReportDocument& doc) {
  for (const std::string& dataset : doc.leaderboard.datasets) {
    AddDistribution(dataset, doc);
    AddTrajectoryFigures(store, dataset, doc);
    AddPerLengthCurves(store, dataset, doc);
    AddTimelines(store, dataset, doc);
  }
}

// The tags a --by-frames TAG could have meant: the stored frame tags' keys,
// the sequence tags' keys, and the derived condition.
std::vector<std::string> FrameLevelTagNames(StoredDiagnostics& diagnostics, const Leaderboard& lb) {
  std::set<std::string> names = {"condition"};
  for (const LeaderboardRow& row : lb.rows) {
    for (const SequenceRow& s : row.per_sequence) {
      for (const auto& [key, value] : s.record.tags.items()) names.insert(key);
      if (const SequenceDiagnostics* d = diagnostics.Find(s.run_id, s.record.sequence_id)) {
        for (const auto& [key, runs] : d->frame_tags.keys) names.insert(key);
      }
    }
  }
  return {names.begin(), names.end()};
}

// `--by-frames TAG` tables, and the drift attribution the runs stored.
void AddFrameLevelSections(ResultsStore& store, ReportDocument& doc) {
  StoredDiagnostics diagnostics(store, false);
  for (const std::string& tag : doc.options.by_frames) {
    std::vector<FrameBreakdownTable> tables = BuildFrameBreakdown(store, doc.leaderboard, tag);
    if (tables.empty()) {
      const std::string suggestion = DidYouMean(tag, FrameLevelTagNames(diagnostics, doc.leaderboard));
      doc.frame_condition_notes.push_back("No scored frame carries the tag " + tag +
                                          (suggestion.empty() ? "" : " (" + suggestion + ")") + ".");
    }
    for (FrameBreakdownTable& t : tables) doc.frame_conditions.push_back(std::move(t));
  }
  doc.attribution = BuildAttribution(diagnostics, doc.leaderboard);
  doc.worst_spans = CollectWorstSpans(diagnostics, doc.leaderboard);
}

}  // namespace

ReportDocument BuildReport(ResultsStore& store, const ReportOptions& options, bool with_plots) {
  ReportDocument doc;
  doc.options = options;
  doc.generated_at = UtcTimestamp();
  doc.leaderboard = BuildLeaderboard(store, options.leaderboard);
  std::vector<std::vector<std::string>> groups = options.breakdowns;
  if (groups.empty() && !options.by_tags.empty()) groups.push_back(options.by_tags);
  for (const std::vector<std::string>& group : groups) {
    for (ConditionTable& table : BuildConditionBreakdown(doc.leaderboard, group, options.metric)) {
      doc.conditions.push_back(std::move(table));
    }
  }
  AddFrameLevelSections(store, doc);
  if (with_plots) AddPlots(store, doc);
  return doc;
}

std::string Render(const ReportDocument& document, Format format) {
  switch (format) {
    case Format::kMarkdown: return RenderMarkdown(document);
    case Format::kLatex: return RenderLatex(document);
    case Format::kHtml: return RenderHtml(document);
    case Format::kCsv: return RenderCsv(document);
    case Format::kJson: return RenderJson(document);
  }
  return RenderMarkdown(document);
}

}  // namespace vo::reports
