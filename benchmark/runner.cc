#include "benchmark/runner.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <random>
#include <system_error>
#include <thread>

#include <opencv2/imgcodecs.hpp>

#include "benchmark/sequence_diagnostics.h"
#include "loaders/conditions/tag_cache.h"
#include "loaders/image_file.h"
#include "loaders/sequence_validation.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "metrics/axes.h"
#include "metrics/evaluation_json.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"
#include "util/utc_time.h"
#include "vo_bench/version.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::string HostName() {
  char buffer[256] = {};
  if (gethostname(buffer, sizeof buffer - 1) != 0) return "unknown";
  return buffer;
}

double FrameRate(const Sequence& s) {
  if (s.frames.size() < 2) return 0;
  const double span = static_cast<double>(s.frames.back().t_ns - s.frames.front().t_ns) * 1e-9;
  return span > 0 ? static_cast<double>(s.frames.size() - 1) / span : 0;
}

std::optional<Camera> CameraForBackend(const Sequence& s, const RunOptions& o, std::uint32_t seed) {
  if (o.intrinsics == IntrinsicsMode::kNone || !s.camera.has_intrinsics()) return std::nullopt;
  Camera c = s.camera;
  if (o.intrinsics == IntrinsicsMode::kNoisy) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0.0, o.intrinsics_noise);
    c.fx *= 1.0 + g(rng);
    c.fy *= 1.0 + g(rng);
    c.cx *= 1.0 + g(rng);
    c.cy *= 1.0 + g(rng);
    c.provenance = CameraProvenance::kEstimated;
  }
  return c;
}

// Decodes the next images on a second thread while the backend works, so
// decoding stays off the critical path; bounded to a few frames of memory.
class ImagePrefetcher {
 public:
  ImagePrefetcher(const Sequence& sequence, bool decode, std::size_t depth = 8)
      : sequence_(sequence), decode_(decode), depth_(depth), worker_([this] { Work(); }) {}
  ~ImagePrefetcher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    worker_.join();
  }
  // Frames in order; throws InputError for an image that cannot be decoded.
  FrameInput Next() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return !ready_.empty(); });
    Item item = std::move(ready_.front());
    ready_.pop_front();
    changed_.notify_all();
    if (!item.error.empty()) throw InputError(item.error);
    return std::move(item.frame);
  }

 private:
  struct Item {
    FrameInput frame;
    std::string error;
  };
  void Work() {
    for (const Frame& f : sequence_.frames) {
      Item item;
      item.frame.index = f.index;
      item.frame.t_ns = f.t_ns;
      item.frame.image_path = f.image_path;
      if (decode_ && !f.image_path.empty()) {
        try {
          item.frame.image = DecodeImageFile(f.image_path, cv::IMREAD_UNCHANGED);
        } catch (const InputError& e) {
          item.error = e.what();
        }
      }
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return stop_ || ready_.size() < depth_; });
      if (stop_) return;
      ready_.push_back(std::move(item));
      changed_.notify_all();
    }
  }
  const Sequence& sequence_;
  const bool decode_;
  const std::size_t depth_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> ready_;
  bool stop_ = false;
  std::thread worker_;
};

void CheckPose(const Rigid3d& pose, std::int64_t frame) {
  if (!pose.rotation.allFinite() || !pose.translation.allFinite()) {
    throw BackendError(BackendFailure::kInvalidPose, "frame " + std::to_string(frame) + ": pose is not finite");
  }
  for (int k = 0; k < 3; ++k) {
    const std::string why = PositionViolation(pose.translation[k]);
    if (!why.empty()) {
      throw BackendError(BackendFailure::kInvalidPose, "frame " + std::to_string(frame) + ": translation: " + why);
    }
  }
  if (!IsRotation(pose.rotation, kRotationTolerance)) {
    throw BackendError(BackendFailure::kInvalidPose,
                       "frame " + std::to_string(frame) + ": rotation is not a rotation (|R^T R - I| = " +
                           std::to_string(OrthonormalityError(pose.rotation)) + ")");
  }
}

