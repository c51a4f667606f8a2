#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/table.h"
#include "benchmark/results_import.h"
#include "benchmark/results_store.h"
#include "metrics/axes.h"
#include "metrics/drift_attribution.h"
#include "metrics/evaluation_json.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/number_format.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"
#include "vo_bench/version.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

struct EvalOptions {
  std::vector<std::string> paths;
  std::string protocol = "zerovo";
  std::string alignment = "none";
  std::string format = "table";
  std::string gt_format = "auto";
  std::string est_format = "auto";
  std::string gt_axes = "rdf";
  std::string est_axes = "rdf";
  std::string gt_times;
  double max_time_diff_s = 0.01;
  double time_offset_s = 0.0;
  bool with_segments = false;
  bool attribution = false;
  bool allow_missing = false;
  bool strict_stamps = false;
  std::string out;
  // Storing the results as a run (--db).
  std::string db, method, dataset;
  // Alignment beyond the mode.
  std::size_t align_frames = 0;
  bool align_origin = false;
  std::string yaw_axis = "z";
  // RPE; unset options take the protocol's values.
  double rpe_delta = 1.0;
  std::string rpe_unit, rpe_pairs, rpe_pairs_from;
  double rpe_delta_tol = 0.1;
  // Time handling.
  double t_start_s = 0.0, t_end_s = 0.0;
  bool t_start_set = false, t_end_set = false;
  bool interpolate_gt = false;
  double max_interpolation_gap_s = 0.0;
};

// Everything decided from the options once, before any file is read.
struct Settings {
  const Protocol* protocol = nullptr;
  EvaluationOptions evaluation;
  PairingOptions pairing;
  Axes gt_axes = Axes::kRdf;
  Axes est_axes = Axes::kRdf;
};

struct ScoredPair {
  std::string name;
  std::string gt_path;
  std::string est_path;
  // The pairing's counts; its trajectories are moved into the evaluation.
  TrajectoryPair pairing;
  std::size_t matched = 0;
  SequenceEvaluation evaluation;
  std::optional<SequenceDriftAttribution> attribution;  // --attribution
  // Lines dropped because they repeat the previous stamp (published TUM and
  // EuRoC files have a few); reported, never silent.
  std::vector<std::size_t> gt_dropped_lines;
  std::vector<std::size_t> est_dropped_lines;
  // The paired trajectories, kept only when the results go into a store.
  Trajectory stored_gt, stored_est;
  // The estimate moves along another axis than GT: likely other axes.
  std::string axes_warning;
};

TrajectoryFormat FormatOption(const std::string& name, const char* option) {
  const std::optional<TrajectoryFormat> format = ParseTrajectoryFormat(name);
  if (!format) throw OptionError(option, name, "unknown format; " + ExpectedNames(name, {"auto", "kitti", "tum", "euroc"}));
  return *format;
}

