#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "benchmark/backend.h"
#include "benchmark/method_manifest.h"
#include "benchmark/results_store.h"
#include "loaders/conditions/inferred_tags.h"
#include "loaders/loader.h"
#include "metrics/protocol.h"

namespace vo {

// What the backend is told about the camera (the paper's settings).
enum class IntrinsicsMode {
  kGroundTruth,  // the dataset's calibration
  kNone,         // nothing: the method estimates or does without
  kNoisy,        // calibration with Gaussian noise of a relative level on fx, fy, cx, cy
};

struct RunOptions {
  std::string dataset_kind = "auto";  // registry name, or auto-detect
  std::filesystem::path dataset_root;
  LoaderOptions loader_options;
  SequenceSelection selection;
  const Protocol* protocol = &ZeroVoProtocol();
  // The RPE stored with each sequence; nullopt: the protocol's (1 frame).
  std::optional<RpeOptions> rpe;
  IntrinsicsMode intrinsics = IntrinsicsMode::kGroundTruth;
  double intrinsics_noise = 0;  // relative sigma for kNoisy (0.1 = 10 %)
  std::uint32_t seed = 1;
  // Restart the backend every K frames and chain the snippets (0: never).
  // Snippet k begins at the last frame of snippet k-1 so the chain stays
  // continuous.
  std::size_t snippet_frames = 0;
  int jobs = 1;
  std::size_t shard_index = 0;  // this process scores sequences with index % count == index
  std::size_t shard_count = 1;
  bool resume = false;
  // Refuse, per sequence, what `vo-bench validate` calls an error
  // (ValidateLoadedSequence): the sequence is stored as failed with the
  // validator's first message instead of being scored. --no-validate: false.
  bool validate = true;
  std::filesystem::path predictions_dir;  // for predictions methods (or --predictions)
  // Image-derived condition tags (docs/conditions.md, "Cost"): kCached adds
  // the tags `vo-bench tag` cached for a sequence (a file read per sequence;
  // they also select with --tag); kCompute first tags the sequences the
  // cache lacks, and caches them; kOff neither. The dataset's own label of a
  // key comes first, so it is the one stored under that key; the inferred
  // shares are stored in the sequence metadata ("inferred_conditions").
  conditions::InferredTagsMode inferred_tags = conditions::InferredTagsMode::kCached;
  std::filesystem::path tag_cache_root;  // empty: the user cache folder
  // Progress output; the runner never writes to stdout/stderr itself. A
  // line per stored sequence (transient = false) and, every
  // progress_interval_s while sequences run, a live line (transient = true:
  // sequences done, frames/s, ETA) that a terminal overwrites in place.
  // Calls are serialised.
  std::function<void(const std::string& line, bool transient)> progress;
  double progress_interval_s = 0.5;  // 0: no live line
};

struct RunSummary {
  std::int64_t run_id = 0;
  std::size_t selected = 0;   // sequences in this shard
  std::size_t scored = 0;     // stored ok in this invocation
  std::size_t failed = 0;     // stored failed/timeout in this invocation
  std::size_t resumed = 0;    // already in the store, skipped
  std::size_t frames = 0;
  double elapsed_s = 0;
  bool interrupted = false;
};

// Creates a backend: one per worker thread, reused for its sequences and
// replaced after a failure; null for predictions. Called from worker threads.
using BackendFactory = std::function<std::unique_ptr<Backend>()>;

// Set by the command line's SIGINT handler: the runner stops between frames,
// keeps the sequences already stored and marks the run interrupted.
std::atomic<bool>& StopRequested();

// SequenceRecord::metadata key of the warning that the estimate moves along
// another axis than the ground truth (AxesMismatchWarning): likely a
// prediction file in other axes than its manifest says.
inline constexpr const char* kAxesWarningKey = "axes_warning";

// How the runner scores a method's output: metric translation as it is (no
// alignment beyond first-frame re-basing), up-to-scale translation with
// per-frame GT scale (privileged, the paper's grey rows).
Alignment ScoringAlignment(TranslationScale scale);

// What a run will work on, decided before the store is opened or the method
// started: the dataset opened and the selected sequences (all shards).
struct RunPlan {
  std::unique_ptr<DatasetLoader> loader;
  std::vector<SequenceInfo> selected;
};

// Opens the dataset and selects the sequences. Throws InputError for a bad
// dataset, shard or manifest, OptionError (exit 2) for a selection that
// selects nothing (SelectRequiredSequences), so a typo stores no run.
RunPlan PlanRun(const RunOptions& options, const MethodManifest& method);

// Runs `method` over every selected sequence, scores each under the protocol
// (metric output: no alignment; up-to-scale: per-frame GT scale, privileged)
// and stores it. A backend failure costs only that sequence. Throws
// InputError only for problems found before any work (dataset, manifest).
RunSummary RunBenchmark(const RunOptions& options, const MethodManifest& method, const BackendFactory& factory,
                        ResultsStore& store, RunPlan plan);
// PlanRun, then the above.
RunSummary RunBenchmark(const RunOptions& options, const MethodManifest& method, const BackendFactory& factory,
                        ResultsStore& store);

// The run record's shard: "i/n", or "" for a run that is not sharded (n = 1).
std::string ShardLabel(std::size_t index, std::size_t count);

// A stable key for "the same configuration" (resume and shard merging).
std::string RunConfigKey(const RunOptions& options, const MethodManifest& method);
// The same without the seed (--seed and a method option "seed"): equal for
// repeated trials of one configuration, which reports combine.
std::string RunTrialKey(const RunOptions& options, const MethodManifest& method);

}  // namespace vo
