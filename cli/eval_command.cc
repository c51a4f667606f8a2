#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/table.h"
#include "metrics/evaluation_json.h"
#include "metrics/evaluation_run.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "util/input_error.h"
#include "util/number_format.h"

namespace vo::cli {
namespace {

struct EvalOptions {
  std::vector<std::string> paths;
  std::string protocol = "zerovo";
  std::string alignment = "none";
  std::string format = "table";
  std::string gt_format = "auto";
  std::string est_format = "auto";
  bool with_segments = false;
  EvalInputOptions input;
  std::string out;
};

TrajectoryFormat FormatOption(const std::string& name, const char* option) {
  const std::optional<TrajectoryFormat> format = ParseTrajectoryFormat(name);
  if (!format) throw InputError(std::string(option) + ": '" + name + "'; expected auto, kitti, tum or euroc");
  return *format;
}

void PrintTable(std::FILE* out, const std::vector<ScoredTrajectory>& scored, const DatasetEvaluation* aggregate,
                const Protocol& protocol, Alignment alignment, const std::vector<std::string>& missing) {
  TextTable table({"sequence", "frames", "matched", "segments", "t_err[%]", "r_err[deg/100m]", "ATE[m]", "s_err"});
  for (const ScoredTrajectory& s : scored) {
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
  for (const ScoredTrajectory& s : scored) {
    if (s.pairing.method == PairingMethod::kTimestamps) {
      std::fprintf(out, "%s: %zu of %zu estimate poses matched by timestamp, largest gap %.6f s\n", s.name.c_str(),
                   s.pairing.matched(), s.pairing.est_poses, static_cast<double>(s.pairing.largest_gap_ns) * 1e-9);
    }
  }
  for (const ScoredTrajectory& s : scored) {
    for (const auto& [path, lines] : {std::pair{s.gt_path, s.gt_dropped_lines}, std::pair{s.est_path, s.est_dropped_lines}}) {
      if (lines.empty()) continue;
      std::fprintf(out, "%s: %zu line(s) repeat the previous timestamp and were skipped (first: line %zu)\n",
                   path.c_str(), lines.size(), lines.front());
    }
  }
  for (const std::string& m : missing) std::fprintf(out, "missing estimate: %s (not scored)\n", m.c_str());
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
  app.add_option("--gt-times", o.input.gt_times, "KITTI times.txt giving the GT file's stamps (to pair with TUM estimates)");
  app.add_option("--max-time-diff", o.input.max_time_diff_s, "timestamp association tolerance in seconds")
      ->capture_default_str();
  app.add_option("--time-offset", o.input.time_offset_s, "seconds added to estimate stamps before association")
      ->capture_default_str();
  app.add_flag("--segments", o.with_segments, "include every segment error in the JSON output");
  app.add_flag("--allow-missing", o.input.allow_missing,
               "directory form: score the sequences that have an estimate even if some have none");
  app.add_flag("--strict-stamps", o.input.strict_stamps,
               "reject files with a repeated timestamp instead of keeping its first pose");
  app.add_option("--out", o.out, "write the output to this file instead of standard output");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;

  const Protocol* protocol = FindProtocol(o.protocol);
  if (protocol == nullptr) throw InputError("--protocol: '" + o.protocol + "'; expected zerovo or kitti");
  const std::optional<Alignment> alignment = ParseAlignment(o.alignment);
  if (!alignment) throw InputError("--align: '" + o.alignment + "'; expected none, scale, per-frame-scale, se3 or sim3");
  if (o.format != "table" && o.format != "json") throw InputError("--format: '" + o.format + "'; expected table or json");
  o.input.gt_format = FormatOption(o.gt_format, "--gt-format");
  o.input.est_format = FormatOption(o.est_format, "--est-format");
  const EvaluationRun run = EvaluatePaths(o.paths, o.input, *protocol, *alignment);

  std::FILE* out = stdout;
  if (!o.out.empty()) {
    out = std::fopen(o.out.c_str(), "w");
    if (out == nullptr) throw InputError(o.out + ": cannot open for writing");
  }
  if (o.format == "json") {
    std::fprintf(out, "%s\n", ToJson(run, o.with_segments).dump(2).c_str());
  } else {
    PrintTable(out, run.sequences, run.aggregate ? &*run.aggregate : nullptr, *protocol, *alignment, run.missing);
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
