#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "benchmark/results_store.h"

namespace vo {

enum class ImportFormat { kCsv, kJson, kZerovo };
std::optional<ImportFormat> ParseImportFormat(const std::string& name);  // csv, json, zerovo

// One per-sequence result read from a file; nullopt = undefined.
struct ImportedSequence {
  std::string dataset;
  std::string sequence;
  Scores scores;  // the four headline metrics; s_err_printed is never imported
  nlohmann::json tags = nlohmann::json::object();
  std::optional<std::size_t> segments;  // when the file says (`vo-bench eval` output)
  std::string protocol;                 // the protocol id the file was scored under, when it says
  // Pose-error statistics (`vo-bench eval` output): their RMSEs are the
  // ape_rot / rpe_trans / rpe_rot scores.
  std::optional<ApeResult> ape;
  std::optional<RpeResult> rpe;
};

struct ImportOptions {
  std::string method;   // required
  std::string dataset;  // overrides the file's dataset (csv/json column, zerovo file name)
};

// Readers; throw InputError naming the file, the line or key, and what was
// expected. `method` checks a csv/json method column (empty or equal).
// Every value obeys the metric's range (MetricDefinition::max_value: errors
// >= 0, s_err in [0, 1], nothing beyond what positions within 1e9 m can give);
// a value outside it, nan or inf is refused with the metric and the bound.
//  csv:  header with sequence,t_err,r_err,ate,s_err and optionally method,
//        dataset and tag.KEY columns; an empty cell, null or n/a is undefined.
//  json: an array of objects with the same keys (null = undefined, "tags":
//        {key: value}); or {"rows": [...]}; or the output of `vo-bench eval
//        --format json` (its "sequences", with their protocol, alignment and
//        segment counts; the dataset from --dataset or the file's "dataset").
//  zerovo: {"000": {"<seq>": [t_err, r_err, ATE, s_err]}}; t_err 0 means no
//        segment: t_err and r_err undefined. PATH is a file or a folder of
//        per-dataset files; the file name gives the dataset.
std::vector<ImportedSequence> ReadImportCsv(const std::filesystem::path& file, const ImportOptions& options);
std::vector<ImportedSequence> ReadImportJson(const std::filesystem::path& file, const ImportOptions& options);
std::vector<ImportedSequence> ReadImportZerovo(const std::filesystem::path& path, const ImportOptions& options);

// The dataset a zerovo results file name stands for: KITTI -> kitti,
// NUSC_X -> nuscenes, ARGO2_Stereo -> argoverse2, GTA -> gta; else the stem.
std::string ZerovoDataset(const std::string& file_stem);

struct ImportSummary {
  std::vector<std::int64_t> run_ids;  // one run per dataset
  std::vector<std::string> datasets;
  std::size_t sequences = 0;
};

// Throws InputError for a sequence listed twice in a dataset or a dataset
// that mixes alignments; StoreImported calls it first.
void CheckImported(const std::vector<ImportedSequence>& sequences, const std::string& source);

// Stores the sequences as runs of method_kind "imported" (one per dataset,
// no trajectories or segments), finished.
ImportSummary StoreImported(ResultsStore& store, const std::vector<ImportedSequence>& sequences,
                            const ImportOptions& options, const std::string& format, const std::string& source);

// One trajectory file scored by `vo-bench eval`, as the store keeps it: the
// evaluation (scores, segment errors) and both trajectories as paired.
struct EvaluatedSequence {
  std::string sequence;
  SequenceEvaluation evaluation;
  Trajectory gt, estimate;
};

// What `vo-bench eval --db` records about the run.
struct EvaluationRun {
  std::string method;   // required
  std::string dataset;  // required
  const Protocol* protocol = nullptr;
  std::string source;   // the GT and estimate paths, for provenance
  nlohmann::json options = nlohmann::json::object();  // the eval options that change the numbers
};

// Stores the evaluations as one finished run of method_kind "eval" (with
// segment errors and trajectories, so reports aggregate under any protocol
// and plot them). Returns the run id. Throws InputError for a sequence listed
// twice or a missing method or dataset name.
std::int64_t StoreEvaluations(ResultsStore& store, const EvaluationRun& run,
                              const std::vector<EvaluatedSequence>& sequences);

}  // namespace vo
