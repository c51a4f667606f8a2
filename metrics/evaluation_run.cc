#include "metrics/evaluation_run.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <system_error>
#include <utility>

#include "metrics/evaluation_json.h"
#include "util/input_error.h"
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

}  // namespace

PairingOptions ToPairingOptions(const EvalInputOptions& o) {
  PairingOptions pairing;
  pairing.max_time_difference_ns = static_cast<std::int64_t>(std::llround(o.max_time_diff_s * 1e9));
  pairing.estimate_time_offset_ns = static_cast<std::int64_t>(std::llround(o.time_offset_s * 1e9));
  return pairing;
}

ScoredTrajectory ScoreTrajectories(const std::string& name, Trajectory gt, Trajectory est,
                                   const PairingOptions& pairing, const Protocol& protocol, Alignment alignment,
                                   const std::string& gt_name, const std::string& est_name, bool with_series) {
  ScoredTrajectory scored;
  scored.name = name;
  scored.gt_path = gt_name;
  scored.est_path = est_name;
  scored.pairing = PairTrajectories(std::move(gt), std::move(est), pairing, gt_name, est_name);
  if (with_series) scored.series.emplace();
  try {
    scored.evaluation = EvaluateSequence(scored.pairing.gt, scored.pairing.est, protocol, alignment, name,
                                         scored.series ? &*scored.series : nullptr);
  } catch (const InputError& e) {
    throw InputError(est_name + ": " + e.what());
  }
  return scored;
}

ScoredTrajectory ScoreTrajectoryFiles(const std::string& name, const fs::path& gt_path, const fs::path& est_path,
                                      const EvalInputOptions& o, const Protocol& protocol, Alignment alignment,
                                      bool with_series) {
  TrajectoryReadOptions read;
  read.duplicate_stamps = o.strict_stamps ? DuplicateStamps::kError : DuplicateStamps::kKeepFirst;
  read.format = o.gt_format;
  TrajectoryReadInfo gt_info, est_info;
  Trajectory gt = ReadTrajectory(gt_path, read, &gt_info);
  if (!o.gt_times.empty()) {
    gt.t_ns = ReadKittiTimes(o.gt_times);
    if (gt.t_ns.size() != gt.size()) {
      throw InputError(o.gt_times + ": " + std::to_string(gt.t_ns.size()) + " stamps; expected one per pose of " +
                       gt_path.string() + " (" + std::to_string(gt.size()) + ")");
    }
  }
  read.format = o.est_format;
  Trajectory est = ReadTrajectory(est_path, read, &est_info);
  ScoredTrajectory scored = ScoreTrajectories(name, std::move(gt), std::move(est), ToPairingOptions(o), protocol, alignment,
                                              gt_path.string(), est_path.string(), with_series);
  scored.gt_dropped_lines = gt_info.dropped_duplicate_lines;
  scored.est_dropped_lines = est_info.dropped_duplicate_lines;
  return scored;
}

EvaluationRun EvaluatePaths(const std::vector<std::string>& paths, const EvalInputOptions& o, const Protocol& protocol,
                            Alignment alignment, bool with_series) {
  if (paths.size() < 2) throw InputError("expected GT and at least one estimate (files), or GT_DIR EST_DIR");
  for (const std::string& p : paths) {
    std::error_code ec;
    if (!fs::exists(p, ec)) throw InputError(p + ": no such file or directory");
  }
  EvaluationRun run;
  run.protocol = &protocol;
  run.alignment = alignment;
  const bool directory_form = fs::is_directory(paths[0]);
  if (!directory_form) {
    for (std::size_t i = 1; i < paths.size(); ++i) {
      run.sequences.push_back(ScoreTrajectoryFiles(fs::path(paths[i]).stem().string(), paths[0], paths[i], o,
                                                   protocol, alignment, with_series));
    }
    return run;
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
      run.missing.push_back(name);
      continue;
    }
    run.sequences.push_back(ScoreTrajectoryFiles(name, gt_path, est->second, o, protocol, alignment, with_series));
  }
  if (!run.missing.empty() && !o.allow_missing) {
    std::string list;
    for (const std::string& m : run.missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError(paths[1] + ": no estimate for sequence(s) " + list +
                     "; a dataset score needs every sequence (or pass --allow-missing)");
  }
  if (run.sequences.empty()) throw InputError(paths[1] + ": no estimate matches a GT sequence");
  std::vector<SequenceEvaluation> evaluations;
  evaluations.reserve(run.sequences.size());
  for (const ScoredTrajectory& s : run.sequences) evaluations.push_back(s.evaluation);
  run.aggregate = AggregateDataset(evaluations, protocol);
  return run;
}

nlohmann::json PairingJson(const ScoredTrajectory& s) {
  return {{"gt", s.gt_path},
          {"estimate", s.est_path},
          {"method", ToString(s.pairing.method)},
          {"gt_poses", s.pairing.gt_poses},
          {"estimate_poses", s.pairing.est_poses},
          {"matched", s.pairing.matched()},
          {"largest_gap_s", s.pairing.method == PairingMethod::kTimestamps
                                ? nlohmann::json(static_cast<double>(s.pairing.largest_gap_ns) * 1e-9)
                                : nlohmann::json(nullptr)},
          {"gt_dropped_duplicate_stamp_lines", s.gt_dropped_lines},
          {"estimate_dropped_duplicate_stamp_lines", s.est_dropped_lines}};
}

nlohmann::json ToJson(const EvaluationRun& run, bool with_segments) {
  nlohmann::json j = {{"tool", "vo-bench"},
                      {"version", kToolVersion},
                      {"protocol", ToJson(*run.protocol)},
                      {"alignment", ToString(run.alignment)},
                      {"privileged", IsPrivileged(run.alignment)}};
  nlohmann::json sequences = nlohmann::json::array();
  for (const ScoredTrajectory& s : run.sequences) {
    nlohmann::json row = ToJson(s.evaluation, with_segments);
    row["pairing"] = PairingJson(s);
    sequences.push_back(std::move(row));
  }
  j["sequences"] = std::move(sequences);
  j["aggregate"] = run.aggregate ? ToJson(*run.aggregate) : nlohmann::json(nullptr);
  j["missing"] = run.missing;
  return j;
}

}  // namespace vo
