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
#include "cli/scoring_options.h"
#include "cli/table.h"
#include "benchmark/results_import.h"
#include "benchmark/results_store.h"
#include "metrics/axes.h"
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
  std::string format = "table";
  bool with_segments = false;
  bool allow_missing = false;
  std::string out;
  // Storing the results as a run (--db).
  std::string db, method, dataset;
  ScoringArguments scoring;
  PairingArguments pairing;
};

// Everything decided from the options once, before any file is read.
struct Settings {
  ScoringSettings scoring;
  PairingOptions pairing;
  Axes gt_axes = Axes::kRdf;
  Axes est_axes = Axes::kRdf;
};

struct ScoredPair {
  // The files and the pairing's counts; its trajectories are moved into the evaluation.
  PairedFiles files;
  std::size_t matched = 0;
  SequenceEvaluation evaluation;
  // The paired trajectories, kept only when the results go into a store.
  Trajectory stored_gt, stored_est;
  // The estimate moves along another axis than GT: likely other axes.
  std::string axes_warning;
};

// Unknown names and impossible values are usage errors (exit 2), named with
// the option and the value as typed.
Settings MakeSettings(const EvalOptions& o, const CLI::App& app) {
  Settings s;
  s.scoring = MakeScoringSettings(o.scoring, app);
  s.pairing = MakePairingOptions(o.pairing, app);
  s.gt_axes = AxesOption(o.pairing.gt_axes, "--gt-axes");
  s.est_axes = AxesOption(o.pairing.est_axes, "--est-axes");
  if (o.format != "table" && o.format != "json") throw OptionError("--format", o.format, ExpectedNames(o.format, {"table", "json"}));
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

ScoredPair Score(const std::string& name, const fs::path& gt_path, const fs::path& est_path, const EvalOptions& o,
                 const Settings& settings) {
  ScoredPair scored;
  scored.files = ReadAndPair(name, gt_path.string(), est_path.string(), o.pairing, settings.pairing);
  scored.matched = scored.files.pairing.matched();
  scored.axes_warning = AxesMismatchWarning(scored.files.pairing.gt, scored.files.pairing.est, settings.est_axes);
  if (!o.db.empty()) {
    scored.stored_gt = scored.files.pairing.gt;
    scored.stored_est = scored.files.pairing.est;
  }
  scored.evaluation = NamingFile(est_path.string(), [&] {
    return EvaluateSequence(std::move(scored.files.pairing.gt), std::move(scored.files.pairing.est),
                            *settings.scoring.protocol, settings.scoring.evaluation, name);
  });
  return scored;
}

nlohmann::json PairingJson(const ScoredPair& scored) {
  const TrajectoryPair& pairing = scored.files.pairing;
  return {{"gt", scored.files.gt_path},
          {"estimate", scored.files.est_path},
          {"method", ToString(pairing.method)},
          {"gt_poses", pairing.gt_poses},
          {"estimate_poses", pairing.est_poses},
          {"matched", scored.matched},
          {"largest_gap_s", pairing.method == PairingMethod::kTimestamps
                                ? nlohmann::json(static_cast<double>(pairing.largest_gap_ns) * 1e-9)
                                : nlohmann::json(nullptr)},
          {"largest_interpolation_gap_s",
           pairing.method == PairingMethod::kInterpolated
               ? nlohmann::json(static_cast<double>(pairing.largest_interpolation_gap_ns) * 1e-9)
               : nlohmann::json(nullptr)},
          {"max_interpolation_gap_s", pairing.method == PairingMethod::kInterpolated
                                          ? nlohmann::json(static_cast<double>(pairing.max_interpolation_gap_ns) * 1e-9)
                                          : nlohmann::json(nullptr)},
          {"not_interpolated", pairing.not_interpolated},
          {"cropped", pairing.cropped},
          {"gt_dropped_duplicate_stamp_lines", scored.files.gt_dropped_lines},
          {"estimate_dropped_duplicate_stamp_lines", scored.files.est_dropped_lines}};
}

void PrintTable(std::FILE* out, const std::vector<ScoredPair>& scored, const DatasetEvaluation* aggregate,
                const Protocol& protocol, Alignment alignment, bool privileged, const std::vector<std::string>& missing) {
  const std::vector<const MetricDefinition*>& metrics = SequenceTableMetrics();
  std::vector<std::string> header = {"sequence", "frames", "matched", "segments"};
  for (const MetricDefinition* m : metrics) header.push_back(MetricHeader(*m));
  TextTable table(header);
  const auto add_row = [&](std::vector<std::string> row, const Scores& scores) {
    for (const MetricDefinition* m : metrics) row.push_back(FormatOptional(scores.*(m->field), 4));
    table.AddRow(std::move(row));
  };
  for (const ScoredPair& s : scored) {
    const SequenceEvaluation& e = s.evaluation;
    add_row({s.files.name, std::to_string(s.files.pairing.gt_poses), std::to_string(s.matched),
             std::to_string(e.segments)},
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
  for (const ScoredPair& s : scored) {
    if (!s.evaluation.rpe.translation_m.defined()) {
      std::fprintf(out, "%s: no RPE pair at that delta (GT path %.1f m over %zu poses)\n", s.files.name.c_str(),
                   s.evaluation.gt_path_length_m, s.evaluation.frames);
    }
  }
  if (aggregate != nullptr && protocol.aggregation == Aggregation::kPerSequenceMean &&
      aggregate->sequences_with_segments < aggregate->sequences) {
    std::fprintf(out, "t_err/r_err average the %zu of %zu sequences that have a segment of %g m or more\n",
                 aggregate->sequences_with_segments, aggregate->sequences, protocol.segments.lengths_m.front());
  }
  for (const ScoredPair& s : scored) {
    if (s.files.pairing.method == PairingMethod::kTimestamps) {
      std::fprintf(out, "%s: %zu of %zu estimate poses matched by timestamp, largest gap %.6f s\n", s.files.name.c_str(),
                   s.matched + s.files.pairing.cropped, s.files.pairing.est_poses,
                   static_cast<double>(s.files.pairing.largest_gap_ns) * 1e-9);
    }
    if (s.files.pairing.method == PairingMethod::kInterpolated) {
      std::fprintf(out,
                   "%s: %zu of %zu estimate poses paired with GT interpolated at their stamps, largest GT interval "
                   "%.6f s (limit %.6f s)\n",
                   s.files.name.c_str(), s.matched + s.files.pairing.cropped, s.files.pairing.est_poses,
                   static_cast<double>(s.files.pairing.largest_interpolation_gap_ns) * 1e-9,
                   static_cast<double>(s.files.pairing.max_interpolation_gap_ns) * 1e-9);
    }
    if (s.files.pairing.cropped > 0) {
      std::fprintf(out, "%s: %zu pair(s) outside --t-start/--t-end left out, %zu kept\n", s.files.name.c_str(),
                   s.files.pairing.cropped, s.matched);
    }
  }
  for (const ScoredPair& s : scored) {
    for (const auto& [path, lines] : {std::pair{s.files.gt_path, s.files.gt_dropped_lines}, std::pair{s.files.est_path, s.files.est_dropped_lines}}) {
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
  AddScoringOptions(app, o.scoring);
  AddPairingOptions(app, o.pairing);
  app.add_option("--format", o.format, "output: table or json")->capture_default_str();
  app.add_flag("--segments", o.with_segments, "include every segment error in the JSON output");
  app.add_flag("--allow-missing", o.allow_missing,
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

  const Settings settings = MakeSettings(o, app);
  const Protocol* protocol = settings.scoring.protocol;
  const Alignment alignment = settings.scoring.evaluation.alignment.mode;
  const bool privileged = IsPrivileged(settings.scoring.evaluation.alignment);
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
                      "no RPE pair on any trajectory (" + DescribeRpeOptions(rpe) + "; " + extent +
                          "); expected a smaller delta or a looser --rpe-delta-tol");
  }

  std::optional<DatasetEvaluation> aggregate;
  if (directory_form) {
    std::vector<SequenceEvaluation> evaluations;
    for (const ScoredPair& s : scored) evaluations.push_back(s.evaluation);
    aggregate = AggregateDataset(evaluations, *protocol);
  }

  std::FILE* out = stdout;
  if (!o.out.empty()) {
    out = std::fopen(o.out.c_str(), "w");
    if (out == nullptr) throw InputError(o.out + ": cannot open for writing");
  }
  for (const ScoredPair& s : scored) {
    if (!s.axes_warning.empty()) std::fprintf(stderr, "vo-bench eval: warning: %s: %s\n", s.files.name.c_str(), s.axes_warning.c_str());
  }

  std::int64_t stored_run = 0;
  if (!o.db.empty()) {
    EvaluationRun run;
    run.method = o.method;
    run.dataset = o.dataset.empty() ? "trajectories" : o.dataset;
    run.protocol = protocol;
    run.source = fs::absolute(o.paths[0]).string() + " vs " + fs::absolute(o.paths[1]).string();
    run.options = {{"alignment", ToString(alignment)}, {"align_frames", o.scoring.align_frames},
                   {"gt_axes", ToString(settings.gt_axes)}, {"est_axes", ToString(settings.est_axes)},
                   {"align_origin", o.scoring.align_origin}, {"gt_times", o.pairing.gt_times},
                   {"interpolate_gt", o.pairing.interpolate_gt}, {"time_offset_s", o.pairing.time_offset_s}};
    std::vector<EvaluatedSequence> sequences;
    for (ScoredPair& s : scored) {
      // The file form's one row is the GT file's sequence.
      const std::string id = directory_form ? s.files.name : fs::path(o.paths[0]).stem().string();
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
      row["axes"] = {{"gt", ToString(settings.gt_axes)}, {"estimate", ToString(settings.est_axes)}};
      row["warnings"] = s.axes_warning.empty() ? nlohmann::json::array() : nlohmann::json::array({s.axes_warning});
      sequences.push_back(row);
    }
    j["sequences"] = sequences;
    j["aggregate"] = aggregate ? ToJson(*aggregate) : nlohmann::json(nullptr);
    j["missing"] = missing;
    std::fprintf(out, "%s\n", j.dump(2).c_str());
  } else {
    PrintTable(out, scored, aggregate ? &*aggregate : nullptr, *protocol, alignment, privileged, missing);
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
