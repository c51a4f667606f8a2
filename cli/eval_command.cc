#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/table.h"
#include "benchmark/results_import.h"
#include "benchmark/results_store.h"
#include "metrics/drift_attribution.h"
#include "metrics/evaluation_json.h"
#include "metrics/evaluation_run.h"
#include "metrics/protocol.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/number_format.h"
#include "util/output_file.h"
#include "util/terminal_text.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

// The command line's own options; the rest are vo::EvalRequest's.
struct EvalOptions {
  std::vector<std::string> paths;
  std::string format = "table";
  bool with_segments = false;
  bool attribution = false;
  std::string out;
  // Storing the results as a run (--db).
  std::string db, method, dataset;
  // Plain values for CLI11; moved into the request when given.
  std::size_t align_frames = 0;
  double rpe_delta = 1.0;
  std::string rpe_unit, rpe_pairs, rpe_pairs_from;
  double rpe_delta_tol = 0.1;
  double t_start_s = 0.0, t_end_s = 0.0;
  double max_interpolation_gap_s = 0.0;
};

std::optional<double> Rmse(const Statistics& s) {
  if (!s.defined()) return std::nullopt;
  return s.rmse;
}

void PrintTable(std::FILE* out, const std::vector<ScoredTrajectory>& scored, const DatasetEvaluation* aggregate,
                const Protocol& protocol, Alignment alignment, bool privileged, const std::vector<std::string>& missing) {
  TextTable table({"sequence", "frames", "matched", "segments", "t_err[%]", "r_err[deg/100m]", "ATE[m]", "s_err",
                   "RPE_t[m]", "RPE_r[deg]"});
  for (const ScoredTrajectory& s : scored) {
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
  for (const ScoredTrajectory& s : scored) {
    if (!s.evaluation.rpe.translation_m.defined()) {
      std::fprintf(out, "%s: no RPE pair at that delta (GT path %.1f m over %zu poses)\n", EscapeControlCharacters(s.name).c_str(),
                   s.evaluation.gt_path_length_m, s.evaluation.frames);
    }
  }
  if (aggregate != nullptr && protocol.aggregation == Aggregation::kPerSequenceMean &&
      aggregate->sequences_with_segments < aggregate->sequences) {
    std::fprintf(out, "t_err/r_err average the %zu of %zu sequences that have a segment of %g m or more\n",
                 aggregate->sequences_with_segments, aggregate->sequences, protocol.segments.lengths_m.front());
  }
  for (const ScoredTrajectory& s : scored) {
    if (s.pairing.method == PairingMethod::kTimestamps) {
      std::fprintf(out, "%s: %zu of %zu estimate poses matched by timestamp, largest gap %.6f s\n", EscapeControlCharacters(s.name).c_str(),
                   s.matched + s.pairing.cropped, s.pairing.est_poses,
                   static_cast<double>(s.pairing.largest_gap_ns) * 1e-9);
    }
    if (s.pairing.method == PairingMethod::kInterpolated) {
      std::fprintf(out,
                   "%s: %zu of %zu estimate poses paired with GT interpolated at their stamps, largest GT interval "
                   "%.6f s (limit %.6f s)\n",
                   EscapeControlCharacters(s.name).c_str(), s.matched + s.pairing.cropped, s.pairing.est_poses,
                   static_cast<double>(s.pairing.largest_interpolation_gap_ns) * 1e-9,
                   static_cast<double>(s.pairing.max_interpolation_gap_ns) * 1e-9);
    }
    if (s.pairing.cropped > 0) {
      std::fprintf(out, "%s: %zu pair(s) outside --t-start/--t-end left out, %zu kept\n", EscapeControlCharacters(s.name).c_str(),
                   s.pairing.cropped, s.matched);
    }
  }
  for (const ScoredTrajectory& s : scored) {
    for (const auto& [path, lines] : {std::pair{s.gt_path, s.gt_dropped_lines}, std::pair{s.est_path, s.est_dropped_lines}}) {
      if (lines.empty()) continue;
      std::fprintf(out, "%s: %zu line(s) repeat the previous timestamp and were skipped (first: line %zu)\n",
                   EscapeControlCharacters(path).c_str(), lines.size(), lines.front());
    }
  }
  for (const std::string& m : missing) {
    std::fprintf(out, "missing estimate: %s (not scored)\n", EscapeControlCharacters(m).c_str());
  }
}

// --attribution: what share of each sequence's ATE and t_err its rotations,
// step lengths and headings cause (metrics/drift_attribution.h).
void PrintAttribution(std::FILE* out, const std::vector<ScoredTrajectory>& scored,
                      const DatasetDriftAttribution* aggregate) {
  std::vector<std::string> header = {"sequence", "ATE[m]"};
  for (std::size_t k = 0; k < kDriftParts; ++k) header.push_back(ToString(static_cast<DriftPart>(k)));
  header.push_back("t_err[%]");
  for (std::size_t k = 0; k < kDriftParts; ++k) header.push_back(ToString(static_cast<DriftPart>(k)));
  TextTable table(header);
  auto row = [](const std::string& name, const DriftAttribution& ate, const DriftAttribution& t_err) {
    std::vector<std::string> cells = {EscapeControlCharacters(name)};
    for (const DriftAttribution* a : {&ate, &t_err}) {
      cells.push_back(FormatOptional(a->total(), 4));
      for (std::size_t k = 0; k < kDriftParts; ++k) {
        cells.push_back(a->shares[k] ? FormatOptional(100.0 * *a->shares[k], 1) + "%" : "n/a");
      }
    }
    return cells;
  };
  for (const ScoredTrajectory& s : scored) {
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
  EvalRequest r;
  CLI::App app{"Score estimated trajectories against ground truth.\n"
               "  vo-bench eval GT EST [EST2 ...]     one GT file, one row per estimate\n"
               "  vo-bench eval GT_DIR EST_DIR        files matched by sequence name, plus the dataset aggregate",
               argv[0]};
  app.add_option("paths", o.paths, "GT file and estimate files, or GT and estimate directories")->required();
  app.add_option("--protocol", r.protocol, "evaluation protocol: zerovo (paper, per-sequence means) or kitti (devkit, pooled)")
      ->capture_default_str();
  app.add_option("--align", r.align,
                 "alignment of the estimate: none, scale, scale-7dof, se3, sim3, posyaw, per-frame-scale")
      ->capture_default_str();
  app.add_option("--align-frames", o.align_frames, "estimate the alignment on the first N poses only (default: all)");
  app.add_flag("--align-origin", r.align_origin,
               "then move the estimate's first pose onto GT's (with --align none, scale or scale-7dof)");
  app.add_option("--yaw-axis", r.yaw_axis, "posyaw: the vertical axis, x, y or z (KITTI camera poses: y)")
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
  app.add_flag("--interpolate-gt", r.interpolate_gt,
               "pair each estimate stamp with GT interpolated on SE(3) instead of the nearest GT stamp");
  app.add_option("--max-interpolation-gap", o.max_interpolation_gap_s,
                 "--interpolate-gt: longest GT interval to interpolate across (s; default twice the median GT step)");
  app.add_option("--format", o.format, "output: table or json")->capture_default_str();
  app.add_option("--gt-format", r.gt_format, "GT file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--est-format", r.est_format, "estimate file format: auto, kitti, tum, euroc")->capture_default_str();
  app.add_option("--gt-axes", r.gt_axes,
                 "axes of the GT file: rdf (camera: x right, y down, z forward; KITTI), ned (TartanAir), flu, enu")
      ->capture_default_str();
  app.add_option("--est-axes", r.est_axes,
                 "axes of the estimate files: rdf, ned (TartanVO's output), flu or enu; converted to camera axes")
      ->capture_default_str();
  app.add_option("--gt-times", r.gt_times, "KITTI times.txt giving the GT file's stamps (to pair with TUM estimates)");
  app.add_option("--max-time-diff", r.max_time_diff, "timestamp association tolerance in seconds")
      ->capture_default_str();
  app.add_option("--time-offset", r.time_offset, "seconds added to estimate stamps before association")
      ->capture_default_str();
  app.add_flag("--segments", o.with_segments, "include every segment error in the JSON output");
  app.add_flag("--attribution", o.attribution,
               "drift attribution: the estimate recomposed with GT rotations, step lengths and headings, each scored "
               "under the protocol, and the share of ATE and t_err each part causes");
  app.add_flag("--allow-missing", r.allow_missing,
               "directory form: score the sequences that have an estimate even if some have none");
  app.add_flag("--strict-stamps", r.strict_stamps,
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

  if (app.count("--align-frames") > 0) r.align_frames = o.align_frames;
  if (app.count("--rpe-delta") > 0) r.rpe_delta = o.rpe_delta;
  if (app.count("--rpe-unit") > 0) r.rpe_unit = o.rpe_unit;
  if (app.count("--rpe-pairs") > 0) r.rpe_pairs = o.rpe_pairs;
  if (app.count("--rpe-pairs-from") > 0) r.rpe_pairs_from = o.rpe_pairs_from;
  if (app.count("--rpe-delta-tol") > 0) r.rpe_delta_tol = o.rpe_delta_tol;
  if (app.count("--t-start") > 0) r.t_start = o.t_start_s;
  if (app.count("--t-end") > 0) r.t_end = o.t_end_s;
  if (app.count("--max-interpolation-gap") > 0) r.max_interpolation_gap = o.max_interpolation_gap_s;
  const EvalSettings settings = MakeEvalSettings(r);
  if (o.format != "table" && o.format != "json") throw OptionError("--format", o.format, ExpectedNames(o.format, {"table", "json"}));
  // One GT file is one sequence: a store keeps one estimate of it per run.
  std::error_code ec;
  if (!o.db.empty() && o.paths.size() > 2 && !fs::is_directory(o.paths[0], ec)) {
    throw OptionError("--db", o.db,
                      "one GT file is one sequence, and a run holds one estimate of it; expected GT EST (one "
                      "estimate per eval --db), or GT_DIR EST_DIR");
  }
  ScoreOutputs outputs;
  outputs.paired_trajectories = !o.db.empty();
  outputs.attribution = o.attribution;
  EvaluationResult result = EvaluatePaths(o.paths, settings, outputs);
  const Protocol* protocol = settings.protocol;
  const Alignment alignment = settings.evaluation.alignment.mode;

  // --out is written whole or not at all (util/output_file.h).
  std::optional<AtomicFile> out_file;
  if (!o.out.empty()) out_file.emplace(o.out);
  std::FILE* out = out_file ? out_file->stream() : stdout;
  for (const ScoredTrajectory& s : result.sequences) {
    if (!s.axes_warning.empty()) {
      std::fprintf(stderr, "vo-bench eval: warning: %s: %s\n", EscapeControlCharacters(s.name).c_str(),
                   EscapeControlCharacters(s.axes_warning).c_str());
    }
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
                   {"align_origin", r.align_origin}, {"gt_times", r.gt_times},
                   {"interpolate_gt", r.interpolate_gt}, {"time_offset_s", r.time_offset}};
    std::vector<EvaluatedSequence> sequences;
    for (ScoredTrajectory& s : result.sequences) {
      // The file form's one row is the GT file's sequence.
      const std::string id = result.directory_form ? s.name : fs::path(o.paths[0]).stem().string();
      sequences.push_back({id, s.evaluation, std::move(s.paired_gt), std::move(s.paired_est)});
    }
    // A new store file appears only complete (ResultsStore::Write).
    ResultsStore::Write(o.db, [&](ResultsStore& store) { stored_run = StoreEvaluations(store, run, sequences); });
    std::fprintf(stderr, "vo-bench eval: stored as run %lld (%s on %s, %zu sequence(s)) in %s\n",
                 static_cast<long long>(stored_run), EscapeControlCharacters(run.method).c_str(),
                 EscapeControlCharacters(run.dataset).c_str(), sequences.size(),
                 EscapeControlCharacters(DescribeStoreLocation(o.db)).c_str());
  }

  if (o.format == "json") {
    nlohmann::json j = ToJson(result, o.with_segments);
    if (!o.dataset.empty()) j["dataset"] = o.dataset;
    if (stored_run != 0) j["stored_run"] = stored_run;
    std::fprintf(out, "%s\n", DumpFiniteJson(j, 2).c_str());
  } else {
    PrintTable(out, result.sequences, result.aggregate ? &*result.aggregate : nullptr, *protocol, alignment,
               IsPrivileged(settings.evaluation.alignment), result.missing);
    if (o.attribution) {
      PrintAttribution(out, result.sequences, result.aggregate_attribution ? &*result.aggregate_attribution : nullptr);
    }
  }
  if (out_file) out_file->Commit();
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
    std::printf("%s\n", DumpFiniteJson(all, 2).c_str());
    return kExitOk;
  }
  for (const Protocol* p : Protocols()) std::printf("%-12s %s\n", p->Id().c_str(), p->description.c_str());
  return kExitOk;
}

}  // namespace vo::cli