// Runs the backend over a sequence (restarting every K frames in snippet
// mode) and returns the relative poses T_(i-1,i), one per frame after the first.
std::vector<Rigid3d> RunBackend(Backend& backend, const Sequence& sequence, const RunOptions& o,
                                const MethodManifest& method, std::uint32_t seed,
                                std::atomic<std::size_t>& frames_done) {
  SequenceBegin begin;
  begin.sequence_id = sequence.id;
  begin.width = sequence.camera.width;
  begin.height = sequence.camera.height;
  begin.rate_hz = FrameRate(sequence);
  begin.camera = CameraForBackend(sequence, o, seed);
  begin.camera_height = sequence.camera_height;
  if (method.kind == MethodKind::kBuiltin) begin.sequence = &sequence;

  const bool decode = method.images == ImageDelivery::kDecoded;
  ImagePrefetcher prefetch(sequence, decode);
  std::vector<Rigid3d> relative;
  relative.reserve(sequence.frames.size());
  const auto start = Clock::now();
  FrameInput previous;
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    if (StopRequested()) throw BackendError(BackendFailure::kError, "interrupted");
    FrameInput frame = prefetch.Next();
    const bool restart = o.snippet_frames > 0 && i > 0 && i % o.snippet_frames == 0;
    if (i == 0 || restart) {
      if (restart) {
        backend.EndSequence();
        backend.BeginSequence(begin);
        // The new snippet starts from the previous frame, so its first
        // answer is the motion into this frame.
        if (backend.ProcessFrame(previous)) {
          throw BackendError(BackendFailure::kProtocol, "answered a pose for the first frame of a snippet");
        }
      } else {
        backend.BeginSequence(begin);
      }
    }
    const std::optional<Rigid3d> pose = backend.ProcessFrame(frame);
    if (i == 0) {
      if (pose) throw BackendError(BackendFailure::kProtocol, "answered a pose for the first frame");
    } else {
      if (!pose) throw BackendError(BackendFailure::kProtocol, "no pose for frame " + std::to_string(frame.index));
      CheckPose(*pose, frame.index);
      relative.push_back(*pose);
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (elapsed > method.sequence_timeout_s) {
      throw BackendError(BackendFailure::kTimeout, "sequence took longer than " +
                                                       std::to_string(method.sequence_timeout_s) + " s");
    }
    previous = std::move(frame);
    frames_done.fetch_add(1, std::memory_order_relaxed);
  }
  backend.EndSequence();
  return relative;
}

std::string SafeFileName(const std::string& id) {
  std::string out = id;
  for (char& c : out) {
    if (c == '/' || c == '\\' || c == '\0') c = '_';
  }
  return out;
}

// A method's own trajectory file for the sequence, in vo-bench's terms: the
// manifest's `stamps` says whether a stamped file counts seconds (paired by
// time) or frames (paired by frame index), its `axes` which axes the poses
// use (converted to rdf, both body and world frames: metrics/axes.h).
Trajectory ReadPrediction(const fs::path& dir, const Sequence& sequence, const MethodManifest& method) {
  for (const char* ext : {".txt", ".csv", ".tum", ".kitti"}) {
    const fs::path file = dir / (SafeFileName(sequence.id) + ext);
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      TrajectoryReadOptions read;
      read.duplicate_stamps = DuplicateStamps::kKeepFirst;
      Trajectory trajectory = ReadTrajectory(file, read);
      if (method.prediction_stamps == PredictionStamps::kFrameIndex && trajectory.has_stamps()) {
        for (std::size_t i = 0; i < trajectory.size(); ++i) {
          const std::int64_t t = trajectory.t_ns[i];
          if (t < 0 || t % 1'000'000'000 != 0) {
            throw InputError(file.string() + ": pose " + std::to_string(i + 1) + " has stamp " +
                             FormatNanosecondsAsSeconds(t) + "; expected a frame index (method " + method.name +
                             " says \"stamps\": \"frame_index\")");
          }
          trajectory.frame_ids.push_back(t / 1'000'000'000);
        }
        trajectory.t_ns.clear();
      }
      return ChangeAxes(trajectory, method.prediction_axes, Axes::kRdf);
    }
  }
  throw BackendError(BackendFailure::kError,
                     "no prediction file " + (dir / (SafeFileName(sequence.id) + ".txt")).string());
}

std::string Duration(double seconds) {
  char buffer[32];
  const long s = std::lround(std::max(0.0, seconds));
  if (s >= 3600) {
    std::snprintf(buffer, sizeof buffer, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buffer, sizeof buffer, "%ldm%02lds", s / 60, s % 60);
  } else {
    std::snprintf(buffer, sizeof buffer, "%lds", s);
  }
  return buffer;
}

