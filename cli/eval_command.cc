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
#include "metrics/drift_attribution.h"
#include "metrics/evaluation_json.h"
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
  std::string gt_times;
  double max_time_diff_s = 0.01;
  double time_offset_s = 0.0;
  bool with_segments = false;
  bool attribution = false;
  bool allow_missing = false;
  bool strict_stamps = false;
  std::string out;
};

struct ScoredPair {
  std::string name;
  std::string gt_path;
  std::string est_path;
  TrajectoryPair pairing;
  SequenceEvaluation evaluation;
  std::optional<SequenceDriftAttribution> attribution;  // --attribution
  // Lines dropped because they repeat the previous stamp (published TUM and
  // EuRoC files have a few); reported, never silent.
  std::vector<std::size_t> gt_dropped_lines;
  std::vector<std::size_t> est_dropped_lines;
};

TrajectoryFormat FormatOption(const std::string& name, const char* option) {
  const std::optional<TrajectoryFormat> format = ParseTrajectoryFormat(name);
  if (!format) throw InputError(std::string(option) + ": '" + name + "'; expected auto, kitti, tum or euroc");
  return *format;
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

ScoredPair Score(const std::string& name, const fs::path& gt_path, const fs::path& est_path, const EvalOptions& o,
                 const Protocol& protocol, Alignment alignment) {
  TrajectoryReadOptions read;
  read.duplicate_stamps = o.strict_stamps ? DuplicateStamps::kError : DuplicateStamps::kKeepFirst;
  read.format = FormatOption(o.gt_format, "--gt-format");
  TrajectoryReadInfo gt_info, est_info;
  Trajectory gt = ReadTrajectory(gt_path, read, &gt_info);
  if (!o.gt_times.empty()) {
    gt.t_ns = ReadKittiTimes(o.gt_times);
    if (gt.t_ns.size() != gt.size()) {
      throw InputError(o.gt_times + ": " + std::to_string(gt.t_ns.size()) + " stamps; expected one per pose of " +
                       gt_path.string() + " (" + std::to_string(gt.size()) + ")");
    }
  }
  read.format = FormatOption(o.est_format, "--est-format");
  const Trajectory est = ReadTrajectory(est_path, read, &est_info);
  PairingOptions pairing;
  pairing.max_time_difference_ns = static_cast<std::int64_t>(std::llround(o.max_time_diff_s * 1e9));
  pairing.estimate_time_offset_ns = static_cast<std::int64_t>(std::llround(o.time_offset_s * 1e9));
  ScoredPair scored;
  scored.name = name;
  scored.gt_path = gt_path.string();
  scored.est_path = est_path.string();
  scored.gt_dropped_lines = gt_info.dropped_duplicate_lines;
  scored.est_dropped_lines = est_info.dropped_duplicate_lines;
  scored.pairing = PairTrajectories(gt, est, pairing, gt_path.string(), est_path.string());
  try {
    scored.evaluation = EvaluateSequence(scored.pairing.gt, scored.pairing.est, protocol, alignment, name);
    if (o.attribution) {
      scored.attribution =
          AttributeSequenceDrift(scored.pairing.gt, scored.pairing.est, protocol, alignment, scored.evaluation);
    }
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
          {"matched", s.pairing.matched()},
          {"largest_gap_s", s.pairing.method == PairingMethod::kTimestamps
                                ? nlohmann::json(static_cast<double>(s.pairing.largest_gap_ns) * 1e-9)
                                : nlohmann::json(nullptr)},
          {"gt_dropped_duplicate_stamp_lines", s.gt_dropped_lines},
          {"estimate_dropped_duplicate_stamp_lines", s.est_dropped_lines}};
}

void PrintTable(std::FILE* out, const std::vector<ScoredPair>& scored, const DatasetEvaluation* aggregate,
                const Protocol& protocol, Alignment alignment, const std::vector<std::string>& missing) {
  TextTable table({"sequence", "frames", "matched", "segments", "t_err[%]", "r_err[deg/100m]", "ATE[m]", "s_err"});
  for (const ScoredPair& s : scored) {
    const SequenceEvaluation& e = s.evaluation;
    table.AddRow({s.name, std::to_string(s.pairing.gt_poses), std::to_string(s.pairing.matched()),
                  std::to_string(e.segments), FormatOptional(e.scores.t_err, 4), FormatOptional(e.scores.r_err, 4), FormatOptional(e.scores.ate, 4), FormatOptional(e.scores.s_err, 4)});
  }
  if (aggregate != nullptr) {
    table.AddSeparator();
    const std::string label =
        protocol.aggregation == Aggregation::kPooledSegments ? "pooled (devkit)" : "mean of sequences";
    table.AddRow({label, std::to_string(aggregate->frames), "", std::to_string(aggregate->segments),
                  FormatOptional(aggregate->scores.t_err, 4), FormatOptional(aggregate->scores.r_err, 4), FormatOptional(aggregate->scores.ate, 4),
                  FormatOptional(aggregate->scores.s_err, 4)});
  }
  std::fprintf(out, "%s", table.Render().c_str());
  std::fprintf(out, "protocol %s, alignment %s%s\n", protocol.Id().c_str(), ToString(alignment).c_str(),
               IsPrivileged(alignment) ? " (privileged: uses ground truth)" : "");
  if (aggregate != nullptr && protocol.aggregation == Aggregation::kPerSequenceMean &&
      aggregate->sequences_with_segments < aggregate->sequences) {
    std::fprintf(out, "t_err/r_err average the %zu of %zu sequences that have a segment of %g m or more\n",
                 aggregate->sequences_with_segments, aggregate->sequences, protocol.segments.lengths_m.front());
  }
  for (const ScoredPair& s : scored) {
    if (s.pairing.method == PairingMethod::kTimestamps) {
      std::fprintf(out, "%s: %zu of %zu estimate poses matched by timestamp, largest gap %.6f s\n", s.name.c_str(),
                   s.pairing.matched(), s.pairing.est_poses, static_cast<double>(s.pairing.largest_gap_ns) * 1e-9);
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
  app.add_option("--align", o.alignment, "alignment of the estimate: none, scale, per-frame-scale, se3, sim3")
      ->capture_default_str();
  app.add_option("--format", o.format, "output: table or json")->capture_default_str();
  app.add_option("--gt-format", o.gt_format, "GT file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--est-format", o.est_format, "estimate file format: auto, kitti, tum, euroc")->capture_default_str();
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
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;

  const Protocol* protocol = FindProtocol(o.protocol);
  if (protocol == nullptr) throw InputError("--protocol: '" + o.protocol + "'; expected zerovo or kitti");
  const std::optional<Alignment> alignment = ParseAlignment(o.alignment);
  if (!alignment) throw InputError("--align: '" + o.alignment + "'; expected none, scale, per-frame-scale, se3 or sim3");
  if (o.format != "table" && o.format != "json") throw InputError("--format: '" + o.format + "'; expected table or json");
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
      scored.push_back(Score(name, gt_path, est->second, o, *protocol, *alignment));
    }
    if (!missing.empty() && !o.allow_missing) {
      std::string list;
      for (const std::string& m : missing) list += (list.empty() ? "" : ", ") + m;
      throw InputError(o.paths[1] + ": no estimate for sequence(s) " + list +
                       "; a dataset score needs every sequence (or pass --allow-missing)");
    }
    if (scored.empty()) throw InputError(o.paths[1] + ": no estimate matches a GT sequence");
  } else {
    for (std::size_t i = 1; i < o.paths.size(); ++i) {
      scored.push_back(Score(fs::path(o.paths[i]).stem().string(), o.paths[0], o.paths[i], o, *protocol, *alignment));
    }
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
  if (o.format == "json") {
    nlohmann::json j = {{"tool", "vo-bench"}, {"version", kToolVersion}, {"protocol", ToJson(*protocol)},
                        {"alignment", ToString(*alignment)}, {"privileged", IsPrivileged(*alignment)}};
    nlohmann::json sequences = nlohmann::json::array();
    for (const ScoredPair& s : scored) {
      nlohmann::json row = ToJson(s.evaluation, o.with_segments);
      row["pairing"] = PairingJson(s);
      if (s.attribution) row["attribution"] = ToJson(*s.attribution);
      sequences.push_back(row);
    }
    j["sequences"] = sequences;
    j["aggregate"] = aggregate ? ToJson(*aggregate) : nlohmann::json(nullptr);
    if (aggregate_attribution) j["aggregate"]["attribution"] = ToJson(*aggregate_attribution);
    j["missing"] = missing;
    std::fprintf(out, "%s\n", j.dump(2).c_str());
  } else {
    PrintTable(out, scored, aggregate ? &*aggregate : nullptr, *protocol, *alignment, missing);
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
