#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "benchmark/backend_factory.h"
#include "benchmark/cluster/slurm.h"
#include "cli/arguments.h"
#include "cli/run_invocation.h"
#include "cli/scoring_options.h"
#include "cli/commands.h"
#include "cli/table.h"
#include "cli/third_party_log.h"
#include "benchmark/method_manifest.h"
#include "benchmark/results_store.h"
#include "benchmark/runner.h"
#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/synth/sample.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "metrics/scores.h"
#include "util/number_format.h"
#include "util/terminal_text.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t stop_signal = SIGINT;
int StopSignal() { return stop_signal; }

void OnInterrupt(int sig) {
  stop_signal = sig;
  StopRequested() = true;
  std::signal(sig, SIG_DFL);  // a second Ctrl-C ends the process at once
}

// `--dataset gta` without VO_BENCH_GTA_ROOT: the built-in rendered sample
// (`vo-bench synth` defaults) in VO_BENCH_SAMPLE_DIR, default ./vo-bench-sample,
// rendered first when it is not there. dataset.json is written last, so a
// folder without it is an interrupted render and is rendered again.
fs::path BuiltInGtaSample() {
  const char* env = std::getenv("VO_BENCH_SAMPLE_DIR");
  const fs::path dir = env != nullptr && *env != '\0' ? fs::path(env) : fs::path("vo-bench-sample");
  std::error_code ec;
  if (fs::is_regular_file(dir / "dataset.json", ec)) {
    if (ReadGtaDatasetManifest(dir).name != synth::kSynthDatasetName) {
      throw InputError((dir / "dataset.json").string() + ": not the built-in sample (name is not " +
                       synth::kSynthDatasetName + "); set VO_BENCH_GTA_ROOT to use it as a GTA dataset");
    }
    std::fprintf(stderr, "vo-bench run: VO_BENCH_GTA_ROOT is not set: using the built-in rendered sample in %s\n",
                 fs::absolute(dir).c_str());
    return dir;
  }
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec) && !fs::is_directory(dir / "clips", ec)) {
    throw InputError(dir.string() + ": exists and is not the built-in sample; set VO_BENCH_SAMPLE_DIR to another folder");
  }
  const synth::SynthOptions options;
  std::fprintf(stderr,
               "vo-bench run: VO_BENCH_GTA_ROOT is not set: rendering the built-in sample into %s "
               "(vo-bench synth defaults: %zu conditions x %d clips x %d frames at %dx%d)...\n",
               fs::absolute(dir).c_str(), synth::DefaultSampleConditions().size(), options.clips_per_condition,
               options.frames, options.width, options.height);
  const synth::SynthSummary summary = synth::WriteSynthDataset(dir, options);
  std::fprintf(stderr, "vo-bench run: rendered %zu clips, %zu frames in %.1f s on %d threads\n",
               summary.clip_ids.size(), summary.frames, summary.seconds, summary.threads);
  return dir;
}

// --dataset takes a path, or a registry name whose root comes from
// VO_BENCH_<NAME>_ROOT (e.g. VO_BENCH_KITTI_ROOT); for gta the built-in
// sample stands in when the variable is not set.
fs::path ResolveDataset(const std::string& dataset, std::string& kind) {
  const DatasetLocation location = LocateDataset(dataset, "--dataset");
  kind = location.kind;
  if (!location.root.empty()) return location.root;
  if (dataset == "gta") return BuiltInGtaSample();
  throw InputError("--dataset " + dataset + ": set " + location.variable + " to the dataset's folder, or pass the folder itself");
}

// --intrinsics: gt, none or noisy:LEVEL (a relative sigma).
void ParseIntrinsics(const std::string& text, RunOptions& options) {
  if (text == "gt") {
    options.intrinsics = IntrinsicsMode::kGroundTruth;
  } else if (text == "none") {
    options.intrinsics = IntrinsicsMode::kNone;
  } else if (text.rfind("noisy:", 0) == 0) {
    options.intrinsics = IntrinsicsMode::kNoisy;
    try {
      options.intrinsics_noise = std::stod(text.substr(6));
    } catch (const std::exception&) {
      throw InputError("--intrinsics " + text + ": expected noisy:LEVEL, e.g. noisy:0.1");
    }
    if (!(options.intrinsics_noise >= 0)) throw InputError("--intrinsics: the noise level must be >= 0");
  } else {
    throw InputError("--intrinsics " + text + ": expected gt, none or noisy:LEVEL");
  }
}

