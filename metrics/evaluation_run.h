#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/axes.h"
#include "metrics/drift_attribution.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"

namespace vo {

// What `vo-bench eval` does with its inputs, shared by the command line and
// the Python module (`vobench.evaluate`), so that there is one eval path:
// the options checked once, the files read, paired, scored under one protocol
// and alignment, a directory pair aggregated, and the JSON document of
// `vo-bench eval --format json`. Storing the results (--db) and printing the
// table stay with the command line.

// The options of `vo-bench eval` that change what is read, paired or scored,
// as the user gave them (names as typed; unset optionals take the default or
// the protocol's value). Each field is the option without "--" and with '_'
// for '-' (the keyword of vobench.evaluate); seconds where the option takes
// seconds.
struct EvalRequest {
  std::string protocol = "zerovo";
  std::string align = "none";
  std::optional<std::size_t> align_frames;  // unset: all poses
  bool align_origin = false;
  std::string yaw_axis = "z";
  // RPE; each unset one keeps the protocol's value.
  std::optional<double> rpe_delta;
  std::optional<std::string> rpe_unit;
  std::optional<std::string> rpe_pairs;
  std::optional<std::string> rpe_pairs_from;
  std::optional<double> rpe_delta_tol;
  // Time handling.
  std::optional<double> t_start;
  std::optional<double> t_end;
  bool interpolate_gt = false;
  std::optional<double> max_interpolation_gap;
  double max_time_diff = 0.01;
  double time_offset = 0.0;
  // Files.
  std::string gt_format = "auto";
  std::string est_format = "auto";
  std::string gt_axes = "rdf";
  std::string est_axes = "rdf";
  std::string gt_times;  // KITTI times.txt giving the GT file's stamps; empty: none
  bool strict_stamps = false;
  bool allow_missing = false;
};

// Everything decided from an EvalRequest, before any file is read.
struct EvalSettings {
  const Protocol* protocol = nullptr;
  EvaluationOptions evaluation;
  PairingOptions pairing;
  TrajectoryReadOptions gt_read;
  TrajectoryReadOptions est_read;
  Axes gt_axes = Axes::kRdf;
  Axes est_axes = Axes::kRdf;
  std::string gt_times;
  bool allow_missing = false;
};

// Unknown names and impossible values are usage errors: OptionError naming
// the command-line option and the value as typed ("--align sim4: unknown
// alignment; expected ...; did you mean 'sim3'?"), before any work.
EvalSettings MakeEvalSettings(const EvalRequest& request);

// What a scoring keeps beyond the numbers.
struct ScoreOutputs {
  bool paired_trajectories = false;  // ScoredTrajectory::paired_gt/paired_est (a results store keeps them)
  bool series = false;               // ScoredTrajectory::series (the Python module's arrays)
  bool attribution = false;          // ScoredTrajectory::attribution, EvaluationResult::aggregate_attribution
};

// One GT/estimate pair, paired and scored.
struct ScoredTrajectory {
  std::string name;      // the sequence name (the estimate file's stem, or the caller's)
  std::string gt_path;   // file path, or the name an in-memory trajectory goes by
  std::string est_path;
  // The pairing's counts; its trajectories are moved into the evaluation.
  TrajectoryPair pairing;
  std::size_t matched = 0;
  SequenceEvaluation evaluation;
  // Lines dropped because they repeat the previous stamp (published TUM and
  // EuRoC files have a few); reported, never silent.
  std::vector<std::size_t> gt_dropped_lines;
  std::vector<std::size_t> est_dropped_lines;
  // The estimate moves along another axis than GT: likely other axes. "" when not.
  std::string axes_warning;
  // The paired trajectories in camera axes, with ScoreOutputs::paired_trajectories.
  Trajectory paired_gt, paired_est;
  // With ScoreOutputs::series.
  std::optional<ErrorSeries> series;
  // With ScoreOutputs::attribution (metrics/drift_attribution.h).
  std::optional<SequenceDriftAttribution> attribution;
};

// Pairs and scores trajectories already in memory (read in the settings'
// axes, converted to camera axes here); gt_name/est_name stand in for the
// file paths in messages and in the pairing JSON. Taken by value so that a
// caller done with its trajectories moves them in. An InputError of the
// evaluation is re-thrown prefixed with est_name, as for files.
ScoredTrajectory ScoreTrajectories(const std::string& name, Trajectory gt, Trajectory est,
                                   const EvalSettings& settings, const std::string& gt_name,
                                   const std::string& est_name, const ScoreOutputs& outputs = {});

// Reads both files as the settings say (the GT stamps from gt_times when
// given), then ScoreTrajectories. Throws InputError "FILE:LINE: ..." on bad input.
ScoredTrajectory ScoreTrajectoryFiles(const std::string& name, const std::filesystem::path& gt_path,
                                      const std::filesystem::path& est_path, const EvalSettings& settings,
                                      const ScoreOutputs& outputs = {});

// Everything one `vo-bench eval` invocation computed.
struct EvaluationResult {
  const Protocol* protocol = nullptr;
  AlignmentOptions alignment;
  Axes gt_axes = Axes::kRdf;
  Axes est_axes = Axes::kRdf;
  bool directory_form = false;
  std::vector<ScoredTrajectory> sequences;
  std::optional<DatasetEvaluation> aggregate;  // the directory form only
  std::optional<DatasetDriftAttribution> aggregate_attribution;  // the directory form with ScoreOutputs::attribution
  std::vector<std::string> missing;            // GT sequences without an estimate (allow_missing)
};

// `paths` as `vo-bench eval` takes them: GT EST [EST2 ...] (one row per
// estimate, named by its file stem), or GT_DIR EST_DIR (.txt/.csv/.tum/.kitti
// files matched by stem, plus the dataset aggregate). Every check and message
// of the command line: missing paths, a directory with the wrong partner, an
// estimate without GT, missing estimates without allow_missing, an RPE delta
// no trajectory reaches (OptionError --rpe-delta).
EvaluationResult EvaluatePaths(const std::vector<std::string>& paths, const EvalSettings& settings,
                               const ScoreOutputs& outputs = {});
// One pair already in memory (ScoreTrajectories), with the same RPE check.
EvaluationResult EvaluateTrajectories(const std::string& name, Trajectory gt, Trajectory est,
                                      const EvalSettings& settings, const std::string& gt_name,
                                      const std::string& est_name, const ScoreOutputs& outputs = {});

// The "pairing" object of one row of `vo-bench eval --format json`.
nlohmann::json PairingJson(const ScoredTrajectory& scored);
// The `vo-bench eval --format json` document: tool, version, protocol,
// alignment, privileged, sequences (ToJson of each evaluation plus its
// pairing, axes, warnings and, when computed, attribution), aggregate (null
// without one; its "attribution" when computed) and missing.
// The command line adds "dataset" and "stored_run" when it has them.
nlohmann::json ToJson(const EvaluationResult& result, bool with_segments);

}  // namespace vo