// The live line: sequences done, frames/s over the run, ETA. The ETA comes
// from frames when the loader knows every sequence's length, else from
// sequences.
std::string LiveProgressLine(std::size_t finished, std::size_t total, std::size_t frames, std::size_t total_frames,
                             double elapsed_s) {
  const double fps = elapsed_s > 0 ? static_cast<double>(frames) / elapsed_s : 0;
  std::string eta = "?";
  if (total_frames > 0 && fps > 0) {
    eta = Duration(static_cast<double>(total_frames > frames ? total_frames - frames : 0) / fps);
  } else if (finished > 0) {
    eta = Duration(elapsed_s / static_cast<double>(finished) * static_cast<double>(total - finished));
  }
  char line[160];
  std::snprintf(line, sizeof line, "[%zu/%zu sequences] %zu frames, %.1f frames/s, ETA %s", finished, total, frames,
                fps, eta.c_str());
  return line;
}

nlohmann::json TagsJson(const Sequence& s) {
  nlohmann::json tags = nlohmann::json::object();
  for (const ConditionTag& t : s.tags) {
    if (!tags.contains(t.key)) tags[t.key] = t.value;
  }
  return tags;
}

std::string IntrinsicsText(const RunOptions& o) {
  switch (o.intrinsics) {
    case IntrinsicsMode::kGroundTruth: return "gt";
    case IntrinsicsMode::kNone: return "none";
    case IntrinsicsMode::kNoisy: return "noisy:" + std::to_string(o.intrinsics_noise);
  }
  return "gt";
}

RunRecord MakeRunRecord(const RunOptions& o, const MethodManifest& method, const std::string& dataset,
                        std::size_t selected) {
  RunRecord run;
  run.method = method.name;
  run.method_kind = ToString(method.kind);
  run.translation_scale = ToString(method.translation);
  run.dataset = dataset;
  run.dataset_root = fs::absolute(o.dataset_root).string();
  run.protocol = o.protocol->Id();
  run.alignment = ToString(ScoringAlignment(method.translation));
  run.intrinsics = IntrinsicsText(o);
  run.options = {{"snippet_frames", o.snippet_frames}, {"seed", o.seed}, {"loader_options", o.loader_options},
                 {"method_options", method.options}, {"jobs", o.jobs},
                 {"inferred_tags", conditions::ToString(o.inferred_tags)},
                 {"selected", selected}};  // sequences this run (shard) sets out to score
  if (!o.predictions_dir.empty()) run.options["predictions"] = fs::absolute(o.predictions_dir).string();
  if (o.rpe) run.options["rpe"] = ToJson(*o.rpe);
  run.config_key = RunConfigKey(o, method);
  run.trial_key = RunTrialKey(o, method);
  run.shard = ShardLabel(o.shard_index, o.shard_count);
  run.tool_version = kToolVersion;
  run.host = HostName();
  run.started_at = UtcTimestamp();
  return run;
}

// What `vo-bench validate` calls an error is not scored: a sequence with
// decreasing stamps, a camera jump or a truncated image gives numbers that
// mean nothing. Throws InputError with the validator's first error (and how
// many more) so that the sequence is stored as failed, saying why.
void RefuseInvalid(const DatasetLoader& loader, const Sequence& sequence) {
  SequenceValidationOptions options;
  // The run decodes every image it needs itself; the validator reads every
  // header and decodes only the first and the last.
  options.decode_every = 0;
  const ValidationReport report = ValidateLoadedSequence(loader, sequence, options);
  const std::size_t errors = report.errors();
  if (errors == 0) return;
  const auto first = std::find_if(report.issues.begin(), report.issues.end(),
                                  [](const ValidationIssue& i) { return i.severity == IssueSeverity::kError; });
  throw InputError("validate: " + IssueText(*first) +
                   (errors > 1 ? " (and " + std::to_string(errors - 1) + " more errors)" : "") +
                   "; `vo-bench validate` lists them, --no-validate scores the sequence anyway");
}

std::filesystem::path TagCache(const RunOptions& o, const DatasetLoader& loader) {
  return conditions::TagCacheDir(o.tag_cache_root, loader.name(), o.dataset_root, o.loader_options);
}

