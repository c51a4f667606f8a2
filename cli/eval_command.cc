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
#include "cli/scoring_options.h"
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
};

void PrintTable(std::FILE* out, const std::vector<ScoredTrajectory>& scored, const DatasetEvaluation* aggregate,
                const Protocol& protocol, Alignment alignment, bool privileged, const std::vector<std::string>& missing) {
  const std::vector<const MetricDefinition*>& metrics = SequenceTableMetrics();
  std::vector<std::string> header = {"sequence", "frames", "matched", "segments"};
  for (const MetricDefinition* m : metrics) header.push_back(MetricHeader(*m));
  TextTable table(header);
  const auto add_row = [&](std::vector<std::string> row, const Scores& scores) {
    for (const MetricDefinition* m : metrics) row.push_back(FormatOptional(scores.*(m->field), 4));
    table.AddRow(std::move(row));
  };
  for (const ScoredTrajectory& s : scored) {
    const SequenceEvaluation& e = s.evaluation;
    add_row({s.name, std::to_string(s.pairing.gt_poses), std::to_string(s.matched), std::to_string(e.segments)},
            e.scores);
  }
  if (aggregate != nullptr) {
    table.AddSeparator();
    const std::string label =
        protocol.aggregation == Aggregation::kPooledSegments ? "pooled (devkit)" : "mean of sequences";
    add_row({label, std::to_string(aggregate->frames), "", std::to_string(aggregate->segments)}, aggregate->scores);
  }
  std::fprintf(out, "%s", table.Render().c_str());
  std::fprintf(out, "protocol %s, alignment %s%s\n", protocol.Id().c_str(), ToString(alignment).c_str(),
               privileged ? " (privileged: uses ground truth)" : "");
  if (!scored.empty()) {
    std::fprintf(out, "APE and RPE: RMSE; RPE pairs %s\n", DescribeRpeOptions(scored.front().evaluation.rpe.options).c_str());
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
  EvalRequestOptions request;
  CLI::App app{"Score estimated trajectories against ground truth.\n"
               "  vo-bench eval GT EST [EST2 ...]     one GT file, one row per estimate\n"
               "  vo-bench eval GT_DIR EST_DIR        files matched by sequence name, plus the dataset aggregate",
               argv[0]};
  app.add_option("paths", o.paths, "GT file and estimate files, or GT and estimate directories")->required();
  request.AddScoring(app);
  request.AddPairing(app);
  app.add_option("--format", o.format, "output: table or json")->capture_default_str();
  app.add_flag("--segments", o.with_segments, "include every segment error in the JSON output");
  app.add_flag("--attribution", o.attribution,
               "drift attribution: the estimate recomposed with GT rotations, step lengths and headings, each scored "
               "under the protocol, and the share of ATE and t_err each part causes");
  app.add_flag("--allow-missing", request.request().allow_missing,
               "directory form: score the sequences that have an estimate even if some have none");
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

  const EvalRequest r = request.Request(app);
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
    run.options = {{"alignment", ToString(alignment)}, {"align_frames", r.align_frames.value_or(0)},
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