std::int64_t SecondsToNs(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

// Unknown names and impossible values are usage errors (exit 2), named with
// the option and the value as typed.
Settings MakeSettings(const EvalOptions& o, const CLI::App& app) {
  Settings s;
  s.protocol = FindProtocol(o.protocol);
  if (s.protocol == nullptr) throw OptionError("--protocol", o.protocol, "unknown protocol; " + ExpectedNames(o.protocol, ProtocolNames()));
  const std::optional<Alignment> alignment = ParseAlignment(o.alignment);
  if (!alignment) {
    throw OptionError("--align", o.alignment,
                      "unknown alignment; " + ExpectedNames(o.alignment, AlignmentNames()) +
                          " (kitti-odom-eval's 6dof and 7dof are se3 and sim3)");
  }
  AlignmentOptions& a = s.evaluation.alignment;
  a.mode = *alignment;
  a.frames = o.align_frames;
  a.origin = o.align_origin;
  if (o.yaw_axis == "x" || o.yaw_axis == "y" || o.yaw_axis == "z") {
    a.yaw_axis = o.yaw_axis[0] - 'x';
  } else {
    throw OptionError("--yaw-axis", o.yaw_axis, "expected x, y or z (the vertical axis of posyaw)");
  }
  if (app.count("--align-frames") > 0 && o.align_frames == 0) {
    throw OptionError("--align-frames", "0", "expected at least 1 pose (leave the option out to align on all)");
  }

  RpeOptions rpe = s.protocol->rpe;
  bool rpe_set = false;
  if (app.count("--rpe-unit") > 0) {
    const std::optional<RpeUnit> unit = ParseRpeUnit(o.rpe_unit);
    if (!unit) throw OptionError("--rpe-unit", o.rpe_unit, "unknown unit; " + ExpectedNames(o.rpe_unit, {"frames", "m", "deg", "rad"}));
    rpe.unit = *unit;
    rpe_set = true;
  }
  if (app.count("--rpe-pairs") > 0) {
    const std::optional<RpePairs> pairs = ParseRpePairs(o.rpe_pairs);
    if (!pairs) throw OptionError("--rpe-pairs", o.rpe_pairs, ExpectedNames(o.rpe_pairs, {"consecutive", "all"}));
    rpe.pairs = *pairs;
    rpe_set = true;
  }
  if (app.count("--rpe-pairs-from") > 0) {
    const std::optional<RpePairsFrom> from = ParseRpePairsFrom(o.rpe_pairs_from);
    if (!from) throw OptionError("--rpe-pairs-from", o.rpe_pairs_from, ExpectedNames(o.rpe_pairs_from, {"est", "gt"}));
    rpe.pairs_from = *from;
    rpe_set = true;
  }
  if (app.count("--rpe-delta") > 0) {
    rpe.delta = o.rpe_delta;
    rpe_set = true;
  }
  if (app.count("--rpe-delta-tol") > 0) {
    rpe.tolerance = o.rpe_delta_tol;
    rpe_set = true;
  }
  ValidateRpeOptions(rpe);
  if (rpe_set) s.evaluation.rpe = rpe;

  PairingOptions& p = s.pairing;
  p.max_time_difference_ns = SecondsToNs(o.max_time_diff_s);
  p.estimate_time_offset_ns = SecondsToNs(o.time_offset_s);
  if (!std::isfinite(o.max_time_diff_s) || o.max_time_diff_s < 0) {
    throw OptionError("--max-time-diff", Number(o.max_time_diff_s), "expected a non-negative number of seconds");
  }
  if (o.t_start_set) p.t_start_ns = SecondsToNs(o.t_start_s);
  if (o.t_end_set) p.t_end_ns = SecondsToNs(o.t_end_s);
  if (p.t_start_ns && p.t_end_ns && *p.t_start_ns > *p.t_end_ns) {
    throw OptionError("--t-start/--t-end",
                      FormatNanosecondsAsSeconds(*p.t_start_ns) + "/" + FormatNanosecondsAsSeconds(*p.t_end_ns),
                      "the range is empty; expected --t-start <= --t-end");
  }
  p.interpolate_gt = o.interpolate_gt;
  if (app.count("--max-interpolation-gap") > 0) {
    if (!o.interpolate_gt) {
      throw OptionError("--max-interpolation-gap", Number(o.max_interpolation_gap_s), "applies only with --interpolate-gt");
    }
    if (!(o.max_interpolation_gap_s > 0)) {
      throw OptionError("--max-interpolation-gap", Number(o.max_interpolation_gap_s), "expected a positive number of seconds");
    }
    p.max_interpolation_gap_ns = SecondsToNs(o.max_interpolation_gap_s);
  }
  if (o.format != "table" && o.format != "json") throw OptionError("--format", o.format, ExpectedNames(o.format, {"table", "json"}));
  const std::vector<std::string> axes_names = {"rdf", "ned", "flu", "enu"};
  const std::optional<Axes> gt_axes = ParseAxes(o.gt_axes), est_axes = ParseAxes(o.est_axes);
  if (!gt_axes) throw OptionError("--gt-axes", o.gt_axes, "unknown axes; " + ExpectedNames(o.gt_axes, axes_names));
  if (!est_axes) throw OptionError("--est-axes", o.est_axes, "unknown axes; " + ExpectedNames(o.est_axes, axes_names));
  s.gt_axes = *gt_axes;
  s.est_axes = *est_axes;
  return s;
}

std::vector<fs::path> TrajectoryFilesIn(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext == ".txt" || ext == ".csv" || ext == ".tum" || ext == ".kitti") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The message of an OptionError without its "--option value: " prefix.
std::string StripOption(const OptionError& e) {
  const std::string what = e.what();
  const std::string prefix = e.option() + (e.value().empty() ? "" : " " + e.value()) + ": ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

ScoredPair Score(const std::string& name, const fs::path& gt_path, const fs::path& est_path, const EvalOptions& o,
                 const Settings& settings) {
  TrajectoryReadOptions read;
  read.duplicate_stamps = o.strict_stamps ? DuplicateStamps::kError : DuplicateStamps::kKeepFirst;
  read.format = FormatOption(o.gt_format, "--gt-format");
  TrajectoryReadInfo gt_info, est_info;
  Trajectory gt = ReadTrajectory(gt_path, read, &gt_info);
  if (settings.gt_axes != Axes::kRdf) gt = ChangeAxes(gt, settings.gt_axes, Axes::kRdf);
  if (!o.gt_times.empty()) {
    gt.t_ns = ReadKittiTimes(o.gt_times);
    if (gt.t_ns.size() != gt.size()) {
      throw InputError(o.gt_times + ": " + std::to_string(gt.t_ns.size()) + " stamps; expected one per pose of " +
                       gt_path.string() + " (" + std::to_string(gt.size()) + ")");
    }
  }
  read.format = FormatOption(o.est_format, "--est-format");
  Trajectory est = ReadTrajectory(est_path, read, &est_info);
  if (settings.est_axes != Axes::kRdf) est = ChangeAxes(est, settings.est_axes, Axes::kRdf);
  ScoredPair scored;
  scored.name = name;
  scored.gt_path = gt_path.string();
  scored.est_path = est_path.string();
  scored.gt_dropped_lines = gt_info.dropped_duplicate_lines;
  scored.est_dropped_lines = est_info.dropped_duplicate_lines;
  scored.pairing = PairTrajectories(std::move(gt), std::move(est), settings.pairing, gt_path.string(), est_path.string());
  scored.matched = scored.pairing.matched();
  scored.axes_warning = AxesMismatchWarning(scored.pairing.gt, scored.pairing.est, settings.est_axes);
  if (!o.db.empty()) {
    scored.stored_gt = scored.pairing.gt;
    scored.stored_est = scored.pairing.est;
  }
  try {
    if (o.attribution) {
      // The attribution re-scores recompositions of this pair: keep it.
      scored.evaluation =
          EvaluateSequence(scored.pairing.gt, scored.pairing.est, *settings.protocol, settings.evaluation, name);
      scored.attribution = AttributeSequenceDrift(scored.pairing.gt, scored.pairing.est, *settings.protocol,
                                                  settings.evaluation, scored.evaluation);
    } else {
      scored.evaluation = EvaluateSequence(std::move(scored.pairing.gt), std::move(scored.pairing.est),
                                           *settings.protocol, settings.evaluation, name);
    }
  } catch (const OptionError& e) {
    throw OptionError(e.option(), e.value(), est_path.string() + ": " + StripOption(e));
  } catch (const InputError& e) {
    throw InputError(est_path.string() + ": " + e.what());
  }
  return scored;
}

nlohmann::json PairingJson(const ScoredPair& s) {
  return {{"gt", s.gt_path},
          {"estimate", s.est_path},
          {"method", ToString(s.pairing.method)},
          {"gt_poses", s.pairing.gt_poses},
          {"estimate_poses", s.pairing.est_poses},
          {"matched", s.matched},
          {"largest_gap_s", s.pairing.method == PairingMethod::kTimestamps
                                ? nlohmann::json(static_cast<double>(s.pairing.largest_gap_ns) * 1e-9)
                                : nlohmann::json(nullptr)},
          {"largest_interpolation_gap_s",
           s.pairing.method == PairingMethod::kInterpolated
               ? nlohmann::json(static_cast<double>(s.pairing.largest_interpolation_gap_ns) * 1e-9)
               : nlohmann::json(nullptr)},
          {"max_interpolation_gap_s", s.pairing.method == PairingMethod::kInterpolated
                                          ? nlohmann::json(static_cast<double>(s.pairing.max_interpolation_gap_ns) * 1e-9)
                                          : nlohmann::json(nullptr)},
          {"not_interpolated", s.pairing.not_interpolated},
          {"cropped", s.pairing.cropped},
          {"gt_dropped_duplicate_stamp_lines", s.gt_dropped_lines},
          {"estimate_dropped_duplicate_stamp_lines", s.est_dropped_lines}};
}

std::optional<double> Rmse(const Statistics& s) {
  if (!s.defined()) return std::nullopt;
  return s.rmse;
}

std::string RpeLabel(const RpeOptions& o) {
  return "delta " + Number(o.delta) + " (" + ToString(o.unit) + "), " + ToString(o.pairs) + " pairs from " +
         (o.pairs_from == RpePairsFrom::kGroundTruth ? "GT" : "the estimate") +
         (o.pairs == RpePairs::kAll && o.unit != RpeUnit::kFrames ? ", tolerance " + Number(o.tolerance) : "");
}

void PrintTable(std::FILE* out, const std::vector<ScoredPair>& scored, const DatasetEvaluation* aggregate,
                const Protocol& protocol, Alignment alignment, bool privileged, const std::vector<std::string>& missing) {
  TextTable table({"sequence", "frames", "matched", "segments", "t_err[%]", "r_err[deg/100m]", "ATE[m]", "s_err",
                   "RPE_t[m]", "RPE_r[deg]"});
  for (const ScoredPair& s : scored) {
    const SequenceEvaluation& e = s.evaluation;
    table.AddRow({s.name, std::to_string(s.pairing.gt_poses), std::to_string(s.matched), std::to_string(e.segments),
                  FormatOptional(e.scores.t_err, 4), FormatOptional(e.scores.r_err, 4), FormatOptional(e.scores.ate, 4),
                  FormatOptional(e.scores.s_err, 4), FormatOptional(Rmse(e.rpe.translation_m), 4),
                  FormatOptional(Rmse(e.rpe.rotation_deg), 4)});
  }
  if (aggregate != nullptr) {
    table.AddSeparator();
    const std::string label =
        protocol.aggregation == Aggregation::kPooledSegments ? "pooled (devkit)" : "mean of sequences";
    table.AddRow({label, std::to_string(aggregate->frames), "", std::to_string(aggregate->segments),
                  FormatOptional(aggregate->scores.t_err, 4), FormatOptional(aggregate->scores.r_err, 4),
                  FormatOptional(aggregate->scores.ate, 4), FormatOptional(aggregate->scores.s_err, 4), "", ""});
  }
  std::fprintf(out, "%s", table.Render().c_str());
  std::fprintf(out, "protocol %s, alignment %s%s\n", protocol.Id().c_str(), ToString(alignment).c_str(),
               privileged ? " (privileged: uses ground truth)" : "");
  if (!scored.empty()) {
    std::fprintf(out, "RPE: RMSE for %s\n", RpeLabel(scored.front().evaluation.rpe.options).c_str());
  }
  for (const ScoredPair& s : scored) {
    if (!s.evaluation.rpe.translation_m.defined()) {
      std::fprintf(out, "%s: no RPE pair at that delta (GT path %.1f m over %zu poses)\n", s.name.c_str(),
                   s.evaluation.gt_path_length_m, s.evaluation.frames);
    }
  }
  if (aggregate != nullptr && protocol.aggregation == Aggregation::kPerSequenceMean &&
      aggregate->sequences_with_segments < aggregate->sequences) {
    std::fprintf(out, "t_err/r_err average the %zu of %zu sequences that have a segment of %g m or more\n",
                 aggregate->sequences_with_segments, aggregate->sequences, protocol.segments.lengths_m.front());
  }
  for (const ScoredPair& s : scored) {
    if (s.pairing.method == PairingMethod::kTimestamps) {
      std::fprintf(out, "%s: %zu of %zu estimate poses matched by timestamp, largest gap %.6f s\n", s.name.c_str(),
                   s.matched + s.pairing.cropped, s.pairing.est_poses,
                   static_cast<double>(s.pairing.largest_gap_ns) * 1e-9);
    }
    if (s.pairing.method == PairingMethod::kInterpolated) {
      std::fprintf(out,
                   "%s: %zu of %zu estimate poses paired with GT interpolated at their stamps, largest GT interval "
                   "%.6f s (limit %.6f s)\n",
                   s.name.c_str(), s.matched + s.pairing.cropped, s.pairing.est_poses,
                   static_cast<double>(s.pairing.largest_interpolation_gap_ns) * 1e-9,
                   static_cast<double>(s.pairing.max_interpolation_gap_ns) * 1e-9);
    }
    if (s.pairing.cropped > 0) {
      std::fprintf(out, "%s: %zu pair(s) outside --t-start/--t-end left out, %zu kept\n", s.name.c_str(),
                   s.pairing.cropped, s.matched);
    }
  }
  for (const ScoredPair& s : scored) {
    for (const auto& [path, lines] : {std::pair{s.gt_path, s.gt_dropped_lines}, std::pair{s.est_path, s.est_dropped_lines}}) {
      if (lines.empty()) continue;
      std::fprintf(out, "%s: %zu line(s) repeat the previous timestamp and were skipped (first: line %zu)\n",
                   path.c_str(), lines.size(), lines.front());
    }
  }
  for (const std::string& m : missing) std::fprintf(out, "missing estimate: %s (not scored)\n", m.c_str());
}

// --attribution: what share of each sequence's ATE and t_err its rotations,
// step lengths and headings cause (metrics/drift_attribution.h).
void PrintAttribution(std::FILE* out, const std::vector<ScoredPair>& scored, const DatasetDriftAttribution* aggregate) {
  std::vector<std::string> header = {"sequence", "ATE[m]"};
  for (std::size_t k = 0; k < kDriftParts; ++k) header.push_back(ToString(static_cast<DriftPart>(k)));
  header.push_back("t_err[%]");
  for (std::size_t k = 0; k < kDriftParts; ++k) header.push_back(ToString(static_cast<DriftPart>(k)));
  TextTable table(header);
  auto row = [](const std::string& name, const DriftAttribution& ate, const DriftAttribution& t_err) {
    std::vector<std::string> cells = {name};
    for (const DriftAttribution* a : {&ate, &t_err}) {
      cells.push_back(FormatOptional(a->total(), 4));
      for (std::size_t k = 0; k < kDriftParts; ++k) {
        cells.push_back(a->shares[k] ? FormatOptional(100.0 * *a->shares[k], 1) + "%" : "n/a");
      }
    }
    return cells;
  };
  for (const ScoredPair& s : scored) {
    if (s.attribution) table.AddRow(row(s.name, s.attribution->ate, s.attribution->t_err));
  }
  if (aggregate != nullptr) {
    table.AddSeparator();
    table.AddRow(row("dataset", aggregate->ate, aggregate->t_err));
  }
  std::fprintf(out, "\ndrift attribution: share of the error removed by the GT's rotation increments, step lengths "
                    "(scale) and step directions (heading), Shapley-averaged over the orders of correction\n%s",
               table.Render().c_str());
}

}  // namespace

int RunEval(int argc, char** argv) {
  EvalOptions o;
  CLI::App app{"Score estimated trajectories against ground truth.\n"
               "  vo-bench eval GT EST [EST2 ...]     one GT file, one row per estimate\n"
               "  vo-bench eval GT_DIR EST_DIR        files matched by sequence name, plus the dataset aggregate",
               argv[0]};
  app.add_option("paths", o.paths, "GT file and estimate files, or GT and estimate directories")->required();
  app.add_option("--protocol", o.protocol, "evaluation protocol: zerovo (paper, per-sequence means) or kitti (devkit, pooled)")
      ->capture_default_str();
  app.add_option("--align", o.alignment,
                 "alignment of the estimate: none, scale, scale-7dof, se3, sim3, posyaw, per-frame-scale")
      ->capture_default_str();
  app.add_option("--align-frames", o.align_frames, "estimate the alignment on the first N poses only (default: all)");
  app.add_flag("--align-origin", o.align_origin,
               "then move the estimate's first pose onto GT's (with --align none, scale or scale-7dof)");
  app.add_option("--yaw-axis", o.yaw_axis, "posyaw: the vertical axis, x, y or z (KITTI camera poses: y)")
      ->capture_default_str();
  app.add_option("--rpe-delta", o.rpe_delta, "RPE pair distance (default: the protocol's, 1 frame)");
  app.add_option("--rpe-unit", o.rpe_unit, "RPE delta unit: frames, m, deg or rad (evo's f, d, r too)");
  app.add_option("--rpe-pairs", o.rpe_pairs, "RPE pairs: consecutive (evo's default) or all (evo --all_pairs)");
  app.add_option("--rpe-pairs-from", o.rpe_pairs_from,
                 "where RPE distances are measured: gt (evo --pairs_from_reference) or est (evo's default)");
  app.add_option("--rpe-delta-tol", o.rpe_delta_tol,
                 "all pairs by m/deg/rad: accepted deviation from the delta, as a fraction of it (evo --delta_tol)")
      ->capture_default_str();
  app.add_option("--t-start", o.t_start_s, "keep pairs stamped at or after this time (s, the files' clock)");
  app.add_option("--t-end", o.t_end_s, "keep pairs stamped at or before this time (s, the files' clock)");
  app.add_flag("--interpolate-gt", o.interpolate_gt,
               "pair each estimate stamp with GT interpolated on SE(3) instead of the nearest GT stamp");
  app.add_option("--max-interpolation-gap", o.max_interpolation_gap_s,
                 "--interpolate-gt: longest GT interval to interpolate across (s; default twice the median GT step)");
  app.add_option("--format", o.format, "output: table or json")->capture_default_str();
  app.add_option("--gt-format", o.gt_format, "GT file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--est-format", o.est_format, "estimate file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--gt-axes", o.gt_axes,
                 "axes of the GT file: rdf (camera: x right, y down, z forward; KITTI), ned (TartanAir), flu, enu")
      ->capture_default_str();
  app.add_option("--est-axes", o.est_axes,
                 "axes of the estimate files: rdf, ned (TartanVO's output), flu or enu; converted to camera axes")
      ->capture_default_str();
  app.add_option("--gt-times", o.gt_times, "KITTI times.txt giving the GT file's stamps (to pair with TUM estimates)");
  app.add_option("--max-time-diff", o.max_time_diff_s, "timestamp association tolerance in seconds")
      ->capture_default_str();
  app.add_option("--time-offset", o.time_offset_s, "seconds added to estimate stamps before association")
      ->capture_default_str();
  app.add_flag("--segments", o.with_segments, "include every segment error in the JSON output");
  app.add_flag("--attribution", o.attribution,
               "drift attribution: the estimate recomposed with GT rotations, step lengths and headings, each scored "
               "under the protocol, and the share of ATE and t_err each part causes");
  app.add_flag("--allow-missing", o.allow_missing,
               "directory form: score the sequences that have an estimate even if some have none");
  app.add_flag("--strict-stamps", o.strict_stamps,
               "reject files with a repeated timestamp instead of keeping its first pose");
  app.add_option("--out", o.out, "write the output to this file instead of standard output");
  app.add_option("--db", o.db,
                 "also store the results as a run in this results store (SQLite file or PostgreSQL URL), so that "
                 "`vo-bench report` ranks them; needs --method");
  app.add_option("--method", o.method, "--db: the method name to store the results under");
  app.add_option("--dataset", o.dataset,
                 "the dataset the trajectories belong to (kitti, nuscenes, ...): the run's dataset with --db, and "
                 "\"dataset\" in the JSON output (default with --db: trajectories)");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (!o.db.empty() && o.method.empty()) {
    throw OptionError("--db", o.db, "storing results needs the method they belong to; expected --method NAME");
  }
  if (o.db.empty() && !o.method.empty()) throw OptionError("--method", o.method, "applies only with --db FILE");

  o.t_start_set = app.count("--t-start") > 0;
  o.t_end_set = app.count("--t-end") > 0;
  const Settings settings = MakeSettings(o, app);
  const Protocol* protocol = settings.protocol;
  const Alignment alignment = settings.evaluation.alignment.mode;
  const bool privileged = IsPrivileged(settings.evaluation.alignment);
  if (o.paths.size() < 2) throw InputError("expected GT and at least one estimate (files), or GT_DIR EST_DIR");
  for (const std::string& p : o.paths) {
    std::error_code ec;
    if (!fs::exists(p, ec)) throw InputError(p + ": no such file or directory");
  }

  std::vector<ScoredPair> scored;
  std::vector<std::string> missing;
  const bool directory_form = fs::is_directory(o.paths[0]);
  if (directory_form) {
    if (o.paths.size() != 2 || !fs::is_directory(o.paths[1])) {
      throw InputError(o.paths[0] + ": is a directory; expected exactly GT_DIR EST_DIR");
    }
    std::map<std::string, fs::path> estimates;
    for (const fs::path& p : TrajectoryFilesIn(o.paths[1])) estimates[p.stem().string()] = p;
    std::map<std::string, fs::path> gts;
    for (const fs::path& p : TrajectoryFilesIn(o.paths[0])) gts[p.stem().string()] = p;
    if (gts.empty()) throw InputError(o.paths[0] + ": no trajectory files (.txt, .csv); expected one per sequence");
    for (const auto& [name, path] : estimates) {
      if (gts.find(name) == gts.end()) {
        throw InputError(path.string() + ": no GT file named '" + name + "' in " + o.paths[0] +
                         "; expected estimate files named like the GT sequences");
      }
    }
    for (const auto& [name, gt_path] : gts) {
      const auto est = estimates.find(name);
      if (est == estimates.end()) {
        missing.push_back(name);
        continue;
      }
      scored.push_back(Score(name, gt_path, est->second, o, settings));
    }
    if (!missing.empty() && !o.allow_missing) {
      std::string list;
      for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
      throw InputError(o.paths[1] + ": no estimate for sequence(s) " + list +
                       "; a dataset score needs every sequence (or pass --allow-missing)");
    }
    if (scored.empty()) throw InputError(o.paths[1] + ": no estimate matches a GT sequence");
  } else {
    // One GT file is one sequence: a store keeps one estimate of it per run.
    if (!o.db.empty() && o.paths.size() > 2) {
      throw OptionError("--db", o.db,
                        "one GT file is one sequence, and a run holds one estimate of it; expected GT EST (one "
                        "estimate per eval --db), or GT_DIR EST_DIR");
    }
    for (std::size_t i = 1; i < o.paths.size(); ++i) {
      scored.push_back(Score(fs::path(o.paths[i]).stem().string(), o.paths[0], o.paths[i], o, settings));
    }
  }

  // A delta no trajectory reaches is a usage error; one that only some
  // sequences reach leaves the others' RPE undefined (null, said in the table).
  const bool any_rpe = std::any_of(scored.begin(), scored.end(), [](const ScoredPair& s) {
    return s.evaluation.rpe.translation_m.defined();
  });
  if (!any_rpe) {
    const RpeOptions& rpe = scored.front().evaluation.rpe.options;
    double longest_m = 0;
    std::size_t most_poses = 0;
    for (const ScoredPair& s : scored) {
      longest_m = std::max(longest_m, s.evaluation.gt_path_length_m);
      most_poses = std::max(most_poses, s.evaluation.frames);
    }
    char extent[128];
    std::snprintf(extent, sizeof extent, "the longest GT path is %.1f m over %zu paired poses", longest_m, most_poses);
    throw OptionError("--rpe-delta", Number(rpe.delta) + " " + ToString(rpe.unit),
                      "no RPE pair on any trajectory (" + RpeLabel(rpe) + "; " + extent +
                          "); expected a smaller delta or a looser --rpe-delta-tol");
  }

  std::optional<DatasetEvaluation> aggregate;
  std::optional<DatasetDriftAttribution> aggregate_attribution;
  if (directory_form) {
    std::vector<SequenceEvaluation> evaluations;
    for (const ScoredPair& s : scored) evaluations.push_back(s.evaluation);
    aggregate = AggregateDataset(evaluations, *protocol);
    if (o.attribution) {
      std::vector<const SequenceDriftAttribution*> parts;
      for (const ScoredPair& s : scored) parts.push_back(&*s.attribution);
      aggregate_attribution = AttributeDatasetDrift(parts, *protocol);
    }
  }

  std::FILE* out = stdout;
  if (!o.out.empty()) {
    out = std::fopen(o.out.c_str(), "w");
    if (out == nullptr) throw InputError(o.out + ": cannot open for writing");
  }
  for (const ScoredPair& s : scored) {
    if (!s.axes_warning.empty()) std::fprintf(stderr, "vo-bench eval: warning: %s: %s\n", s.name.c_str(), s.axes_warning.c_str());
  }

  std::int64_t stored_run = 0;
  if (!o.db.empty()) {
    EvaluationRun run;
    run.method = o.method;
    run.dataset = o.dataset.empty() ? "trajectories" : o.dataset;
    run.protocol = protocol;
    run.source = fs::absolute(o.paths[0]).string() + " vs " + fs::absolute(o.paths[1]).string();
    run.options = {{"alignment", ToString(alignment)}, {"align_frames", o.align_frames},
                   {"gt_axes", ToString(settings.gt_axes)}, {"est_axes", ToString(settings.est_axes)},
                   {"align_origin", o.align_origin}, {"gt_times", o.gt_times},
                   {"interpolate_gt", o.interpolate_gt}, {"time_offset_s", o.time_offset_s}};
    std::vector<EvaluatedSequence> sequences;
    for (ScoredPair& s : scored) {
      // The file form's one row is the GT file's sequence.
      const std::string id = directory_form ? s.name : fs::path(o.paths[0]).stem().string();
      sequences.push_back({id, s.evaluation, std::move(s.stored_gt), std::move(s.stored_est)});
    }
    ResultsStore store(o.db);
    stored_run = StoreEvaluations(store, run, sequences);
    std::fprintf(stderr, "vo-bench eval: stored as run %lld (%s on %s, %zu sequence(s)) in %s\n",
                 static_cast<long long>(stored_run), run.method.c_str(), run.dataset.c_str(), sequences.size(),
                 store.description().c_str());
  }

  if (o.format == "json") {
    nlohmann::json j = {{"tool", "vo-bench"}, {"version", kToolVersion}, {"protocol", ToJson(*protocol)},
                        {"alignment", ToString(alignment)}, {"privileged", privileged}};
    if (!o.dataset.empty()) j["dataset"] = o.dataset;
    if (stored_run != 0) j["stored_run"] = stored_run;
    nlohmann::json sequences = nlohmann::json::array();
    for (const ScoredPair& s : scored) {
      nlohmann::json row = ToJson(s.evaluation, o.with_segments);
      row["pairing"] = PairingJson(s);
      if (s.attribution) row["attribution"] = ToJson(*s.attribution);
      row["axes"] = {{"gt", ToString(settings.gt_axes)}, {"estimate", ToString(settings.est_axes)}};
      row["warnings"] = s.axes_warning.empty() ? nlohmann::json::array() : nlohmann::json::array({s.axes_warning});
      sequences.push_back(row);
    }
    j["sequences"] = sequences;
    j["aggregate"] = aggregate ? ToJson(*aggregate) : nlohmann::json(nullptr);
    if (aggregate_attribution) j["aggregate"]["attribution"] = ToJson(*aggregate_attribution);
    j["missing"] = missing;
    std::fprintf(out, "%s\n", j.dump(2).c_str());
  } else {
    PrintTable(out, scored, aggregate ? &*aggregate : nullptr, *protocol, alignment, privileged, missing);
    if (o.attribution) PrintAttribution(out, scored, aggregate_attribution ? &*aggregate_attribution : nullptr);
  }
  if (out != stdout && std::fclose(out) != 0) throw InputError(o.out + ": write failed");
  return kExitOk;
}

int RunProtocols(int argc, char** argv) {
  CLI::App app{"List the evaluation protocols.", argv[0]};
  std::string format = "table";
  app.add_option("--format", format, "table or json")->capture_default_str();
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (format == "json") {
    nlohmann::json all = nlohmann::json::array();
    for (const Protocol* p : Protocols()) all.push_back(ToJson(*p));
    std::printf("%s\n", all.dump(2).c_str());
    return kExitOk;
  }
  for (const Protocol* p : Protocols()) std::printf("%-12s %s\n", p->Id().c_str(), p->description.c_str());
  return kExitOk;
}

}  // namespace vo::cli