// The inferred tags of a sequence, after its own; returns its frame tags
// (empty without conditions). An unreadable cache entry costs the sequence
// its inferred tags, not its score.
FrameTags AttachInferredTags(const RunOptions& o, const DatasetLoader& loader, Sequence& sequence) {
  if (o.inferred_tags == conditions::InferredTagsMode::kOff) return {};
  try {
    if (const auto c = conditions::ConditionsFor(sequence, o.inferred_tags, TagCache(o, loader))) {
      conditions::AddInferredTags(sequence, *c);
      return conditions::ToFrameTags(*c);
    }
  } catch (const InputError& e) {
    sequence.metadata["inferred_conditions_error"] = e.what();
  }
  return {};
}

// Listing: the cached tags, so that --tag selects on them too.
void AttachCachedTags(const RunOptions& o, const DatasetLoader& loader, std::vector<SequenceInfo>& infos) {
  if (o.inferred_tags == conditions::InferredTagsMode::kOff) return;
  const std::filesystem::path dir = TagCache(o, loader);
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return;
  for (SequenceInfo& info : infos) {
    try {
      const std::optional<conditions::SequenceConditions> c = conditions::ReadTagCache(dir, info.id);
      if (c && (info.frames == 0 || info.frames == c->frames.size())) conditions::AddInferredTags(info, *c);
    } catch (const InputError&) {
      // Reported where the sequence is loaded; listing goes on.
    }
  }
}

// The drift attribution, the worst spans and their thumbnails of a scored
// sequence. A failure here is noted in the metadata; the score stands.
void AddDiagnostics(const Protocol& protocol, Alignment alignment, const Sequence& sequence, const Trajectory& gt,
                    const TrajectoryPair& pair, const SequenceEvaluation& scored, SequenceDiagnostics& diagnostics,
                    nlohmann::json& metadata) {
  try {
    SequenceDiagnostics d = ComputeDiagnostics(pair, scored, protocol, alignment, RowFrames(gt, pair));
    diagnostics.attribution = std::move(d.attribution);
    diagnostics.worst_spans = std::move(d.worst_spans);
    diagnostics.thumbnails = SpanThumbnails(sequence, diagnostics.worst_spans);
  } catch (const InputError& e) {
    metadata["diagnostics_error"] = e.what();
  }
}

// One sequence's outcome: what the store keeps of it.
struct ScoredSequence {
  SequenceRecord record;
  std::vector<SegmentError> segments;
  Trajectory gt, estimate;
  SequenceDiagnostics diagnostics;
  bool interrupted = false;  // stopped in flight: not stored, --resume redoes it
};