// --shard i/n.
void ParseShard(const std::string& text, RunOptions& options) {
  const std::size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    options.shard_index = std::stoul(text.substr(0, slash));
    options.shard_count = std::stoul(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw InputError("--shard " + text + ": expected i/n, e.g. 0/4");
  }
}

// --method-option KEY=VALUE over the manifest's options: numbers and
// booleans keep their JSON type, anything else is a string.
void ApplyMethodOptions(const std::vector<std::string>& texts, MethodManifest& method) {
  for (const std::string& text : texts) {
    const auto [key, value] = SplitKeyValue(text, "--method-option");
    nlohmann::json parsed = nlohmann::json::parse(value, nullptr, false);
    method.options[key] = parsed.is_discarded() || parsed.is_structured() || parsed.is_null() ? nlohmann::json(value) : parsed;
  }
}

// --predictions DIR turns any method into a predictions method; a
// predictions manifest names its folder relative to itself.
void ResolvePredictions(const std::string& predictions, MethodManifest& method, RunOptions& options) {
  options.predictions_dir = predictions;
  if (!predictions.empty()) {
    if (!fs::is_directory(predictions)) throw InputError("--predictions " + predictions + ": not a directory");
    method.kind = MethodKind::kPredictions;
  } else if (method.kind == MethodKind::kPredictions) {
    if (method.predictions.empty()) throw InputError("method " + method.name + " scores files: give --predictions DIR");
    options.predictions_dir = method.file.parent_path() / method.predictions;
  }
}

// On a terminal the live line is rewritten in place and the per-sequence
// lines scroll above it; in a log only the per-sequence lines appear.
std::function<void(const std::string&, bool)> TerminalProgress(bool tty, std::FILE* terminal) {
  return [tty, terminal](const std::string& raw, bool transient) {
    // Lines quote sequence ids and failure reasons: escaped before the
    // terminal sees them; the control sequence for the live line is ours.
    const std::string line = EscapeControlCharacters(raw);
    if (!tty) {
      if (!transient) std::fprintf(terminal, "%s\n", line.c_str());
      return;
    }
    std::fprintf(terminal, "\r\033[K%s%s", line.c_str(), transient ? "" : "\n");
    std::fflush(terminal);
  };
}

// The run's sequences as stored (resumed ones included), their mean under
// the protocol, and one line on the run (with how many lines the libraries
// printed into the run log, when they did).
void PrintRunSummary(ResultsStore& store, const RunSummary& summary, const MethodManifest& method,
                     const Protocol& protocol, const std::string& db, std::size_t third_party_lines,
                     const std::string& log) {
  std::vector<SequenceEvaluation> scored;
  std::vector<std::string> header = {"sequence", "status", "frames"};
  for (const MetricDefinition* m : SequenceTableMetrics()) header.push_back(MetricHeader(*m));
  TextTable table(header);
  auto add_row = [&table](std::vector<std::string> row, const Scores& scores) {
    for (const MetricDefinition* m : SequenceTableMetrics()) row.push_back(FormatOptional(scores.*(m->field), 4));
    table.AddRow(std::move(row));
  };
  for (const SequenceRecord& r : store.Sequences(summary.run_id)) {
    add_row({r.sequence_id, ToString(r.status), std::to_string(r.frames)}, r.scores);
    if (r.status == SequenceStatus::kOk) scored.push_back(ToEvaluation(r));
  }
  if (!scored.empty()) {
    const DatasetEvaluation d = AggregateDataset(scored, protocol);
    table.AddSeparator();
    add_row({"mean", std::to_string(scored.size()) + " ok", ""}, d.scores);
  }
  std::printf("%s", table.Render().c_str());
  const Alignment alignment = ScoringAlignment(method.translation);
  std::string third_party;
  if (third_party_lines > 0) {
    third_party = "; " + std::to_string(third_party_lines) + " third-party log line" +
                  (third_party_lines == 1 ? "" : "s") + " (Ceres, OpenCV, codecs) in " + fs::absolute(log).string();
  }
  std::printf("run %lld: %zu scored, %zu failed, %zu resumed of %zu selected in %.1f s%s; alignment %s%s; store %s%s\n",
              static_cast<long long>(summary.run_id), summary.scored, summary.failed, summary.resumed, summary.selected,
              summary.elapsed_s, summary.interrupted ? " (interrupted: --resume continues)" : "",
              ToString(alignment).c_str(), IsPrivileged(alignment) ? " (privileged)" : "", DescribeStoreLocation(db).c_str(),
              third_party.c_str());
}

}  // namespace

