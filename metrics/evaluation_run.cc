#include "metrics/evaluation_run.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <system_error>
#include <utility>

#include "metrics/evaluation_json.h"
#include "util/did_you_mean.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/number_format.h"
#include "vo_bench/version.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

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

EvaluationResult EmptyResult(const EvalSettings& settings) {
  EvaluationResult result;
  result.protocol = settings.protocol;
  result.alignment = settings.evaluation.alignment;
  result.gt_axes = settings.gt_axes;
  result.est_axes = settings.est_axes;
  return result;
}

// A delta no trajectory reaches is a usage error; one that only some
// sequences reach leaves the others' RPE undefined (null, said in the table).
void CheckSomeRpe(const EvaluationResult& result) {
  const std::vector<ScoredTrajectory>& scored = result.sequences;
  const bool any_rpe = std::any_of(scored.begin(), scored.end(), [](const ScoredTrajectory& s) {
    return s.evaluation.rpe.translation_m.defined();
  });
  if (any_rpe || scored.empty()) return;
  const RpeOptions& rpe = scored.front().evaluation.rpe.options;
  double longest_m = 0;
  std::size_t most_poses = 0;
  for (const ScoredTrajectory& s : scored) {
    longest_m = std::max(longest_m, s.evaluation.gt_path_length_m);
    most_poses = std::max(most_poses, s.evaluation.frames);
  }
  char extent[128];
  std::snprintf(extent, sizeof extent, "the longest GT path is %.1f m over %zu paired poses", longest_m, most_poses);
  throw OptionError("--rpe-delta", FormatShort(rpe.delta) + " " + ToString(rpe.unit),
                    "no RPE pair on any trajectory (" + DescribeRpeOptions(rpe) + "; " + extent +
                        "); expected a smaller delta or a looser --rpe-delta-tol");
}

}  // namespace

EvalSettings MakeEvalSettings(const EvalRequest& o) {
  EvalSettings s;
  s.protocol = FindProtocol(o.protocol);
  if (s.protocol == nullptr) throw OptionError("--protocol", o.protocol, "unknown protocol; " + ExpectedNames(o.protocol, ProtocolNames()));
  const std::optional<Alignment> alignment = ParseAlignment(o.align);
  if (!alignment) {
    throw OptionError("--align", o.align,
                      "unknown alignment; " + ExpectedNames(o.align, AlignmentNames()) +
                          " (kitti-odom-eval's 6dof and 7dof are se3 and sim3)");
  }
  AlignmentOptions& a = s.evaluation.alignment;
  a.mode = *alignment;
  a.frames = o.align_frames.value_or(0);
  a.origin = o.align_origin;
  if (o.yaw_axis == "x" || o.yaw_axis == "y" || o.yaw_axis == "z") {
    a.yaw_axis = o.yaw_axis[0] - 'x';
  } else {
    throw OptionError("--yaw-axis", o.yaw_axis, "expected x, y or z (the vertical axis of posyaw)");
  }
  if (o.align_frames && *o.align_frames == 0) {
    throw OptionError("--align-frames", "0", "expected at least 1 pose (leave the option out to align on all)");
  }

  RpeOptions rpe = s.protocol->rpe;
  bool rpe_set = false;
  if (o.rpe_unit) {
    const std::optional<RpeUnit> unit = ParseRpeUnit(*o.rpe_unit);
    if (!unit) throw OptionError("--rpe-unit", *o.rpe_unit, "unknown unit; " + ExpectedNames(*o.rpe_unit, {"frames", "m", "deg", "rad"}));
    rpe.unit = *unit;
    rpe_set = true;
  }
  if (o.rpe_pairs) {
    const std::optional<RpePairs> pairs = ParseRpePairs(*o.rpe_pairs);
    if (!pairs) throw OptionError("--rpe-pairs", *o.rpe_pairs, ExpectedNames(*o.rpe_pairs, {"consecutive", "all"}));
    rpe.pairs = *pairs;
    rpe_set = true;
  }
  if (o.rpe_pairs_from) {
    const std::optional<RpePairsFrom> from = ParseRpePairsFrom(*o.rpe_pairs_from);
    if (!from) throw OptionError("--rpe-pairs-from", *o.rpe_pairs_from, ExpectedNames(*o.rpe_pairs_from, {"est", "gt"}));
    rpe.pairs_from = *from;
    rpe_set = true;
  }
  if (o.rpe_delta) {
    rpe.delta = *o.rpe_delta;
    rpe_set = true;
  }
  if (o.rpe_delta_tol) {
    rpe.tolerance = *o.rpe_delta_tol;
    rpe_set = true;
  }
  ValidateRpeOptions(rpe);
  if (rpe_set) s.evaluation.rpe = rpe;

  PairingOptions& p = s.pairing;
  p.max_time_difference_ns = SecondsToNs(CheckedSeconds("--max-time-diff", o.max_time_diff, true));
  p.estimate_time_offset_ns = SecondsToNs(CheckedSeconds("--time-offset", o.time_offset, false));
  if (o.t_start) p.t_start_ns = SecondsToNs(CheckedSeconds("--t-start", *o.t_start, false));
  if (o.t_end) p.t_end_ns = SecondsToNs(CheckedSeconds("--t-end", *o.t_end, false));
  if (p.t_start_ns && p.t_end_ns && *p.t_start_ns > *p.t_end_ns) {
    throw OptionError("--t-start/--t-end",
                      FormatNanosecondsAsSeconds(*p.t_start_ns) + "/" + FormatNanosecondsAsSeconds(*p.t_end_ns),
                      "the range is empty; expected --t-start <= --t-end");
  }
  p.interpolate_gt = o.interpolate_gt;
  if (o.max_interpolation_gap) {
    const double gap = *o.max_interpolation_gap;
    if (!o.interpolate_gt) throw OptionError("--max-interpolation-gap", FormatShort(gap), "applies only with --interpolate-gt");
    if (!(gap > 0)) throw OptionError("--max-interpolation-gap", FormatShort(gap), "expected a positive number of seconds");
    p.max_interpolation_gap_ns = SecondsToNs(CheckedSeconds("--max-interpolation-gap", gap, true));
  }

  const DuplicateStamps duplicates = o.strict_stamps ? DuplicateStamps::kError : DuplicateStamps::kKeepFirst;
  s.gt_read = {TrajectoryFormatOption(o.gt_format, "--gt-format"), duplicates};
  s.est_read = {TrajectoryFormatOption(o.est_format, "--est-format"), duplicates};
  s.gt_axes = AxesOption(o.gt_axes, "--gt-axes");
  s.est_axes = AxesOption(o.est_axes, "--est-axes");
  s.gt_times = o.gt_times;
  s.allow_missing = o.allow_missing;
  return s;
}

