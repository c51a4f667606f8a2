#include <algorithm>
#include <functional>
#include <limits>
#include <map>

#include "reports/escaping.h"
#include "reports/figures.h"
#include "reports/report.h"
#include "vo_bench/version.h"

namespace vo::reports {
namespace {

std::string H(const std::string& s) { return EscapeHtml(s); }

const char* kStyle = R"css(
:root{--fg:#1d2330;--muted:#5b6474;--line:#d9dee7;--head:#f3f5f9;--accent:#2457a6;--priv:#8a8f99}
*{box-sizing:border-box}
body{margin:0;font:14px/1.45 -apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,sans-serif;color:var(--fg);background:#fff}
header{background:#1f2a44;color:#fff;padding:22px 40px}
header h1{margin:0;font-size:22px;font-weight:600}
header p{margin:4px 0 0;color:#c9d2e3;font-size:13px}
main{padding:8px 40px 40px;max-width:1500px}
h2{font-size:17px;margin:30px 0 10px;padding-bottom:4px;border-bottom:2px solid var(--line)}
h3{font-size:15px;margin:18px 0 8px}
nav{margin:14px 0 0;font-size:13px}
nav a{color:var(--accent);margin-right:16px;text-decoration:none}
.wrap{overflow-x:auto}
table{border-collapse:collapse;font-variant-numeric:tabular-nums;margin:6px 0}
th,td{padding:4px 8px;border-bottom:1px solid var(--line);white-space:nowrap}
thead th{background:var(--head);font-weight:600;text-align:center}
thead tr:first-child th{border-bottom:1px solid #b9c1cf}
th.method,td.method{text-align:left}
td.num{text-align:right}
th.sortable{cursor:pointer;user-select:none}
th.sortable:hover{background:#e6eaf2}
th.sorted-asc::after{content:" \25B2";font-size:9px}
th.sorted-desc::after{content:" \25BC";font-size:9px}
td.group-start,th.group-start{border-left:1px solid var(--line)}
tbody.privileged td{color:var(--priv);font-style:italic}
tbody.privileged tr:first-child td{border-top:2px solid #b9c1cf}
td.best{font-weight:700}
td.na{color:#a0a6b0}
.n{color:var(--muted);font-weight:400;font-size:12px}
.few{color:#b35c00}
.prov details{border:0;padding:0;margin:2px 0 0}
.prov summary{font-weight:400;color:var(--accent)}
.prov .flag{color:#8a4b00}
.notes{font-size:12.5px;color:var(--muted);margin:6px 0 2px;padding-left:18px}
.prov{font-size:12px;color:var(--muted);background:#f8f9fb;border:1px solid var(--line);border-radius:4px;padding:6px 10px;margin:8px 0 4px}
.prov div{margin:1px 0}
.figs{display:flex;flex-wrap:wrap;gap:14px}
figure{margin:0;border:1px solid var(--line);border-radius:4px;padding:4px;background:#fff}
img.plot{display:block}
details{margin:6px 0;border:1px solid var(--line);border-radius:4px;padding:4px 10px}
summary{cursor:pointer;font-weight:600}
.status-failed,.status-timeout{color:#b00020;font-weight:600}
.reason{white-space:pre-wrap;max-width:700px}
tr.priv td{color:var(--priv);font-style:italic}
figure.timeline{margin:8px 0}
.spans{display:flex;gap:12px;flex-wrap:wrap;padding:4px 6px 2px;font-size:12px}
.span{max-width:260px}
.span img{display:block;width:160px;border:1px solid var(--line)}
.span .no{font-weight:700}
)css";

const char* kScript = R"js(
(function(){
  function value(td){var v=td.getAttribute('data-v');if(v===null)return td.textContent.trim();if(v==='')return null;return parseFloat(v);}
  document.querySelectorAll('table.sortable').forEach(function(table){
    table.querySelectorAll('th.sortable').forEach(function(th){
      th.addEventListener('click',function(){
        var col=parseInt(th.getAttribute('data-col'),10);
        var asc=!th.classList.contains('sorted-asc');
        table.querySelectorAll('th.sortable').forEach(function(o){o.classList.remove('sorted-asc','sorted-desc');});
        th.classList.add(asc?'sorted-asc':'sorted-desc');
        table.querySelectorAll('tbody').forEach(function(tb){
          var rows=Array.prototype.slice.call(tb.rows);
          rows.sort(function(a,b){
            var x=value(a.cells[col]),y=value(b.cells[col]);
            if(x===null&&y===null)return 0;if(x===null)return 1;if(y===null)return -1;
            var c=(typeof x==='number'&&typeof y==='number')?x-y:String(x).localeCompare(String(y),undefined,{numeric:true});
            return asc?c:-c;
          });
          rows.forEach(function(r){tb.appendChild(r);});
        });
      });
    });
  });
})();
)js";

std::string NumCell(const std::optional<double>& v, bool best, bool group_start, const std::string& suffix = "",
                    const Statistics* spread = nullptr) {
  std::string cls = "num";
  if (group_start) cls += " group-start";
  if (!v) cls += " na";
  if (best) cls += " best";
  std::string pm;
  if (v && spread != nullptr) {
    pm = " <span class=\"n\" title=\"standard deviation over " + std::to_string(spread->count) + " trials\">&plusmn; " +
         FormatFixed(spread->std, kTableDecimals) + "</span>";
  }
  return "<td class=\"" + cls + "\" data-v=\"" + (v ? FormatFull(*v) : "") + "\">" + FormatOptional(v, kTableDecimals) + pm +
         suffix + "</td>";
}

// A cairo SVG as an <img>: each figure keeps its own document (glyph ids).
// Cairo draws text as outlines, so `alt` carries what the figure says.
std::string FigureImg(const std::string& svg, const std::string& alt) {
  return "<img class=\"plot\" alt=\"" + H(alt) + "\" src=\"data:image/svg+xml;base64," + EncodeBase64(svg) + "\">";
}
std::string FigureHtml(const std::string& svg, const std::string& alt) { return "<figure>" + FigureImg(svg, alt) + "</figure>"; }

// The rows of a methods x columns table: methods that used no ground truth,
// then the privileged ones in their own greyed group; `cells(r)` gives the
// cells of row r after the method's.
std::string MethodBodies(const std::vector<std::string>& methods, const std::vector<bool>& privileged,
                         const std::function<std::string(std::size_t)>& cells) {
  std::string out;
  for (const bool group : {false, true}) {
    std::string body;
    for (std::size_t r = 0; r < methods.size(); ++r) {
      if (privileged[r] != group) continue;
      body += "<tr><td class=\"method\">" + H(methods[r]) + (group ? " &dagger;" : "") + "</td>" + cells(r) + "</tr>\n";
    }
    if (!body.empty()) out += std::string(group ? "<tbody class=\"privileged\">" : "<tbody>") + body + "</tbody>\n";
  }
  return out;
}

void Provenance(std::string& out, const ReportDocument& doc, const std::vector<std::int64_t>& runs) {
  const std::vector<std::string> lines = ProvenanceLines(doc, runs);
  out += "<div class=\"prov\"><b>Provenance</b> " + H(lines.front());
  std::size_t attention = 0;  // runs in progress or with failures are shown open
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].find("in progress") != std::string::npos || lines[i].find(", 0 failed") == std::string::npos) ++attention;
  }
  out += std::string("<details") + (attention > 0 ? " open" : "") + "><summary>" + std::to_string(lines.size() - 1) +
         " run(s)" + (attention > 0 ? ", " + std::to_string(attention) + " in progress or with failures" : "") +
         "</summary>";
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const bool flag = lines[i].find("in progress") != std::string::npos || lines[i].find(", 0 failed") == std::string::npos;
    out += std::string("<div") + (flag ? " class=\"flag\"" : "") + ">" + H(lines[i]) + "</div>";
  }
  out += "</details></div>\n";
}

// The unit on a small second line (metrics/scores.h), keeping 16 columns narrow.
std::string MetricHeader(const std::string& m) {
  const std::string name = m == "t_err" ? "t<sub>err</sub>" : m == "r_err" ? "r<sub>err</sub>" : m == "ate" ? "ATE" : "s<sub>err</sub>";
  const MetricDefinition* d = FindMetric(m);
  const std::string unit = d != nullptr ? std::string(d->unit) : "";
  if (unit.empty()) return name;
  return name + "<br><span class=\"n\">[" + (unit == "deg/100m" ? std::string("&deg;/100 m") : H(unit)) + "]</span>";
}

void LeaderboardSection(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  out += "<h2 id=\"leaderboard\">Leaderboard</h2>\n<div class=\"wrap\"><table class=\"sortable leaderboard\"><thead><tr>"
         "<th class=\"method\" rowspan=\"2\">Method</th>";
  for (const std::string& d : lb.datasets) {
    std::size_t n = 0;
    for (const LeaderboardRow& r : lb.rows) n = r.dataset == d ? std::max(n, r.sequences) : n;
    out += "<th colspan=\"4\" class=\"group-start\">" + H(DatasetTitle(d)) + " <span class=\"n\">(" +
           std::to_string(n) + " seq.)</span></th>";
  }
  out += "</tr><tr>";
  int col = 1;
  for (std::size_t i = 0; i < lb.datasets.size(); ++i) {
    for (const std::string& m : MetricNames()) {
      out += "<th class=\"sortable" + std::string(m == "t_err" ? " group-start" : "") + "\" data-col=\"" +
             std::to_string(col++) + "\">" + MetricHeader(m) + "</th>";
    }
  }
  out += "</tr></thead>\n";
  for (bool privileged : {false, true}) {
    const std::vector<std::string> methods = OrderedMethods(lb, privileged);
    if (methods.empty()) continue;
    out += privileged ? "<tbody class=\"privileged\">" : "<tbody>";
    for (const std::string& method : methods) {
      out += "<tr><td class=\"method\">" + H(method) + (privileged ? " &dagger;" : "") + "</td>";
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        for (const std::string& m : MetricNames()) {
          if (row == nullptr) {
            out += "<td class=\"num na" + std::string(m == "t_err" ? " group-start" : "") + "\" data-v=\"\">&ndash;</td>";
            continue;
          }
          const std::optional<double> v = MetricOf(*row, m);
          out += NumCell(v, lb.IsBest(*row, m), m == "t_err", "", TrialSpreadOf(*row, m));
        }
      }
      out += "</tr>\n";
    }
    out += "</tbody>\n";
  }
  out += "</table></div>\n<ul class=\"notes\"><li>t<sub>err</sub> in %, r<sub>err</sub> in &deg;/100 m, ATE in m, "
         "s<sub>err</sub> unitless. Lower is better. <b>Bold</b>: best among methods that used no ground "
         "truth. n/a: undefined (no segment of 100 m or more, no stored segments&hellip;); &ndash;: no run. Click a "
         "column to sort." +
         std::string(AnyRepeatedTrials(lb) ? " a &plusmn; b: mean &plusmn; standard deviation over repeated trials "
                                             "(<a href=\"#trials\">Repeated trials</a>)." : "") + "</li>";
  for (const std::string& n : LeaderboardFootnotes(lb)) out += "<li>" + H(n) + "</li>";
  out += "</ul>\n";
  Provenance(out, doc, AllRunIds(lb));
}

void PoseErrors(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  if (!AnyPoseErrors(lb)) return;
  out += "<h2 id=\"pose-errors\">Pose errors (APE, RPE)</h2>\n<div class=\"wrap\"><table class=\"sortable\"><thead><tr>"
         "<th class=\"method sortable\" data-col=\"0\">Method</th><th class=\"sortable\" data-col=\"1\">Dataset</th>";
  int col = 2;
  for (const std::string& m : PoseErrorMetricNames()) {
    out += "<th class=\"sortable\" data-col=\"" + std::to_string(col++) + "\">" + H(MetricLabel(m)) + "</th>";
  }
  out += "<th>RPE pairs</th></tr></thead>\n";
  for (bool privileged : {false, true}) {
    std::string body;
    for (const std::string& method : OrderedMethods(lb, privileged)) {
      for (const std::string& d : lb.datasets) {
        const LeaderboardRow* row = lb.Find(method, d);
        if (row == nullptr) continue;
        body += "<tr><td class=\"method\">" + H(method) + (privileged ? " &dagger;" : "") + "</td><td>" +
                H(DatasetTitle(d)) + "</td>";
        for (const std::string& m : PoseErrorMetricNames()) body += NumCell(MetricOf(*row, m), false, false, "", TrialSpreadOf(*row, m));
        body += "<td>" + H(RpePairsText(*row)) + "</td></tr>\n";
      }
    }
    if (!body.empty()) out += std::string(privileged ? "<tbody class=\"privileged\">" : "<tbody>") + body + "</tbody>\n";
  }
  out += "</table></div>\n<ul class=\"notes\"><li>" + H(PoseErrorsNote(*lb.protocol)) + "</li></ul>\n";
}

// Repeated trials: the spread of each trial's aggregate, and every trial.
void Trials(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  if (!AnyRepeatedTrials(lb)) return;
  out += "<h2 id=\"trials\">Repeated trials</h2>\n<div class=\"wrap\"><table><thead><tr><th class=\"method\">Method</th>"
         "<th>Dataset</th><th>Trials</th>";
  for (const std::string& m : MetricNames()) out += "<th>" + MetricHeader(m) + " mean &plusmn; std</th><th>min / median / max</th>";
  out += "</tr></thead><tbody>\n";
  for (const LeaderboardRow& row : lb.rows) {
    if (!row.repeated()) continue;
    out += "<tr><td class=\"method\">" + H(row.method) + "</td><td>" + H(DatasetTitle(row.dataset)) + "</td><td class=\"num\">" +
           std::to_string(row.trials.size()) + "</td>";
    for (const std::string& m : MetricNames()) {
      const Statistics* s = TrialSpreadOf(row, m);
      if (s == nullptr) {
        out += "<td class=\"num na\">n/a</td><td class=\"num na\">n/a</td>";
        continue;
      }
      out += "<td class=\"num\">" + FormatFixed(s->mean, kTableDecimals) + " &plusmn; " + FormatFixed(s->std, kTableDecimals) +
             "</td><td class=\"num\">" + FormatFixed(s->min, kTableDecimals) + " / " + FormatFixed(s->median, kTableDecimals) +
             " / " + FormatFixed(s->max, kTableDecimals) + "</td>";
    }
    out += "</tr>\n";
  }
  out += "</tbody></table></div>\n";
  for (const LeaderboardRow& row : lb.rows) {
    if (!row.repeated()) continue;
    out += "<details><summary>" + H(DatasetTitle(row.dataset)) + ": " + H(row.method) + " &mdash; every trial (" +
           H(TrialSeedsText(row)) + ")</summary>\n<div class=\"wrap\"><table class=\"sortable\"><thead><tr>"
           "<th class=\"sortable\" data-col=\"0\">Seed</th><th>Runs</th><th class=\"sortable\" data-col=\"2\">Sequences</th>";
    int col = 3;
    for (const std::string& m : SequenceMetricNames()) {
      out += "<th class=\"sortable\" data-col=\"" + std::to_string(col++) + "\">" + H(MetricLabel(m)) + "</th>";
    }
    out += "</tr></thead><tbody>\n";
    for (const TrialRuns& trial : row.trials) {
      std::string runs;
      for (std::int64_t id : trial.run_ids) runs += (runs.empty() ? "" : ", ") + std::to_string(id);
      out += "<tr><td class=\"num\" data-v=\"" + std::to_string(trial.seed) + "\">" + std::to_string(trial.seed) +
             "</td><td>" + runs + "</td><td class=\"num\" data-v=\"" + std::to_string(trial.sequences) + "\">" +
             std::to_string(trial.sequences) + "</td>";
      for (const std::string& m : SequenceMetricNames()) out += NumCell(ScoreOf(trial.scores, m), false, false);
      out += "</tr>\n";
    }
    out += "</tbody></table></div></details>\n";
  }
  out += "<ul class=\"notes\"><li>One entry per configuration: runs that differ only in their seed (<code>vo-bench run "
         "--trials K</code>). Each trial is aggregated under the protocol first; the leaderboard shows the mean over "
         "trials; std is the population deviation over trials.</li></ul>\n";
}

void Conditions(std::string& out, const ReportDocument& doc) {
  if (doc.conditions.empty()) {
    if (!doc.options.by_tags.empty()) {
      out += "<h2 id=\"conditions\">Condition breakdown</h2><p>No scored sequence carries the tag(s)";
      for (const std::string& tag : doc.options.by_tags) out += " " + H(tag);
      out += ".</p>\n";
    }
    return;
  }
  out += "<h2 id=\"conditions\">Condition breakdown</h2>\n";
  for (const ConditionTable& t : doc.conditions) {
    std::string by;
    for (const std::string& tag : t.tags) by += (by.empty() ? "" : ", ") + tag;
    out += "<h3>" + H(MetricLabel(t.metric)) + " on " + H(DatasetTitle(t.dataset)) + " by " + H(by) + "</h3>\n";
    out += "<div class=\"wrap\"><table class=\"sortable\"><thead><tr><th class=\"method\">Method</th>";
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      const bool few = t.value_sequences[c] < kFewSequences;
      out += "<th class=\"sortable\" data-col=\"" + std::to_string(c + 1) + "\">" + H(t.values[c]) + " <span" +
             (few ? " class=\"n few\" title=\"few sequences\"" : " class=\"n\"") + ">(" + std::to_string(t.value_sequences[c]) +
             ")</span></th>";
    }
    out += "</tr></thead>\n";
    out += MethodBodies(t.methods, t.privileged, [&](std::size_t r) {
      std::string cells;
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const ConditionCell& cell = t.cells[r][c];
        cells += NumCell(cell.value, t.IsBest(r, c), false,
                         std::string(" <span class=\"") + (cell.sequences < kFewSequences ? "n few" : "n") + "\">(" +
                             std::to_string(cell.sequences) + ")</span>");
      }
      return cells;
    });
    out += "</table></div>\n<ul class=\"notes\"><li>Each cell: value (scored sequences with that tag value); headers "
           "give the most sequences any method has there.</li>";
    for (const std::string& n : t.notes) out += "<li>" + H(n) + "</li>";
    out += "</ul>\n";
    Provenance(out, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

// --by-frames: the span ATE table, then per value the segment t_err by the
// share of their frames carrying it.
void FrameConditions(std::string& out, const ReportDocument& doc) {
  if (doc.frame_conditions.empty() && doc.frame_condition_notes.empty()) return;
  out += "<h2 id=\"frame-conditions\">Frame-level breakdown</h2>\n";
  for (const std::string& n : doc.frame_condition_notes) out += "<p>" + H(n) + "</p>\n";
  for (const FrameBreakdownTable& t : doc.frame_conditions) {
    out += "<h3>ATE [m] within spans of frames on " + H(DatasetTitle(t.dataset)) + " by " + H(t.tag) + "</h3>\n";
    out += "<div class=\"wrap\"><table class=\"sortable\"><thead><tr><th class=\"method\">Method</th>";
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      out += "<th class=\"sortable\" data-col=\"" + std::to_string(c + 1) + "\">" + H(t.values[c]) +
             " <span class=\"n\">(" + std::to_string(t.value_frames[c]) + " frames)</span></th>";
    }
    out += "</tr></thead>\n";
    out += MethodBodies(t.methods, t.privileged, [&](std::size_t r) {
      std::string cells;
      for (std::size_t c = 0; c < t.values.size(); ++c) {
        const FrameSpanCell& cell = t.spans[r][c];
        cells += NumCell(cell.ate, t.IsBestSpan(r, c), false,
                         " <span class=\"n\">(" + std::to_string(cell.spans) + "/" + std::to_string(cell.frames) + ")</span>");
      }
      return cells;
    });
    out += "</table></div>\n<ul class=\"notes\"><li>" + H(FrameSpansNote()) + "</li></ul>\n<div class=\"figs\">";
    bool any_segments = false;
    for (std::size_t c = 0; c < t.values.size(); ++c) {
      if (t.values[c] == kUntaggedFrames || !t.HasSegments(c)) continue;
      any_segments = true;
      out += "<figure><table><thead><tr><th class=\"method\">t<sub>err</sub> [%] by share of frames with " + H(t.tag) +
             "=" + H(t.values[c]) + "</th>";
      for (std::size_t b = 0; b < kShareBins; ++b) out += "<th>" + H(ShareBinLabel(b)) + "</th>";
      out += "</tr></thead><tbody>";
      for (std::size_t r = 0; r < t.methods.size(); ++r) {
        out += std::string("<tr") + (t.privileged[r] ? " class=\"priv\"" : "") + "><td class=\"method\">" +
               H(t.methods[r]) + (t.privileged[r] ? " &dagger;" : "") + "</td>";
        for (const ShareBinCell& cell : t.bins[r][c]) {
          out += NumCell(cell.t_err, false, false,
                         " <span class=\"n\">(" + std::to_string(cell.segments) + "/" + std::to_string(cell.frames) + ")</span>");
        }
        out += "</tr>";
      }
      out += "</tbody></table></figure>";
    }
    out += "</div>\n<ul class=\"notes\"><li>";
    out += any_segments ? "Segments (100&ndash;800 m) binned by the share of their frames carrying the value; "
                          "t<sub>err</sub> aggregated under the protocol (segments/frames they cover)."
                        : "No segment of 100 m or more: no t<sub>err</sub> by the share of tagged frames.";
    out += "</li>";
    for (const std::string& n : t.notes) out += "<li>" + H(n) + "</li>";
    out += "</ul>\n";
    Provenance(out, doc, RunIdsOf(doc.leaderboard, t.dataset));
  }
}

// Stacked bars of the shares of ATE and t_err per method, and the numbers.
void Attribution(std::string& out, const ReportDocument& doc) {
  if (doc.attribution.empty()) return;
  out += "<h2 id=\"attribution\">Drift attribution</h2>\n";
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < kDriftParts; ++k) parts.push_back(ToString(static_cast<DriftPart>(k)));
  for (const AttributionTable& t : doc.attribution) {
    out += "<h3>" + H(DatasetTitle(t.dataset)) + "</h3>\n<div class=\"figs\">";
    for (const bool ate : {true, false}) {
      StackedBarChart chart;
      chart.title = std::string("Share of ") + (ate ? "ATE" : "t_err") + " on " + DatasetTitle(t.dataset);
      chart.part_names = parts;
      std::string alt = chart.title;
      for (const AttributionRow& r : t.rows) {
        const DriftAttribution& a = ate ? r.dataset.ate : r.dataset.t_err;
        chart.bars.push_back({r.method + (r.privileged ? " \u2020" : ""), {a.shares.begin(), a.shares.end()}});
        alt += "; " + chart.bars.back().label + ":";
        for (std::size_t k = 0; k < kDriftParts; ++k) alt += " " + parts[k] + " " + FormatShare(a.shares[k]);
      }
      out += FigureHtml(RenderFigure(chart, FigureFormat::kSvg, NaturalSize(chart)), alt);
    }
    out += "</div>\n<div class=\"wrap\"><table><thead><tr><th class=\"method\">Method</th><th>ATE [m]</th>";
    for (const std::string& p : parts) out += "<th>" + H(p) + "</th>";
    out += "<th class=\"group-start\">t<sub>err</sub> [%]</th>";
    for (const std::string& p : parts) out += "<th>" + H(p) + "</th>";
    out += "</tr></thead><tbody>\n";
    for (const AttributionRow& r : t.rows) {
      out += "<tr><td class=\"method\">" + H(r.method) + (r.privileged ? " &dagger;" : "") + "</td>";
      for (const DriftAttribution* a : {&r.dataset.ate, &r.dataset.t_err}) {
        out += NumCell(a->total(), false, a == &r.dataset.t_err);
        for (std::size_t k = 0; k < kDriftParts; ++k) {
          out += "<td class=\"num\" data-v=\"" + (a->shares[k] ? FormatFull(*a->shares[k]) : "") + "\">" +
                 H(FormatShare(a->shares[k])) + "</td>";
        }
      }
      out += "</tr>\n";
    }
    out += "</tbody></table></div>\n<ul class=\"notes\"><li>The estimate is recomposed with the ground truth's rotation "
           "increments, step lengths (scale) or step directions (heading), in every combination, and each "
           "recomposition scored under the protocol; a part's share is the error its correction removes, averaged "
           "over the orders of correction (Shapley), so the three add up to 100&nbsp;%. A negative share: correcting "
           "that part makes the error larger (its errors had cancelled others).</li>";
    for (const std::string& n : t.notes) out += "<li>" + H(n) + "</li>";
    out += "</ul>\n";
  }
}

// One timeline per plotted sequence and method: tag bands, error growth,
// the worst spans shaded, their thumbnails below.
void Timelines(std::string& out, const ReportDocument& doc) {
  if (doc.timelines.empty()) return;
  out += "<h2 id=\"failures-where\">Where the error grows</h2>\n";
  std::string dataset;
  for (const SequenceTimeline& t : doc.timelines) {
    if (t.dataset != dataset) {
      dataset = t.dataset;
      out += "<h3>" + H(DatasetTitle(dataset)) + "</h3>\n";
    }
    TimelineChart chart;
    std::string alt;
    for (const auto& [key, runs] : t.frame_tags.keys) {
      TimelineBand band{key, {}};
      for (const FrameTagRun& r : runs) band.runs.push_back({static_cast<double>(r.first), static_cast<double>(r.last), r.value});
      chart.bands.push_back(std::move(band));
      alt += (alt.empty() ? "; tag bands: " : ", ") + key;
    }
    for (std::size_t r = 0; r < t.row_frames.size(); ++r) {
      chart.curve.emplace_back(static_cast<double>(t.row_frames[r]),
                               t.growth.rate[r] ? 100.0 * *t.growth.rate[r] : std::numeric_limits<double>::quiet_NaN());
    }
    for (std::size_t k = 0; k < t.worst_spans.size(); ++k) {
      chart.marks.push_back({static_cast<double>(t.worst_spans[k].first_frame),
                             static_cast<double>(t.worst_spans[k].last_frame), std::to_string(k + 1)});
    }
    chart.title = t.sequence + ": " + t.method;
    chart.y_label = "error growth [%]";
    // 0.1 %: a tenth of a good method's t_err on KITTI, far above rounding
    // (~1e-12 %), so an exact estimate draws flat and a good one stays readable.
    chart.min_y_range = 0.1;
    if (t.growth.median) chart.median = 100.0 * *t.growth.median;
    alt = chart.title + ": error growth per frame" + (chart.median ? ", median " + FormatGrowth(*t.growth.median) : "") +
          alt + "; " + std::to_string(chart.marks.size()) + " worst span(s) shaded";
    out += "<figure class=\"timeline\">" + FigureImg(RenderFigure(chart, FigureFormat::kSvg, NaturalSize(chart)), alt);
    out += "<div class=\"spans\">";
    for (std::size_t k = 0; k < t.worst_spans.size(); ++k) {
      const WorstSpan& w = t.worst_spans[k];
      out += "<div class=\"span\">";
      for (const SpanThumbnail& th : t.thumbnails) {
        if (th.span == k) {
          out += "<img alt=\"frame " + std::to_string(th.frame) + "\" src=\"data:image/jpeg;base64," +
                 EncodeBase64(th.jpeg) + "\">";
        }
      }
      out += "<div><span class=\"no\">" + std::to_string(k + 1) + "</span>: frames " + std::to_string(w.first_frame) + "&ndash;" +
             std::to_string(w.last_frame) + ", growth " + H(FormatGrowth(w.rate)) + " at frame " +
             std::to_string(w.peak_frame) + "</div><div class=\"n\">" + H(k < t.span_tags.size() ? t.span_tags[k] : "") +
             "</div></div>";
    }
    if (t.worst_spans.empty()) out += "<div class=\"n\">No span where the error grows faster than its median.</div>";
    out += "</div></figure>\n";
  }
  out += "<ul class=\"notes\"><li>Error growth: the translation error of a 10 m window around each frame per metre of "
         "its path (a local t<sub>err</sub>), after the run's alignment; dashed: its median. Shaded: the worst spans "
         "(the windows of the highest growth that do not overlap), with the run's thumbnail of each span's peak "
         "frame.</li></ul>\n";
}

void Plots(std::string& out, const ReportDocument& doc) {
  if (!doc.distributions.empty()) {
    out += "<h2 id=\"distributions\">Per-sequence distributions</h2>\n<div class=\"figs\">";
    for (const DistributionFigure& f : doc.distributions) {
      out += FigureHtml(f.svg, f.title);
    }
    out += "</div>\n<p class=\"notes\">Each dot is one scored sequence; the box spans the quartiles, the line is "
           "the median. \u2020: used ground truth in its alignment.</p>\n";
  }
  if (!doc.per_length.empty()) {
    out += "<h2 id=\"per-length\">Errors per segment length</h2>\n<div class=\"figs\">";
    for (const PerLengthFigure& f : doc.per_length) {
      out += FigureHtml(f.t_svg, DatasetTitle(f.dataset) + ": t_err per segment length") +
             FigureHtml(f.r_svg, DatasetTitle(f.dataset) + ": r_err per segment length") +
             FigureHtml(f.box_svg, DatasetTitle(f.dataset) + ": t_err of every segment, per length");
    }
    out += "</div>\n<p class=\"notes\">Curves: the mean error of each length over the dataset's segments (pooled); "
           "boxes (as rpg_trajectory_evaluation draws them): quartiles, median, whiskers at 1.5 IQR.</p>\n";
  }
  out += "<h2 id=\"trajectories\">Trajectories</h2>\n";
  if (doc.trajectories.empty() && doc.plot_notes.empty()) out += "<p class=\"notes\">No stored trajectories to plot.</p>\n";
  std::string dataset;
  for (const TrajectoryFigure& f : doc.trajectories) {
    if (f.dataset != dataset) {
      if (!dataset.empty()) out += "</div>\n";
      dataset = f.dataset;
      out += "<h3>" + H(DatasetTitle(dataset)) + "</h3><div class=\"figs\">";
    }
    out += FigureHtml(f.svg, f.title);
  }
  if (!dataset.empty()) out += "</div>\n";
  if (!doc.plot_notes.empty()) {
    out += "<ul class=\"notes\">";
    for (const std::string& n : doc.plot_notes) out += "<li>" + H(n) + "</li>";
    out += "</ul>\n";
  }
}

void Failures(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  std::string rows;
  std::vector<std::int64_t> runs;
  for (const LeaderboardRow& row : lb.rows) {
    for (const SequenceRow& s : row.per_sequence) {
      if (s.record.status == SequenceStatus::kOk) continue;
      rows += "<tr><td class=\"method\">" + H(row.method) + "</td><td>" + H(DatasetTitle(row.dataset)) + "</td><td>" +
              H(s.record.sequence_id) + "</td><td class=\"status-" + ToString(s.record.status) + "\">" +
              ToString(s.record.status) + "</td><td class=\"reason\">" + H(s.record.reason) + "</td></tr>\n";
      if (runs.empty() || runs.back() != s.run_id) runs.push_back(s.run_id);
    }
  }
  out += "<h2 id=\"failures\">Failures</h2>\n";
  if (rows.empty()) {
    out += "<p>No sequence failed.</p>\n";
    return;
  }
  out += "<div class=\"wrap\"><table class=\"sortable failures\"><thead><tr><th class=\"method sortable\" data-col=\"0\">"
         "Method</th><th class=\"sortable\" data-col=\"1\">Dataset</th><th class=\"sortable\" data-col=\"2\">Sequence"
         "</th><th>Status</th><th>Reason</th></tr></thead><tbody>\n" +
         rows + "</tbody></table></div>\n";
}

void Sequences(std::string& out, const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  out += "<h2 id=\"sequences\">Per-sequence results</h2>\n";
  for (const std::string& d : lb.datasets) {
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, d);
      if (row == nullptr) continue;
      out += "<details><summary>" + H(DatasetTitle(d)) + ": " + H(method) + " &mdash; " + std::to_string(row->sequences) +
             " scored, " + std::to_string(row->failed) + " failed</summary>\n";
      out += "<div class=\"wrap\"><table class=\"sortable\"><thead><tr><th class=\"method sortable\" data-col=\"0\">"
             "Sequence</th><th class=\"sortable\" data-col=\"1\">Status</th>";
      int col = 2;
      for (const std::string& m : SequenceMetricNames()) {
        out += "<th class=\"sortable\" data-col=\"" + std::to_string(col++) + "\">" + H(MetricLabel(m)) + "</th>";
      }
      out += "<th class=\"sortable\" data-col=\"" + std::to_string(col) +
             "\">Segments</th><th>Tags</th><th>Reason</th></tr></thead><tbody>\n";
      for (const SequenceRow& s : row->per_sequence) {
        const SequenceRecord& r = s.record;
        std::string tags;
        if (r.tags.is_object()) {
          for (const auto& [k, v] : r.tags.items()) {
            tags += (tags.empty() ? "" : ", ") + k + "=" + (v.is_string() ? v.get<std::string>() : v.dump());
          }
        }
        out += "<tr><td class=\"method\">" + H(r.sequence_id) + "</td><td class=\"status-" + ToString(r.status) + "\">" +
               ToString(r.status) + "</td>";
        for (const std::string& m : SequenceMetricNames()) {
          out += NumCell(MetricOf(r, m), false, false, "", TrialSpreadOf(*row, r.sequence_id, m));
        }
        out += "<td class=\"num\" data-v=\"" +
               (s.segment_count_known ? std::to_string(r.segments) : std::string("-1")) + "\">" + SegmentsCell(s) +
               "</td><td>" + H(tags) +
               "</td><td class=\"reason\">" + H(r.reason) + "</td></tr>\n";
      }
      out += "</tbody></table></div>\n";
      Provenance(out, doc, row->run_ids);
      out += "</details>\n";
    }
  }
}

}  // namespace

// One self-contained file: inline CSS, inline script, figures as data: URIs;
// no external reference of any kind.
std::string RenderHtml(const ReportDocument& doc) {
  const auto& lb = doc.leaderboard;
  std::string out = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>vo-bench report</title>"
                    "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><style>";
  out += kStyle;
  out += "</style></head><body>\n<header><h1>vo-bench report</h1><p>Protocol " + H(lb.protocol->Id()) + " &middot; " +
         std::to_string(lb.methods.size()) + " methods &middot; " + std::to_string(lb.datasets.size()) +
         " datasets &middot; vo-bench " + H(kToolVersion) + " &middot; generated " + H(doc.generated_at) + "</p></header>\n";
  out += "<main><nav><a href=\"#leaderboard\">Leaderboard</a>";
  if (AnyPoseErrors(lb)) out += "<a href=\"#pose-errors\">Pose errors</a>";
  if (AnyRepeatedTrials(lb)) out += "<a href=\"#trials\">Repeated trials</a>";
  if (!doc.conditions.empty()) out += "<a href=\"#conditions\">Conditions</a>";
  if (!doc.frame_conditions.empty()) out += "<a href=\"#frame-conditions\">Frame conditions</a>";
  if (!doc.attribution.empty()) out += "<a href=\"#attribution\">Drift attribution</a>";
  if (!doc.distributions.empty()) out += "<a href=\"#distributions\">Distributions</a>";
  if (!doc.per_length.empty()) out += "<a href=\"#per-length\">Per-length errors</a>";
  out += "<a href=\"#trajectories\">Trajectories</a>";
  if (!doc.timelines.empty()) out += "<a href=\"#failures-where\">Where the error grows</a>";
  out += "<a href=\"#failures\">Failures</a><a href=\"#sequences\">Per "
         "sequence</a></nav>\n";
  out += "<p class=\"notes\" style=\"padding:0\">" + H(lb.protocol->description) + "</p>\n";
  LeaderboardSection(out, doc);
  PoseErrors(out, doc);
  Trials(out, doc);
  Conditions(out, doc);
  FrameConditions(out, doc);
  Attribution(out, doc);
  Plots(out, doc);
  Timelines(out, doc);
  Failures(out, doc);
  Sequences(out, doc);
  out += "</main>\n<script>";
  out += kScript;
  out += "</script>\n</body></html>\n";
  return out;
}

}  // namespace vo::reports