std::optional<int> ParseRunInvocation(int argc, char** argv, RunInvocation& out) {
  CLI::App app{"Run a VO method over every selected sequence of a dataset, score it and store the results.", argv[0]};
  std::string dataset, method_name, protocol_name = "zerovo", intrinsics, predictions;
  std::string inferred_tags = "cached", tag_cache;
  std::vector<std::string> splits, ids, tags, loader_options, method_options;
  bool no_validate = false;
  RunOptions& options = out.options;
  app.add_option("--dataset", dataset, "dataset folder, or a name (kitti, nuscenes, argoverse2, youtube, gta) with VO_BENCH_<NAME>_ROOT set; "
                 "gta without VO_BENCH_GTA_ROOT runs on the built-in rendered sample (VO_BENCH_SAMPLE_DIR, "
                 "default ./vo-bench-sample, rendered when missing)")->required();
  app.add_option("--method", method_name, "method manifest name (`vo-bench methods`) or path")->required();
  app.add_option("--db", out.db, "results store: a SQLite file, or a PostgreSQL URL postgresql://[user@]host[:port]/database "
                 "(password from PGPASSWORD or ~/.pgpass)")->capture_default_str();
  app.add_flag("--resume", options.resume,
               "continue the newest run with the same configuration in --db (a finished one has nothing left to do)");
  app.add_option("--protocol", protocol_name, "zerovo or kitti")->capture_default_str();
  app.add_option("--intrinsics", intrinsics,
                 "what the method is given: gt, none, or noisy:LEVEL (relative sigma); default from the manifest "
                 "(gt when it needs calibration, none when it estimates intrinsics itself or needs none)");
  AddCount(app, "--snippet", options.snippet_frames, "restart the method every K frames and chain the snippets (0: never)",
           0, std::size_t{1} << 40);
  app.add_option("--split", splits, "only sequences of these splits");
  app.add_option("--sequence", ids, "only these sequence ids");
  app.add_option("--tag", tags, "only sequences with tag KEY=VALUE (all must match)");
  app.add_option("--loader-option", loader_options, "loader option KEY=VALUE (camera=CAM_FRONT, ...)");
  app.add_option("--method-option", method_options,
                 "set or override an option of the method's manifest, KEY=VALUE (rotation_sigma=0.01, ...)");
  AddCount(app, "--jobs", options.jobs, "sequences in parallel", 1, MaxParallelJobs(), MaxParallelJobsReason());
  app.add_option("--shard", out.shard, "i/n: score only sequences with index % n == i");
  app.add_option("--predictions", predictions, "score trajectory files in DIR (one per sequence) instead of running");
  app.add_option("--seed", options.seed, "seed for noise models (and of the first trial)")->capture_default_str();
  AddCount(app, "--trials", out.trials,
           "run the configuration K times with seeds seed .. seed+K-1, each given to the method as its option seed; "
           "reports show mean +- std over the trials",
           1, 10000);
  EvalRequestOptions rpe;
  rpe.AddRpe(app);
  app.add_flag("--no-validate", no_validate,
               "score sequences that `vo-bench validate` calls an error (decreasing or repeated stamps, camera jumps, "
               "broken images, bad intrinsics) instead of storing them as failed with the validator's message");
  app.add_option("--log", out.log,
                 "run log: external methods' stderr and what the libraries print (Ceres, OpenCV, codecs), one line "
                 "per message (default: the store's name with .log; vo-bench.log for a PostgreSQL store)");
  app.add_option("--inferred-tags", inferred_tags,
                 "image-derived condition tags: cached (those `vo-bench tag` cached), compute (tag what the cache "
                 "lacks first: costs a pass over the images), off")
      ->capture_default_str();
  app.add_option("--tag-cache", tag_cache, "root of the tag cache (default $XDG_CACHE_HOME/vo-bench or ~/.cache/vo-bench)");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return exit;
  options.validate = !no_validate;
  options.inferred_tags = conditions::ParseInferredTagsMode(inferred_tags);
  options.tag_cache_root = tag_cache;

  out.method = FindMethodManifest(method_name);
  MethodManifest& method = out.method;
  if (intrinsics.empty()) intrinsics = method.intrinsics == IntrinsicsNeed::kGroundTruth ? "gt" : "none";
  out.intrinsics = intrinsics;
  ApplyMethodOptions(method_options, method);
  options.dataset_root = ResolveDataset(dataset, options.dataset_kind);
  options.protocol = FindProtocol(protocol_name);
  if (options.protocol == nullptr) {
    throw OptionError("--protocol", protocol_name, "unknown protocol; " + ExpectedNames(protocol_name, ProtocolNames()));
  }
  // The RPE options through the one eval path's checks (MakeEvalSettings).
  EvalRequest rpe_request = rpe.Request(app);
  rpe_request.protocol = options.protocol->Id();
  options.rpe = MakeEvalSettings(rpe_request).evaluation.rpe;
  if (out.trials > 1 && options.seed > std::numeric_limits<std::uint32_t>::max() - (out.trials - 1)) {
    throw OptionError("--trials", std::to_string(out.trials),
                      "with --seed " + std::to_string(options.seed) + " the last trial's seed would pass " +
                          std::to_string(std::numeric_limits<std::uint32_t>::max()) + "; expected a smaller --seed");
  }
  for (const std::string& m : method_options) {
    if (out.trials > 1 && SplitKeyValue(m, "--method-option").first == "seed") {
      throw OptionError("--trials", std::to_string(out.trials),
                        "sets the method option seed of each trial (--seed, --seed + 1, ...); expected no "
                        "--method-option seed=...");
    }
  }
  ParseIntrinsics(intrinsics, options);
  if (!out.shard.empty()) ParseShard(out.shard, options);
  options.selection.splits = splits;
  options.selection.ids = ids;
  for (const std::string& t : tags) options.selection.tags.push_back(SplitKeyValue(t, "--tag"));
  for (const std::string& l : loader_options) options.loader_options.insert(SplitKeyValue(l, "--loader-option"));
  ResolvePredictions(predictions, method, options);
  out.log_given = !out.log.empty();
  if (out.log.empty()) {
    out.log = IsStoreUrl(out.db) ? std::string("vo-bench.log") : fs::path(out.db).replace_extension(".log").string();
  }
  return std::nullopt;
}