ScoredTrajectory ScoreTrajectories(const std::string& name, Trajectory gt, Trajectory est, const EvalSettings& settings,
                                   const std::string& gt_name, const std::string& est_name,
                                   const ScoreOutputs& outputs) {
  if (settings.gt_axes != Axes::kRdf) gt = ChangeAxes(gt, settings.gt_axes, Axes::kRdf);
  if (settings.est_axes != Axes::kRdf) est = ChangeAxes(est, settings.est_axes, Axes::kRdf);
  ScoredTrajectory scored;
  scored.name = name;
  scored.gt_path = gt_name;
  scored.est_path = est_name;
  scored.pairing = PairTrajectories(std::move(gt), std::move(est), settings.pairing, gt_name, est_name);
  scored.matched = scored.pairing.matched();
  scored.axes_warning = AxesMismatchWarning(scored.pairing.gt, scored.pairing.est, settings.est_axes);
  if (outputs.paired_trajectories) {
    scored.paired_gt = scored.pairing.gt;
    scored.paired_est = scored.pairing.est;
  }
  if (outputs.series) scored.series.emplace();
  try {
    if (outputs.attribution) {
      // The attribution re-scores recompositions of this pair: kept for it.
      scored.evaluation = EvaluateSequence(scored.pairing.gt, scored.pairing.est, *settings.protocol,
                                           settings.evaluation, name, scored.series ? &*scored.series : nullptr);
      scored.attribution = AttributeSequenceDrift(scored.pairing.gt, scored.pairing.est, *settings.protocol,
                                                  settings.evaluation, scored.evaluation);
    } else {
      scored.evaluation = EvaluateSequence(std::move(scored.pairing.gt), std::move(scored.pairing.est),
                                           *settings.protocol, settings.evaluation, name,
                                           scored.series ? &*scored.series : nullptr);
    }
  } catch (const OptionError& e) {
    throw OptionError(e.option(), e.value(), est_name + ": " + StripOption(e));
  } catch (const InputError& e) {
    throw InputError(est_name + ": " + e.what());
  }
  return scored;
}

ScoredTrajectory ScoreTrajectoryFiles(const std::string& name, const fs::path& gt_path, const fs::path& est_path,
                                      const EvalSettings& settings, const ScoreOutputs& outputs) {
  TrajectoryReadInfo gt_info, est_info;
  Trajectory gt = ReadTrajectory(gt_path, settings.gt_read, &gt_info);
  if (!settings.gt_times.empty()) {
    gt.t_ns = ReadKittiTimes(settings.gt_times);
    if (gt.t_ns.size() != gt.size()) {
      throw InputError(settings.gt_times + ": " + std::to_string(gt.t_ns.size()) + " stamps; expected one per pose of " +
                       gt_path.string() + " (" + std::to_string(gt.size()) + ")");
    }
  }
  Trajectory est = ReadTrajectory(est_path, settings.est_read, &est_info);
  ScoredTrajectory scored =
      ScoreTrajectories(name, std::move(gt), std::move(est), settings, gt_path.string(), est_path.string(), outputs);
  scored.gt_dropped_lines = std::move(gt_info.dropped_duplicate_lines);
  scored.est_dropped_lines = std::move(est_info.dropped_duplicate_lines);
  return scored;
}