// Loads, runs and scores one sequence. A failure of the backend or of the
// sequence's input becomes the record's status and reason (the run goes on);
// `backend` is reset after any failure so that the next sequence starts a
// fresh one.
ScoredSequence ScoreSequence(const RunOptions& o, const MethodManifest& method, const BackendFactory& factory,
                             const DatasetLoader& loader, const SequenceInfo& info, std::int64_t run_id,
                             std::unique_ptr<Backend>& backend, std::atomic<std::size_t>& frames_done) {
  const Alignment alignment = ScoringAlignment(method.translation);
  ScoredSequence out;
  SequenceRecord& record = out.record;
  record.run_id = run_id;
  record.sequence_id = info.id;
  record.alignment = ToString(alignment);
  record.privileged = IsPrivileged(alignment);
  auto t0 = Clock::now();
  try {
    Sequence sequence = loader.LoadSequence(info.id);
    // Tagging (--inferred-tags compute) is not the method's time.
    const auto tagging = Clock::now();
    out.diagnostics.frame_tags = AttachInferredTags(o, loader, sequence);
    t0 += Clock::now() - tagging;
    record.frames = sequence.frames.size();
    record.tags = TagsJson(sequence);
    record.metadata = sequence.metadata;
    // Nothing to run a method on: failed, with the loader's reason, never a row of n/a.
    if (sequence.frames.empty()) throw InputError("0 frames: " + NoFramesReason(sequence));
    if (sequence.frames.size() < 2) throw InputError("1 frame; a trajectory needs at least 2");
    if (o.validate) RefuseInvalid(loader, sequence);
    const std::uint32_t seed = o.seed + static_cast<std::uint32_t>(std::hash<std::string>{}(info.id) & 0xffff);
    if (method.kind == MethodKind::kPredictions) {
      out.estimate = ReadPrediction(o.predictions_dir, sequence, method);
    } else {
      if (!backend) backend = factory();
      out.estimate = ChainRelativePoses(RunBackend(*backend, sequence, o, method, seed, frames_done));
      for (const Frame& f : sequence.frames) {
        out.estimate.t_ns.push_back(f.t_ns);
        out.estimate.frame_ids.push_back(f.index);
      }
    }
    if (sequence.has_gt) {
      out.gt = sequence.GroundTruth();
      const TrajectoryPair pair = PairForScoring(out.gt, out.estimate, info.id);
      const std::string axes = AxesMismatchWarning(
          pair.gt, pair.est, method.kind == MethodKind::kPredictions ? method.prediction_axes : Axes::kRdf);
      if (!axes.empty()) record.metadata[kAxesWarningKey] = axes;
      EvaluationOptions evaluation;
      evaluation.alignment.mode = alignment;
      evaluation.rpe = o.rpe;
      const SequenceEvaluation e = EvaluateSequence(pair.gt, pair.est, *o.protocol, evaluation, info.id);
      record.scores = e.scores;
      record.ape = e.ape;
      record.rpe = e.rpe;
      record.segments = e.segments;
      out.segments = e.segment_errors;
      // Diagnosing is not the method's time either, and never costs the score.
      const auto diagnosing = Clock::now();
      AddDiagnostics(*o.protocol, alignment, sequence, out.gt, pair, e, out.diagnostics, record.metadata);
      t0 += Clock::now() - diagnosing;
    }
  } catch (const BackendError& e) {
    backend.reset();
    out.interrupted = StopRequested();
    record.status = e.kind() == BackendFailure::kTimeout ? SequenceStatus::kTimeout : SequenceStatus::kFailed;
    record.reason = ToString(e.kind()) + ": " + e.what();
  } catch (const InputError& e) {
    backend.reset();
    record.status = SequenceStatus::kFailed;
    record.reason = std::string("input: ") + e.what();
  } catch (const std::exception& e) {
    backend.reset();
    record.status = SequenceStatus::kFailed;
    record.reason = std::string("error: ") + e.what();
  }
  record.elapsed_s = std::chrono::duration<double>(Clock::now() - t0).count();
  record.frames_per_s = record.elapsed_s > 0 ? static_cast<double>(record.frames) / record.elapsed_s : 0;
  return out;
}

// The line printed when a sequence is stored.
std::string StoredSequenceLine(const SequenceRecord& record, std::size_t finished, std::size_t total, double eta_s) {
  char line[512];
  if (record.status == SequenceStatus::kOk) {
    const auto with_unit = [](const std::optional<double>& v, const char* unit) {
      return v ? std::to_string(*v) + unit : std::string("n/a");
    };
    std::snprintf(line, sizeof line, "[%zu/%zu] %s: %zu frames, %.1f frames/s, ATE %s, t_err %s  (ETA %.0f s)", finished,
                  total, record.sequence_id.c_str(), record.frames, record.frames_per_s,
                  with_unit(record.scores.ate, " m").c_str(), with_unit(record.scores.t_err, " %").c_str(), eta_s);
  } else {
    std::snprintf(line, sizeof line, "[%zu/%zu] %s: %s (%s)", finished, total, record.sequence_id.c_str(),
                  ToString(record.status).c_str(), record.reason.c_str());
  }
  return line;
}

// The live line, refreshed every interval on its own thread while the
// workers run (transient: a terminal overwrites it, a log drops it). Stops
// and joins when destroyed.
class ProgressTicker {
 public:
  ProgressTicker(double interval_s, std::function<void()> tick) {
    if (interval_s <= 0) return;
    thread_ = std::thread([this, interval_s, tick = std::move(tick)] {
      std::unique_lock<std::mutex> lock(mutex_);
      while (!wake_.wait_for(lock, std::chrono::duration<double>(interval_s), [&] { return done_; })) tick();
    });
  }
  ~ProgressTicker() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  ProgressTicker(const ProgressTicker&) = delete;
  ProgressTicker& operator=(const ProgressTicker&) = delete;

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

std::size_t TotalFrames(const std::vector<SequenceInfo>& sequences) {
  std::size_t total = 0;
  for (const SequenceInfo& info : sequences) {
    if (info.frames == 0) return 0;  // some length unknown: the ETA counts sequences instead
    total += info.frames;
  }
  return total;
}

}  // namespace

std::atomic<bool>& StopRequested() {
  static std::atomic<bool> stop{false};
  return stop;
}

