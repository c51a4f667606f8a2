#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"

namespace vo {

// What `vo-bench eval` does with its inputs, shared by the command line and
// the Python module (`vobench.evaluate`): read the files, pair them, score
// each pair under one protocol and alignment, aggregate a directory pair, and
// the JSON document of `vo-bench eval --format json`.

// How trajectory files are read and paired (the options of `vo-bench eval`).
struct EvalInputOptions {
  TrajectoryFormat gt_format = TrajectoryFormat::kAuto;
  TrajectoryFormat est_format = TrajectoryFormat::kAuto;
  std::string gt_times;            // KITTI times.txt giving the GT file's stamps; empty: none
  double max_time_diff_s = 0.01;   // timestamp association tolerance
  double time_offset_s = 0.0;      // added to estimate stamps before association
  bool strict_stamps = false;      // refuse a repeated stamp instead of keeping its first pose
  bool allow_missing = false;      // directory form: score what has an estimate
};

// Tolerance and offset in integer nanoseconds, rounded.
PairingOptions ToPairingOptions(const EvalInputOptions& options);

// One GT/estimate pair, paired and scored.
struct ScoredTrajectory {
  std::string name;      // the sequence name (the estimate file's stem, or the caller's)
  std::string gt_path;   // file path, or the name an in-memory trajectory goes by
  std::string est_path;
  TrajectoryPair pairing;
  SequenceEvaluation evaluation;
  // Lines dropped because they repeat the previous stamp (published TUM and
  // EuRoC files have a few); reported, never silent.
  std::vector<std::size_t> gt_dropped_lines;
  std::vector<std::size_t> est_dropped_lines;
  // Filled only when asked for (the Python module's arrays).
  std::optional<ErrorSeries> series;
};

// Pairs and scores trajectories already in memory; gt_name/est_name stand in
// for the file paths in messages and in the pairing JSON. Taken by value so
// that a caller done with its trajectories moves them in. An InputError of the
// evaluation is re-thrown prefixed with est_name, as for files.
ScoredTrajectory ScoreTrajectories(const std::string& name, Trajectory gt, Trajectory est,
                                   const PairingOptions& pairing, const Protocol& protocol, Alignment alignment,
                                   const std::string& gt_name, const std::string& est_name, bool with_series = false);

// Reads both files as `options` says (the GT stamps from options.gt_times when
// given), then ScoreTrajectories. Throws InputError "FILE:LINE: ..." on bad input.
ScoredTrajectory ScoreTrajectoryFiles(const std::string& name, const std::filesystem::path& gt_path,
                                      const std::filesystem::path& est_path, const EvalInputOptions& options,
                                      const Protocol& protocol, Alignment alignment, bool with_series = false);

// Everything one `vo-bench eval` invocation computed.
struct EvaluationRun {
  const Protocol* protocol = nullptr;
  Alignment alignment = Alignment::kNone;
  std::vector<ScoredTrajectory> sequences;
  std::optional<DatasetEvaluation> aggregate;  // the directory form only
  std::vector<std::string> missing;            // GT sequences without an estimate (--allow-missing)
};

// `paths` as `vo-bench eval` takes them: GT EST [EST2 ...] (one row per
// estimate, named by its file stem), or GT_DIR EST_DIR (.txt/.csv/.tum/.kitti
// files matched by stem, plus the dataset aggregate). Every check and message
// of the command line: missing paths, a directory with the wrong partner, an
// estimate without GT, missing estimates without allow_missing.
EvaluationRun EvaluatePaths(const std::vector<std::string>& paths, const EvalInputOptions& options,
                            const Protocol& protocol, Alignment alignment, bool with_series = false);

// The "pairing" object of one row of `vo-bench eval --format json`.
nlohmann::json PairingJson(const ScoredTrajectory& scored);
// The whole `vo-bench eval --format json` document: tool, version, protocol,
// alignment, privileged, sequences (ToJson of each evaluation plus its
// pairing), aggregate (null without one) and missing.
nlohmann::json ToJson(const EvaluationRun& run, bool with_segments);

}  // namespace vo
