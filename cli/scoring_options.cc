#include "cli/scoring_options.h"

#include <cmath>
#include <cstdio>
#include <utility>

#include "util/did_you_mean.h"

namespace vo::cli {
std::int64_t SecondsToNs(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

TrajectoryFormat FormatOption(const std::string& name, const char* option) {
  const std::optional<TrajectoryFormat> format = ParseTrajectoryFormat(name);
  if (!format) throw OptionError(option, name, "unknown format; " + ExpectedNames(name, {"auto", "kitti", "tum", "euroc"}));
  return *format;
}

Axes AxesOption(const std::string& name, const char* option) {
  const std::optional<Axes> axes = ParseAxes(name);
  if (!axes) throw OptionError(option, name, "unknown axes; " + ExpectedNames(name, {"rdf", "ned", "flu", "enu"}));
  return *axes;
}

std::string Number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

std::string StripOption(const OptionError& e) {
  const std::string what = e.what();
  const std::string prefix = e.option() + (e.value().empty() ? "" : " " + e.value()) + ": ";
  return what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what;
}

void AddRpeOptions(CLI::App& app, RpeArguments& rpe) {
  app.add_option("--rpe-delta", rpe.delta, "RPE pair distance (default: the protocol's, 1 frame)");
  app.add_option("--rpe-unit", rpe.unit, "RPE delta unit: frames, m, deg or rad (evo's f, d, r too)");
  app.add_option("--rpe-pairs", rpe.pairs, "RPE pairs: consecutive (evo's default) or all (evo --all_pairs)");
  app.add_option("--rpe-pairs-from", rpe.pairs_from,
                 "where RPE distances are measured: gt (evo --pairs_from_reference) or est (evo's default)");
  app.add_option("--rpe-delta-tol", rpe.tolerance,
                 "all pairs by m/deg/rad: accepted deviation from the delta, as a fraction of it (evo --delta_tol)")
      ->capture_default_str();
}

std::optional<RpeOptions> MakeRpeOptions(const RpeArguments& o, const CLI::App& app, const Protocol& protocol) {
  RpeOptions rpe = protocol.rpe;
  bool set = false;
  if (app.count("--rpe-unit") > 0) {
    const std::optional<RpeUnit> unit = ParseRpeUnit(o.unit);
    if (!unit) throw OptionError("--rpe-unit", o.unit, "unknown unit; " + ExpectedNames(o.unit, {"frames", "m", "deg", "rad"}));
    rpe.unit = *unit;
    set = true;
  }
  if (app.count("--rpe-pairs") > 0) {
    const std::optional<RpePairs> pairs = ParseRpePairs(o.pairs);
    if (!pairs) throw OptionError("--rpe-pairs", o.pairs, ExpectedNames(o.pairs, {"consecutive", "all"}));
    rpe.pairs = *pairs;
    set = true;
  }
  if (app.count("--rpe-pairs-from") > 0) {
    const std::optional<RpePairsFrom> from = ParseRpePairsFrom(o.pairs_from);
    if (!from) throw OptionError("--rpe-pairs-from", o.pairs_from, ExpectedNames(o.pairs_from, {"est", "gt"}));
    rpe.pairs_from = *from;
    set = true;
  }
  if (app.count("--rpe-delta") > 0) {
    rpe.delta = o.delta;
    set = true;
  }
  if (app.count("--rpe-delta-tol") > 0) {
    rpe.tolerance = o.tolerance;
    set = true;
  }
  ValidateRpeOptions(rpe);
  if (!set) return std::nullopt;
  return rpe;
}

void AddScoringOptions(CLI::App& app, ScoringArguments& s) {
  app.add_option("--protocol", s.protocol, "evaluation protocol: zerovo (paper, per-sequence means), kitti (devkit, "
                                           "pooled) or evo (evo's conventions)")
      ->capture_default_str();
  app.add_option("--align", s.alignment,
                 "alignment of the estimate: none, scale, scale-7dof, se3, sim3, posyaw, per-frame-scale")
      ->capture_default_str();
  app.add_option("--align-frames", s.align_frames, "estimate the alignment on the first N poses only (default: all)");
  app.add_flag("--align-origin", s.align_origin,
               "then move the estimate's first pose onto GT's (with --align none, scale or scale-7dof)");
  app.add_option("--yaw-axis", s.yaw_axis, "posyaw: the vertical axis, x, y or z (KITTI camera poses: y)")
      ->capture_default_str();
  AddRpeOptions(app, s.rpe);
}

ScoringSettings MakeScoringSettings(const ScoringArguments& o, const CLI::App& app) {
  ScoringSettings s;
  s.protocol = FindProtocol(o.protocol);
  if (s.protocol == nullptr) {
    throw OptionError("--protocol", o.protocol, "unknown protocol; " + ExpectedNames(o.protocol, ProtocolNames()));
  }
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
  s.evaluation.rpe = MakeRpeOptions(o.rpe, app, *s.protocol);
  return s;
}

void AddPairingOptions(CLI::App& app, PairingArguments& p) {
  app.add_option("--t-start", p.t_start_s, "keep pairs stamped at or after this time (s, the files' clock)");
  app.add_option("--t-end", p.t_end_s, "keep pairs stamped at or before this time (s, the files' clock)");
  app.add_flag("--interpolate-gt", p.interpolate_gt,
               "pair each estimate stamp with GT interpolated on SE(3) instead of the nearest GT stamp");
  app.add_option("--max-interpolation-gap", p.max_interpolation_gap_s,
                 "--interpolate-gt: longest GT interval to interpolate across (s; default twice the median GT step)");
  app.add_option("--gt-format", p.gt_format, "GT file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--est-format", p.est_format, "estimate file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--gt-axes", p.gt_axes,
                 "axes of the GT file: rdf (camera: x right, y down, z forward; KITTI), ned (TartanAir), flu, enu")
      ->capture_default_str();
  app.add_option("--est-axes", p.est_axes,
                 "axes of the estimate files: rdf, ned (TartanVO's output), flu or enu; converted to camera axes")
      ->capture_default_str();
  app.add_option("--gt-times", p.gt_times, "KITTI times.txt giving the GT file's stamps (to pair with TUM estimates)");
  app.add_option("--max-time-diff", p.max_time_diff_s, "timestamp association tolerance in seconds")
      ->capture_default_str();
  app.add_option("--time-offset", p.time_offset_s, "seconds added to estimate stamps before association")
      ->capture_default_str();
  app.add_flag("--strict-stamps", p.strict_stamps,
               "reject files with a repeated timestamp instead of keeping its first pose");
}

PairingOptions MakePairingOptions(const PairingArguments& o, const CLI::App& app) {
  FormatOption(o.gt_format, "--gt-format");
  FormatOption(o.est_format, "--est-format");
  AxesOption(o.gt_axes, "--gt-axes");
  AxesOption(o.est_axes, "--est-axes");
  PairingOptions p;
  if (!std::isfinite(o.max_time_diff_s) || o.max_time_diff_s < 0) {
    throw OptionError("--max-time-diff", Number(o.max_time_diff_s), "expected a non-negative number of seconds");
  }
  p.max_time_difference_ns = SecondsToNs(o.max_time_diff_s);
  p.estimate_time_offset_ns = SecondsToNs(o.time_offset_s);
  if (app.count("--t-start") > 0) p.t_start_ns = SecondsToNs(o.t_start_s);
  if (app.count("--t-end") > 0) p.t_end_ns = SecondsToNs(o.t_end_s);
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
  return p;
}

PairedFiles ReadAndPair(const std::string& name, const std::string& gt_path, const std::string& est_path,
                        const PairingArguments& o, const PairingOptions& options) {
  TrajectoryReadOptions read;
  read.duplicate_stamps = o.strict_stamps ? DuplicateStamps::kError : DuplicateStamps::kKeepFirst;
  read.format = FormatOption(o.gt_format, "--gt-format");
  TrajectoryReadInfo gt_info, est_info;
  Trajectory gt = ReadTrajectory(gt_path, read, &gt_info);
  if (const Axes axes = AxesOption(o.gt_axes, "--gt-axes"); axes != Axes::kRdf) gt = ChangeAxes(gt, axes, Axes::kRdf);
  if (!o.gt_times.empty()) {
    gt.t_ns = ReadKittiTimes(o.gt_times);
    if (gt.t_ns.size() != gt.size()) {
      throw InputError(o.gt_times + ": " + std::to_string(gt.t_ns.size()) + " stamps; expected one per pose of " +
                       gt_path + " (" + std::to_string(gt.size()) + ")");
    }
  }
  read.format = FormatOption(o.est_format, "--est-format");
  Trajectory est = ReadTrajectory(est_path, read, &est_info);
  if (const Axes axes = AxesOption(o.est_axes, "--est-axes"); axes != Axes::kRdf) est = ChangeAxes(est, axes, Axes::kRdf);
  PairedFiles paired;
  paired.name = name;
  paired.gt_path = gt_path;
  paired.est_path = est_path;
  paired.gt_dropped_lines = gt_info.dropped_duplicate_lines;
  paired.est_dropped_lines = est_info.dropped_duplicate_lines;
  paired.pairing = PairTrajectories(std::move(gt), std::move(est), options, gt_path, est_path);
  return paired;
}

}  // namespace vo::cli