std::string ShardLabel(std::size_t index, std::size_t count) {
  return count > 1 ? std::to_string(index) + "/" + std::to_string(count) : "";
}

namespace {

// Everything that makes a configuration; `with_seed` false leaves out what
// only changes a trial's seed.
std::string ConfigurationKey(const RunOptions& o, const MethodManifest& method, bool with_seed) {
  nlohmann::json method_options = method.options;
  if (!with_seed && method_options.is_object()) method_options.erase("seed");
  nlohmann::json j = {{"method", method.name},
                      {"manifest", method.file.string()},
                      {"dataset_root", fs::absolute(o.dataset_root).string()},
                      {"dataset_kind", o.dataset_kind},
                      {"loader_options", o.loader_options},
                      {"protocol", o.protocol->Id()},
                      {"intrinsics", static_cast<int>(o.intrinsics)},
                      {"intrinsics_noise", o.intrinsics_noise},
                      {"snippet", o.snippet_frames},
                      {"predictions", o.predictions_dir.string()},
                      {"options", method_options}};
  if (with_seed) j["seed"] = o.seed;
  // Added only when set, so that the keys of runs stored before --rpe-*
  // existed stay the same (--resume finds them).
  if (o.rpe) j["rpe"] = ToJson(*o.rpe);
  const std::size_t h = std::hash<std::string>{}(j.dump());
  char buffer[20];
  std::snprintf(buffer, sizeof buffer, "%016zx", h);
  return buffer;
}

}  // namespace

std::string RunConfigKey(const RunOptions& o, const MethodManifest& method) { return ConfigurationKey(o, method, true); }
std::string RunTrialKey(const RunOptions& o, const MethodManifest& method) { return ConfigurationKey(o, method, false); }

Alignment ScoringAlignment(TranslationScale scale) {
  return scale == TranslationScale::kMetric ? Alignment::kNone : Alignment::kPerFrameScale;
}

RunPlan PlanRun(const RunOptions& o, const MethodManifest& method) {
  if (o.shard_count == 0 || o.shard_index >= o.shard_count) {
    throw InputError("--shard: expected i/n with 0 <= i < n");
  }
  if (method.kind == MethodKind::kPredictions && o.predictions_dir.empty()) {
    throw InputError("method " + method.name + " scores trajectory files: give --predictions DIR");
  }
  RunPlan plan;
  plan.loader = OpenDataset(o.dataset_root, o.dataset_kind, o.loader_options);
  if (method.colour && method.kind != MethodKind::kPredictions) plan.loader->PreferColour();
  std::vector<SequenceInfo> listed = plan.loader->ListSequences();
  AttachCachedTags(o, *plan.loader, listed);
  plan.selected = SelectRequiredSequences(listed, o.selection,
                                          o.dataset_root.string() + " (" + plan.loader->name() + ")");
  return plan;
}

RunSummary RunBenchmark(const RunOptions& o, const MethodManifest& method, const BackendFactory& factory,
                        ResultsStore& store) {
  return RunBenchmark(o, method, factory, store, PlanRun(o, method));
}

