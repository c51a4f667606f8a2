#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/scoring_options.h"
#include "metrics/evaluation_run.h"
#include "metrics/protocol.h"
#include "metrics/rpe.h"
#include "reports/figures.h"
#include "util/did_you_mean.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/terminal_text.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

enum class PlotKind { kTrajectory, kApe, kRpe, kBox, kPerLength };

std::optional<PlotKind> ParsePlotKind(const std::string& typed) {
  const std::string name = CanonicalName(typed);
  if (name == "trajectory") return PlotKind::kTrajectory;
  if (name == "ape") return PlotKind::kApe;
  if (name == "rpe") return PlotKind::kRpe;
  if (name == "box") return PlotKind::kBox;
  if (name == "per-length") return PlotKind::kPerLength;
  return std::nullopt;
}

struct PlotOptions {
  std::string kind;
  std::vector<std::string> paths;
  std::string out;
  std::vector<std::string> labels;
  std::string plane = "xz";
  std::string x_axis = "distance";
  bool rotation = false;
  std::string color_by = "auto";
  double width = 480, height = 360;
  std::string title;
};

// One estimate, scored by the eval path and kept for drawing.
struct Scored {
  std::string label;
  SequenceEvaluation evaluation;
  ErrorSeries series;  // GT and the estimate as the metrics saw them, and their errors
};

// The two coordinates of a plane ("xz": x right, z up the page).
std::pair<int, int> PlaneAxes(const std::string& plane) {
  static const std::map<std::string, std::pair<int, int>> planes = {
      {"xy", {0, 1}}, {"xz", {0, 2}}, {"yz", {1, 2}}, {"yx", {1, 0}}, {"zx", {2, 0}}, {"zy", {2, 1}}};
  const auto it = planes.find(plane);
  if (it == planes.end()) throw OptionError("--plane", plane, "expected xy, xz or yz (or yx, zx, zy to swap the axes)");
  return it->second;
}

std::vector<std::pair<double, double>> InPlane(const Trajectory& t, std::pair<int, int> axes) {
  std::vector<std::pair<double, double>> points;
  points.reserve(t.size());
  for (const Rigid3d& p : t.poses) points.emplace_back(p.translation[axes.first], p.translation[axes.second]);
  return points;
}

// The abscissa of every pose: path length along GT, seconds since the first
// stamp, or the pose index.
std::vector<double> Abscissa(const Trajectory& gt, const std::string& x_axis, const std::string& name) {
  if (x_axis == "distance") return PathDistances(gt);
  std::vector<double> x(gt.size());
  if (x_axis == "time") {
    if (!gt.has_stamps()) {
      throw OptionError("--x", x_axis, name + " has no timestamps; expected stamped files (or --x distance|index)");
    }
    for (std::size_t i = 0; i < gt.size(); ++i) x[i] = static_cast<double>(gt.t_ns[i] - gt.t_ns.front()) * 1e-9;
    return x;
  }
  for (std::size_t i = 0; i < gt.size(); ++i) x[i] = static_cast<double>(i);
  return x;
}

std::string XLabel(const std::string& x_axis) {
  if (x_axis == "distance") return "distance along GT [m]";
  if (x_axis == "time") return "time [s]";
  return "pose index";
}

reports::Figure TrajectoryFigure(const std::vector<Scored>& scored, const PlotOptions& o, const std::string& title) {
  const std::pair<int, int> axes = PlaneAxes(o.plane);
  reports::LineChart chart;
  chart.title = title;
  const char* names = "xyz";
  chart.x_label = std::string(1, names[axes.first]) + " [m]";
  chart.y_label = std::string(1, names[axes.second]) + " [m]";
  chart.equal_aspect = true;
  chart.series.push_back({"ground truth", InPlane(scored.front().series.gt, axes), true, false, {}});
  const bool by_ape = o.color_by == "ape" || (o.color_by == "auto" && scored.size() == 1);
  for (const Scored& s : scored) {
    reports::LineSeries series{s.label, InPlane(s.series.estimate, axes), false, false, {}};
    if (by_ape) series.values = s.series.ape.translation_m;
    chart.series.push_back(std::move(series));
  }
  if (by_ape) chart.value_label = "APE [m]";
  return chart;
}

reports::Figure ApeFigure(const std::vector<Scored>& scored, const PlotOptions& o, const std::string& title) {
  reports::LineChart chart;
  chart.title = title;
  chart.x_label = XLabel(o.x_axis);
  chart.y_label = o.rotation ? "APE rotation [deg]" : "APE translation [m]";
  for (const Scored& s : scored) {
    const std::vector<double> x = Abscissa(s.series.gt, o.x_axis, s.label);
    const std::vector<double>& e = o.rotation ? s.series.ape.rotation_deg : s.series.ape.translation_m;
    reports::LineSeries series{s.label, {}, false, false, {}};
    for (std::size_t i = 0; i < e.size(); ++i) series.points.emplace_back(x[i], e[i]);
    chart.series.push_back(std::move(series));
  }
  return chart;
}