namespace {
// One trial: the run of the configuration with the seed set (all of it for
// a run without --trials).
// The store is opened by the first trial once its selection is planned, so
// that a typo in --sequence or --tag creates no store.
int RunOneTrial(RunInvocation& run, std::optional<ResultsStore>& store);
}  // namespace

void ApplyTrialSeed(RunInvocation& run, std::size_t k, std::uint32_t base_seed) {
  run.options.seed = base_seed + static_cast<std::uint32_t>(k);
  if (run.trials > 1) run.method.options["seed"] = run.options.seed;
}

int RunRun(int argc, char** argv) {
  RunInvocation run;
  if (const std::optional<int> exit = ParseRunInvocation(argc, argv, run)) return *exit;
  RunOptions& options = run.options;
  const std::uint32_t base_seed = options.seed;
  std::optional<ResultsStore> store;
  int status = kExitOk;
  for (std::size_t k = 0; k < run.trials && status == kExitOk; ++k) {
    ApplyTrialSeed(run, k, base_seed);
    if (run.trials > 1) {
      std::fprintf(stderr, "vo-bench run: trial %zu of %zu, seed %u\n", k + 1, run.trials, options.seed);
    }
    status = RunOneTrial(run, store);
  }
  return status;
}

namespace {

int RunOneTrial(RunInvocation& run, std::optional<ResultsStore>& opened) {
  RunOptions& options = run.options;
  const MethodManifest& method = run.method;
  // The dataset and the selection first: a typo in --sequence or --tag
  // starts no method and creates no store (nor a log).
  RunPlan plan = PlanRun(options, method);
  // From here on, what the libraries print (glog from Ceres, OpenCV, the
  // image codecs) goes to the run log; vo-bench's own lines to `terminal`.
  ThirdPartyLog quiet(run.log);
  std::FILE* const terminal = quiet.terminal();
  // Fails here, before any work, if something the method needs is missing.
  BackendFactory factory;
  try {
    factory = MakeBackendFactory(method, run.log);
  } catch (const InputError& e) {
    if (run.trials <= 1) throw;
    throw OptionError("--trials", std::to_string(run.trials),
                      "each trial gives the method its seed as the option seed, which " + method.name +
                          " does not take (" + e.what() + ")");
  }

  if (!opened) opened.emplace(run.db);
  ResultsStore& store = *opened;
  const bool tty = isatty(STDERR_FILENO) != 0;
  options.progress = TerminalProgress(tty, terminal);
  std::signal(SIGINT, OnInterrupt);
  // A cluster's scheduler stops a task (scancel, time limit, preemption,
  // requeue) with SIGTERM before SIGKILL: the same clean stop as Ctrl-C.
  std::signal(SIGTERM, OnInterrupt);
  const bool logs = method.kind == MethodKind::kProcess;
  std::fprintf(terminal, "vo-bench run: %s on %s (%s), protocol %s, intrinsics %s, results in %s%s%s\n",
               EscapeControlCharacters(method.name).c_str(), EscapeControlCharacters(options.dataset_root.string()).c_str(),
               options.dataset_kind.c_str(), options.protocol->Id().c_str(), run.intrinsics.c_str(),
               EscapeControlCharacters(DescribeStoreLocation(run.db)).c_str(), logs ? ", log " : "",
               logs ? EscapeControlCharacters(fs::absolute(run.log).string()).c_str() : "");
  const RunSummary summary = RunBenchmark(options, method, factory, store, std::move(plan));
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (tty) std::fprintf(terminal, "\r\033[K");
  quiet.Stop();
  PrintRunSummary(store, summary, method, *options.protocol, run.db, quiet.lines(), run.log);
  std::printf("APE and RPE: RMSE; RPE pairs %s\n", DescribeRpeOptions(options.rpe.value_or(options.protocol->rpe)).c_str());
  return summary.interrupted ? 128 + StopSignal() : kExitOk;
}

}  // namespace