RunSummary RunBenchmark(const RunOptions& o, const MethodManifest& method, const BackendFactory& factory,
                        ResultsStore& store, RunPlan plan) {
  const auto started = Clock::now();
  auto report = [&](const std::string& line, bool transient) {
    if (o.progress) o.progress(line, transient);
  };
  const std::unique_ptr<DatasetLoader> loader = std::move(plan.loader);
  const std::vector<SequenceInfo>& selected = plan.selected;
  // A shard may be empty (more shards than sequences); the selection is not.
  std::vector<SequenceInfo> mine;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    if (i % o.shard_count == o.shard_index) mine.push_back(selected[i]);
  }
  const RunRecord run = MakeRunRecord(o, method, loader->dataset(), mine.size());

  RunSummary summary;
  summary.selected = mine.size();
  std::vector<std::string> done;
  bool was_finished = false;
  if (o.resume) {
    // The newest run of this configuration and shard: an unfinished one is
    // continued; a finished one has nothing left to do (a re-submitted
    // cluster array runs every shard again, and the finished ones must not
    // score their sequences a second time).
    if (std::optional<RunRecord> previous = store.LatestRun(run.config_key, run.shard)) {
      summary.run_id = previous->id;
      was_finished = previous->status == "finished";
      done = store.StoredSequences(previous->id);
      report((was_finished ? "run " + std::to_string(previous->id) + " is finished: "
                           : "resuming run " + std::to_string(previous->id) + ": ") +
                 std::to_string(done.size()) + " sequence(s) already stored",
             false);
    }
  }
  if (summary.run_id == 0) summary.run_id = store.BeginRun(run);

  std::vector<SequenceInfo> pending;
  for (const SequenceInfo& info : mine) {
    if (std::find(done.begin(), done.end(), info.id) != done.end()) {
      ++summary.resumed;
    } else {
      pending.push_back(info);
    }
  }
  const std::size_t total_frames = TotalFrames(pending);

  std::mutex mutex;  // store writes, summary and progress
  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> frames_done{0};     // frames through the backend in this invocation
  std::atomic<std::size_t> sequences_done{0};  // stored in this invocation
  std::exception_ptr store_failure;  // a result that cannot be stored stops the run: never lose results silently
  auto worker = [&] {
    // One backend per worker, reused across sequences (a model loads once);
    // after a failure the next sequence gets a fresh one.
    std::unique_ptr<Backend> backend;
    while (!StopRequested()) {
      const std::size_t k = next.fetch_add(1);
      if (k >= pending.size()) return;
      const ScoredSequence scored =
          ScoreSequence(o, method, factory, *loader, pending[k], summary.run_id, backend, frames_done);
      if (scored.interrupted) return;
      std::lock_guard<std::mutex> lock(mutex);
      if (store_failure) return;
      try {
        store.RecordSequence(scored.record, scored.segments, scored.gt, scored.estimate, scored.diagnostics);
      } catch (const StoreError&) {
        store_failure = std::current_exception();
        StopRequested() = true;
        return;
      }
      summary.frames += scored.record.frames;
      sequences_done.fetch_add(1);
      ++(scored.record.status == SequenceStatus::kOk ? summary.scored : summary.failed);
      const std::size_t finished = summary.scored + summary.failed;
      const double elapsed = std::chrono::duration<double>(Clock::now() - started).count();
      const double eta = elapsed / static_cast<double>(finished) * static_cast<double>(pending.size() - finished);
      if (scored.record.metadata.contains(kColourFallbackKey)) {
        report(scored.record.sequence_id + ": " + scored.record.metadata[kColourFallbackKey].get<std::string>(), false);
      }
      if (scored.record.metadata.contains(kAxesWarningKey)) {
        report(scored.record.sequence_id + ": warning: " + scored.record.metadata[kAxesWarningKey].get<std::string>(),
               false);
      }
      report(StoredSequenceLine(scored.record, finished, pending.size(), eta), false);
    }
  };
  {
    const ProgressTicker ticker(o.progress ? o.progress_interval_s : 0, [&] {
      const double elapsed = std::chrono::duration<double>(Clock::now() - started).count();
      const std::string line =
          LiveProgressLine(sequences_done.load(), pending.size(), frames_done.load(), total_frames, elapsed);
      std::lock_guard<std::mutex> report_lock(mutex);
      report(line, true);
    });
    // No more workers than sequences: an idle worker costs a thread and, for
    // a process method, a started backend.
    const std::size_t workers = std::min<std::size_t>(static_cast<std::size_t>(std::max(1, o.jobs)),
                                                      std::max<std::size_t>(pending.size(), 1));
    std::vector<std::thread> threads;
    for (std::size_t j = 1; j < workers; ++j) {
      try {
        threads.emplace_back(worker);
      } catch (const std::system_error& e) {
        // The system refused another thread: run with the ones there are.
        const std::lock_guard<std::mutex> lock(mutex);
        report("--jobs " + std::to_string(o.jobs) + ": only " + std::to_string(threads.size() + 1) +
                   " workers could be started (" + e.what() + ")",
               false);
        break;
      }
    }
    worker();
    for (std::thread& t : threads) t.join();
  }
  if (store_failure) {
    store.FinishRun(summary.run_id, "interrupted");
    std::rethrow_exception(store_failure);
  }

  summary.interrupted = StopRequested();
  // A finished run with nothing left to run keeps its finish time.
  if (!(was_finished && pending.empty() && !summary.interrupted)) {
    store.FinishRun(summary.run_id, summary.interrupted ? "interrupted" : "finished");
  }
  summary.elapsed_s = std::chrono::duration<double>(Clock::now() - started).count();
  return summary;
}

}  // namespace vo