reports::Figure RpeFigure(const std::vector<Scored>& scored, const PlotOptions& o, const std::string& title) {
  reports::LineChart chart;
  chart.title = title;
  chart.x_label = XLabel(o.x_axis) + " at the pair's start";
  chart.y_label = o.rotation ? "RPE rotation [deg]" : "RPE translation [m]";
  for (const Scored& s : scored) {
    const RpeSeries& rpe = s.series.rpe;
    const std::vector<double>& e = o.rotation ? rpe.rotation_deg : rpe.translation_m;
    const std::vector<double> x = Abscissa(s.series.gt, o.x_axis, s.label);
    reports::LineSeries series{s.label + " (" + DescribeRpeOptions(s.evaluation.rpe.options) + ")", {}, false, false, {}};
    for (std::size_t k = 0; k < rpe.pairs.size(); ++k) series.points.emplace_back(x[rpe.pairs[k].first], e[k]);
    chart.series.push_back(std::move(series));
  }
  return chart;
}

// rpg_trajectory_evaluation's relative-error boxes, on the protocol's KITTI
// segments: one group per segment length, one box per estimate.
reports::Figure BoxFigure(const std::vector<Scored>& scored, const PlotOptions& o, const Protocol& protocol,
                          const std::string& title) {
  std::vector<std::pair<std::string, std::vector<SegmentError>>> methods;
  for (const Scored& s : scored) methods.emplace_back(s.label, s.evaluation.segment_errors);
  return reports::SegmentErrorBoxes(title, methods, protocol.segments.lengths_m, o.rotation);
}

reports::Figure PerLengthFigure(const std::vector<Scored>& scored, const PlotOptions& o, const std::string& title) {
  reports::LineChart chart;
  chart.title = title;
  chart.x_label = "segment length [m]";
  chart.y_label = o.rotation ? "r_err [deg/100m]" : "t_err [%]";
  for (const Scored& s : scored) {
    reports::LineSeries series{s.label, {}, false, true, {}};
    for (const LengthErrors& l : s.evaluation.per_length) {
      if (l.segments > 0) series.points.emplace_back(l.length_m, o.rotation ? ToDegPer100m(l.r_err) : ToPercent(l.t_err));
    }
    chart.series.push_back(std::move(series));
  }
  return chart;
}

}  // namespace