int RunMethods(int argc, char** argv) {
  CLI::App app{"List the method manifests vo-bench finds.", argv[0]};
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  TextTable table({"method", "kind", "translation", "intrinsics", "manifest"});
  for (const MethodManifest& m : ListMethodManifests()) {
    table.AddRow({m.name, ToString(m.kind), ToString(m.translation), ToString(m.intrinsics), m.file.string()});
  }
  std::printf("%s", table.Render().c_str());
  std::printf("searched: ");
  for (const fs::path& d : MethodSearchPath()) std::printf("%s ", d.c_str());
  std::printf("\n");
  return kExitOk;
}

int RunMerge(int argc, char** argv) {
  CLI::App app{"Merge result stores (e.g. one per shard) into one; with --submission, the shard stores of a "
               "`vo-bench submit` (what its merge job runs).",
               argv[0]};
  std::string out;
  std::vector<std::string> inputs;
  std::int64_t submission = 0;
  app.add_option("out", out, "the store to merge into: a SQLite file (created if absent) or a PostgreSQL URL")->required();
  app.add_option("inputs", inputs, "stores to copy from");
  app.add_option("--submission", submission,
                 "merge the shard stores of this submission of OUT and record which shards finished and which failed");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (submission == 0 && inputs.empty()) throw InputError("merge: expected the stores to merge, or --submission ID");
  if (submission != 0 && !inputs.empty()) {
    throw InputError("merge --submission: the submission names its shard stores; expected no other input");
  }
  for (const std::string& in : inputs) {
    // A directory or a FIFO is named as what it is by ResultsStore.
    std::error_code ec;
    if (!IsStoreUrl(in) && !fs::exists(in, ec)) throw InputError(DescribeStoreLocation(in) + ": no such results store");
  }
  ResultsStore store(out);
  if (submission != 0) {
    std::optional<SubmissionRecord> record;
    for (const SubmissionRecord& s : store.Submissions()) {
      if (s.id == submission) record = s;
    }
    if (!record) {
      throw InputError(store.description() + ": no submission " + std::to_string(submission) +
                       "; expected one that `vo-bench submit` recorded in this store (`vo-bench status --db ...`)");
    }
    const std::vector<ShardOutcome> outcomes = cluster::MergeSubmission(
        store, *record, [](const std::string& line) { std::printf("%s\n", line.c_str()); });
    std::size_t failed = 0;
    for (const ShardOutcome& o : outcomes) failed += o.state == "done" ? 0 : 1;
    std::printf("submission %lld: %zu of %zu shards done%s; merged into %s\n", static_cast<long long>(submission),
                outcomes.size() - failed, outcomes.size(),
                failed > 0 ? (", " + std::to_string(failed) + " failed: re-submit to resume them (" +
                              (fs::path(record->directory) / "submit.sh").string() + ")").c_str()
                           : "",
                store.description().c_str());
    return kExitOk;
  }
  for (const std::string& in : inputs) {
    MergeSummary summary;
    store.MergeFrom(in, &summary);
    std::printf("%s: %zu run(s) merged, %zu updated, %zu sequence(s) copied into %s\n",
                DescribeStoreLocation(in).c_str(), summary.runs_copied, summary.runs_updated, summary.sequences_copied,
                store.description().c_str());
  }
  return kExitOk;
}

}  // namespace vo::cli
