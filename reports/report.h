#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "benchmark/results_store.h"
#include "reports/attribution_report.h"
#include "reports/condition_breakdown.h"
#include "reports/failure_localisation.h"
#include "reports/frame_breakdown.h"
#include "reports/leaderboard.h"
#include "util/number_format.h"

namespace vo::reports {

enum class Format { kMarkdown, kLatex, kHtml, kCsv, kJson };
std::optional<Format> ParseFormat(const std::string& name);  // md, tex, html, csv, json

struct ReportOptions {
  LeaderboardOptions leaderboard;
  std::vector<std::string> by_tags;  // every tag of every breakdown (for "no sequence carries" notes)
  // One condition breakdown per group (one `--by TAG[,TAG]` each; the tags of
  // a group are combined into one column per value combination).
  std::vector<std::vector<std::string>> breakdowns;
  // One frame-level breakdown per tag (`--by-frames TAG`, frame_breakdown.h).
  std::vector<std::string> by_frames;
  std::string metric = "ate";        // for the condition breakdown
  bool sequences = false;            // per-sequence drill-down (always in HTML)
  // HTML plots: sequences per dataset with a trajectory plot, chosen to
  // cover every condition (the --by tags, else the derived condition).
  std::size_t max_plotted_sequences = 12;
};

// Figures are drawn with cairo (reports/figures.h) and kept as SVG files;
// the HTML embeds each as an <img> data: URI, so that the glyph ids cairo
// writes in every file cannot collide between figures of one page.
struct TrajectoryFigure {
  std::string dataset, sequence;
  std::string svg;
  std::string title;  // also the image's alt text (cairo draws text as glyph outlines)
};

struct PerLengthFigure {
  std::string dataset;
  std::string t_svg, r_svg;
  std::string box_svg;  // rpg-style boxes of t_err per segment length and method
};

// Per-sequence values of the report's metric, per method, on one dataset.
struct DistributionFigure {
  std::string dataset, metric;
  std::string svg;
  std::string title;  // the figure's title with each method's count ("A n=6"), its alt text
};

// Everything a writer renders; built once from the store.
struct ReportDocument {
  ReportOptions options;
  Leaderboard leaderboard;
  std::vector<ConditionTable> conditions;
  std::vector<FrameBreakdownTable> frame_conditions;  // --by-frames
  std::vector<std::string> frame_condition_notes;      // tags no scored frame carries
  std::vector<AttributionTable> attribution;           // when the runs stored attributions
  std::vector<SequenceWorstSpans> worst_spans;         // every scored sequence's, as stored
  std::vector<SequenceTimeline> timelines;             // HTML only: the plotted sequences
  std::vector<TrajectoryFigure> trajectories;  // HTML only
  std::vector<PerLengthFigure> per_length;      // HTML only
  std::vector<DistributionFigure> distributions;  // HTML only
  std::vector<std::string> plot_notes;          // what was capped or missing
  std::string generated_at;                     // ISO 8601 UTC
};

// Reads the store. Plots (trajectories, per-length curves) are loaded only
// when `with_plots` (the HTML writer's need).
ReportDocument BuildReport(ResultsStore& store, const ReportOptions& options, bool with_plots);

std::string Render(const ReportDocument& document, Format format);
std::string RenderMarkdown(const ReportDocument& document);
std::string RenderLatex(const ReportDocument& document);
std::string RenderHtml(const ReportDocument& document);
std::string RenderCsv(const ReportDocument& document);
std::string RenderJson(const ReportDocument& document);
// The document RenderJson prints (tool, protocol, leaderboard rows, conditions,
// sequences when asked for, footnotes, provenance, runs), for the Python module.
nlohmann::json ReportJson(const ReportDocument& document);

// Shared by the writers (plain text; each writer escapes).
// A metric cell: the value at kTableDecimals ("n/a" when undefined) and,
// for repeated trials, `plus_minus` and the standard deviation over them.
std::string CellText(const std::optional<double>& value, const Statistics* spread, const std::string& plus_minus);
// The pairs a row's RPE was computed on ("delta 1 (frames), consecutive pairs
// from GT"), or why there is none.
std::string RpePairsText(const LeaderboardRow& row);
// What the pose-error tables show, under each of them.
std::string PoseErrorsNote(const Protocol& protocol);
// "seeds 1, 2, 3" of a row's trials.
std::string TrialSeedsText(const LeaderboardRow& row);
// Whether any row holds stored pose errors / repeated trials (the sections
// are left out otherwise).
bool AnyPoseErrors(const Leaderboard& leaderboard);
bool AnyRepeatedTrials(const Leaderboard& leaderboard);
// A share (1 = 100 %) as "82%", "n/a" when undefined.
std::string FormatShare(const std::optional<double>& share);
// An error growth rate (m/m) as a percentage of the path, "3.4%".
std::string FormatGrowth(double rate);
// What a frame-level ATE cell and its header count, under every such table.
std::string FrameSpansNote();
// The segments cell of a per-sequence row: the count, or "n/a" where the
// results came without one (an imported file).
std::string SegmentsCell(const SequenceRow& row);
// Footnotes under the leaderboard: privileged alignments and the rows' notes.
std::vector<std::string> LeaderboardFootnotes(const Leaderboard& leaderboard);
// Provenance lines: tool, protocol, then one per run used (with its state).
std::vector<std::string> ProvenanceLines(const ReportDocument& document, const std::vector<std::int64_t>& run_ids);
std::vector<std::int64_t> AllRunIds(const Leaderboard& leaderboard);
std::vector<std::int64_t> RunIdsOf(const Leaderboard& leaderboard, const std::string& dataset);
// Rows in display order: non-privileged methods, then privileged ones.
std::vector<std::string> OrderedMethods(const Leaderboard& leaderboard, bool privileged);
bool MethodPrivileged(const Leaderboard& leaderboard, const std::string& method);

}  // namespace vo::reports