int RunPlot(int argc, char** argv) {
  PlotOptions o;
  EvalRequestOptions request;
  CLI::App app{"Draw a figure of estimates against ground truth, as SVG, PDF or PNG (cairo).\n"
               "  vo-bench plot trajectory GT EST [EST...] --out F.pdf   the paths in --plane, one estimate coloured by APE\n"
               "  vo-bench plot ape GT EST... --out F.svg                APE against --x distance|time|index\n"
               "  vo-bench plot rpe GT EST... --out F.png                RPE of each pair (--rpe-* options)\n"
               "  vo-bench plot box GT EST... --out F.pdf                relative error per segment length and estimate\n"
               "  vo-bench plot per-length GT EST... --out F.pdf         mean t_err (r_err: --rotation) per segment length\n"
               "Estimates are scored as `vo-bench eval` scores them (same protocol, alignment and pairing options).",
               argv[0]};
  app.add_option("kind", o.kind, "trajectory, ape, rpe, box or per-length")->required();
  app.add_option("paths", o.paths, "GT file, then one or more estimate files")->required();
  app.add_option("--out", o.out, "the figure: .svg, .pdf or .png")->required();
  app.add_option("--label", o.labels, "legend name of each estimate, in order (default: file stems)");
  app.add_option("--plane", o.plane, "trajectory: the plane drawn, xy, xz or yz (KITTI camera poses: xz)")
      ->capture_default_str();
  app.add_option("--x", o.x_axis, "ape, rpe: the abscissa, distance (along GT), time or index")->capture_default_str();
  app.add_flag("--rotation", o.rotation, "ape, rpe, box, per-length: the rotation error instead of the translation");
  app.add_option("--color-by", o.color_by, "trajectory: ape or none (auto: ape for a single estimate)")
      ->capture_default_str();
  app.add_option("--width", o.width, "size in points (1/72 in; PNG at 2 pixels per point)")->capture_default_str();
  app.add_option("--height", o.height, "size in points")->capture_default_str();
  app.add_option("--title", o.title, "the figure's title (default: what it shows)");
  request.AddScoring(app);
  request.AddPairing(app);
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;

  const std::optional<PlotKind> kind = ParsePlotKind(o.kind);
  if (!kind) {
    throw OptionError("kind", o.kind, "unknown plot; " + ExpectedNames(o.kind, {"trajectory", "ape", "rpe", "box", "per-length"}));
  }
  const std::optional<reports::FigureFormat> format = reports::FigureFormatOf(o.out);
  if (!format) throw OptionError("--out", o.out, "unknown figure format; expected a .svg, .pdf or .png file");
  if (o.paths.size() < 2) throw InputError("expected a GT file and at least one estimate file");
  if (!o.labels.empty() && o.labels.size() != o.paths.size() - 1) {
    throw OptionError("--label", "", "got " + std::to_string(o.labels.size()) + " label(s) for " +
                                         std::to_string(o.paths.size() - 1) + " estimate(s); expected one each");
  }
  // Names as every enum value: in any case, '_' for '-'.
  const std::string x_axis = CanonicalName(o.x_axis), color_by = CanonicalName(o.color_by);
  if (x_axis != "distance" && x_axis != "time" && x_axis != "index") {
    throw OptionError("--x", o.x_axis, ExpectedNames(o.x_axis, {"distance", "time", "index"}));
  }
  if (color_by != "auto" && color_by != "ape" && color_by != "none") {
    throw OptionError("--color-by", o.color_by, ExpectedNames(o.color_by, {"auto", "ape", "none"}));
  }
  // One colour scale cannot tell two estimates apart (their legend entries
  // would all be the scale); evo colours one estimate per plot as well.
  if (color_by == "ape" && o.paths.size() > 2) {
    throw OptionError("--color-by", o.color_by,
                      "colours one estimate by its APE; got " + std::to_string(o.paths.size() - 1) +
                          " estimates (plot them one at a time, or draw them in colours with --color-by none)");
  }
  o.x_axis = x_axis;
  o.color_by = color_by;
  o.plane = CanonicalName(o.plane);
  if (!(o.width >= 100 && o.width <= 5000)) throw OptionError("--width", NumberText(o.width), "expected 100 to 5000 points");
  if (!(o.height >= 100 && o.height <= 5000)) throw OptionError("--height", NumberText(o.height), "expected 100 to 5000 points");
  PlaneAxes(o.plane);
  // Scored as `vo-bench eval` scores (metrics/evaluation_run.h), keeping the
  // scored trajectories and their per-frame and per-pair errors.
  const EvalSettings settings = MakeEvalSettings(request.Request(app));
  for (const std::string& p : o.paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) throw InputError(p + ": is a directory; expected a trajectory file (plot draws one GT)");
  }
  ScoreOutputs outputs;
  outputs.series = true;
  // Every check of eval's file form too: missing files, an RPE delta no
  // estimate reaches.
  EvaluationResult result = EvaluatePaths(o.paths, settings, outputs);
  std::vector<Scored> scored;
  for (std::size_t i = 0; i < result.sequences.size(); ++i) {
    ScoredTrajectory& t = result.sequences[i];
    const std::string label = o.labels.empty() ? t.name : o.labels[i];
    if (!t.axes_warning.empty()) {
      std::fprintf(stderr, "vo-bench plot: warning: %s: %s\n", EscapeControlCharacters(label).c_str(),
                   EscapeControlCharacters(t.axes_warning).c_str());
    }
    scored.push_back({label, std::move(t.evaluation), std::move(*t.series)});
  }

  const std::string alignment = ToString(settings.evaluation.alignment.mode);
  const std::string suffix = " (" + settings.protocol->Id() + ", align " + alignment + ")";
  reports::Figure figure;
  switch (*kind) {
    case PlotKind::kTrajectory:
      figure = TrajectoryFigure(scored, o, o.title.empty() ? "trajectory, " + o.plane + " plane" + suffix : o.title);
      break;
    case PlotKind::kApe:
      figure = ApeFigure(scored, o, o.title.empty() ? "APE" + suffix : o.title);
      break;
    case PlotKind::kRpe:
      figure = RpeFigure(scored, o, o.title.empty() ? "RPE" + suffix : o.title);
      break;
    case PlotKind::kBox:
      figure = BoxFigure(scored, o, *settings.protocol,
                         o.title.empty() ? "relative error per segment length" + suffix : o.title);
      break;
    case PlotKind::kPerLength:
      figure = PerLengthFigure(scored, o, o.title.empty() ? "error per segment length" + suffix : o.title);
      break;
  }
  reports::FigureSize size;
  size.width = o.width;
  size.height = o.height;
  reports::WriteFigure(o.out, figure, *format, size);
  std::printf("wrote %s (%s, %zu estimate(s))\n", EscapeControlCharacters(o.out).c_str(), CanonicalName(o.kind).c_str(),
              scored.size());
  return kExitOk;
}

}  // namespace vo::cli