EvaluationResult EvaluatePaths(const std::vector<std::string>& paths, const EvalSettings& settings,
                               const ScoreOutputs& outputs) {
  if (paths.size() < 2) throw InputError("expected GT and at least one estimate (files), or GT_DIR EST_DIR");
  for (const std::string& p : paths) {
    std::error_code ec;
    if (!fs::exists(p, ec)) throw InputError(p + ": no such file or directory");
  }
  EvaluationResult result = EmptyResult(settings);
  result.directory_form = fs::is_directory(paths[0]);
  if (!result.directory_form) {
    for (std::size_t i = 1; i < paths.size(); ++i) {
      result.sequences.push_back(
          ScoreTrajectoryFiles(fs::path(paths[i]).stem().string(), paths[0], paths[i], settings, outputs));
    }
    CheckSomeRpe(result);
    return result;
  }
  if (paths.size() != 2 || !fs::is_directory(paths[1])) {
    throw InputError(paths[0] + ": is a directory; expected exactly GT_DIR EST_DIR");
  }
  std::map<std::string, fs::path> estimates;
  for (const fs::path& p : TrajectoryFilesIn(paths[1])) estimates[p.stem().string()] = p;
  std::map<std::string, fs::path> gts;
  for (const fs::path& p : TrajectoryFilesIn(paths[0])) gts[p.stem().string()] = p;
  if (gts.empty()) throw InputError(paths[0] + ": no trajectory files (.txt, .csv); expected one per sequence");
  for (const auto& [name, path] : estimates) {
    if (gts.find(name) == gts.end()) {
      throw InputError(path.string() + ": no GT file named '" + name + "' in " + paths[0] +
                       "; expected estimate files named like the GT sequences");
    }
  }
  for (const auto& [name, gt_path] : gts) {
    const auto est = estimates.find(name);
    if (est == estimates.end()) {
      result.missing.push_back(name);
      continue;
    }
    result.sequences.push_back(ScoreTrajectoryFiles(name, gt_path, est->second, settings, outputs));
  }
  if (!result.missing.empty() && !settings.allow_missing) {
    std::string list;
    for (const std::string& m : result.missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(paths[1] + ": no estimate for sequence(s) " + list +
                     "; a dataset score needs every sequence (or pass --allow-missing)");
  }
  if (result.sequences.empty()) throw InputError(paths[1] + ": no estimate matches a GT sequence");
  CheckSomeRpe(result);
  std::vector<SequenceEvaluation> evaluations;
  evaluations.reserve(result.sequences.size());
  for (const ScoredTrajectory& s : result.sequences) evaluations.push_back(s.evaluation);
  result.aggregate = AggregateDataset(evaluations, *settings.protocol);
  if (outputs.attribution) {
    std::vector<const SequenceDriftAttribution*> parts;
    for (const ScoredTrajectory& s : result.sequences) parts.push_back(&*s.attribution);
    result.aggregate_attribution = AttributeDatasetDrift(parts, *settings.protocol);
  }
  return result;
}

EvaluationResult EvaluateTrajectories(const std::string& name, Trajectory gt, Trajectory est,
                                      const EvalSettings& settings, const std::string& gt_name,
                                      const std::string& est_name, const ScoreOutputs& outputs) {
  EvaluationResult result = EmptyResult(settings);
  result.sequences.push_back(
      ScoreTrajectories(name, std::move(gt), std::move(est), settings, gt_name, est_name, outputs));
  CheckSomeRpe(result);
  return result;
}

nlohmann::json PairingJson(const ScoredTrajectory& s) {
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

nlohmann::json ToJson(const EvaluationResult& result, bool with_segments) {
  nlohmann::json j = {{"tool", "vo-bench"},
                      {"version", kToolVersion},
                      {"protocol", ToJson(*result.protocol)},
                      {"alignment", ToString(result.alignment.mode)},
                      {"privileged", IsPrivileged(result.alignment)}};
  nlohmann::json sequences = nlohmann::json::array();
  for (const ScoredTrajectory& s : result.sequences) {
    nlohmann::json row = ToJson(s.evaluation, with_segments);
    row["pairing"] = PairingJson(s);
    if (s.attribution) row["attribution"] = ToJson(*s.attribution);
    row["axes"] = {{"gt", ToString(result.gt_axes)}, {"estimate", ToString(result.est_axes)}};
    row["warnings"] = s.axes_warning.empty() ? nlohmann::json::array() : nlohmann::json::array({s.axes_warning});
    sequences.push_back(std::move(row));
  }
  j["sequences"] = std::move(sequences);
  j["aggregate"] = result.aggregate ? ToJson(*result.aggregate) : nlohmann::json(nullptr);
  if (result.aggregate_attribution) j["aggregate"]["attribution"] = ToJson(*result.aggregate_attribution);
  j["missing"] = result.missing;
  return j;
}

}  // namespace vo
