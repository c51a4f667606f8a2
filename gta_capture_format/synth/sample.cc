#include "gta_capture_format/synth/sample.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <exception>
#include <mutex>
#include <string_view>
#include <thread>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "gta_capture_format/synth/camera_path.h"
#include "gta_capture_format/synth/render.h"
#include "util/input_error.h"
#include "util/output_file.h"

namespace vo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// "HH:MM:SS" plus game seconds (the game clock runs 30x real time).
std::string ClockPlus(const std::string& start, double game_seconds) {
  const int base = ParseGtaGameClock(start).value_or(0);
  const long total = (static_cast<long>(base) + static_cast<long>(std::floor(game_seconds))) % 86400;
  char b[32];
  std::snprintf(b, sizeof b, "%02ld:%02ld:%02ld", total / 3600, (total / 60) % 60, total % 60);
  return b;
}

}  // namespace

std::vector<std::string> DefaultSampleConditions() {
  std::vector<std::string> names;
  for (const Condition& c : SynthConditions()) names.push_back(c.name);
  return names;
}

void CheckSynthOptions(const SynthOptions& o) {
  if (o.clips_per_condition < 1) throw InputError("--clips " + std::to_string(o.clips_per_condition) + ": expected at least 1");
  if (o.frames < 2) throw InputError("--frames " + std::to_string(o.frames) + ": expected at least 2");
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192) {
    throw InputError("--size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     ": expected WxH with 16 <= W, H <= 8192");
  }
  if (!(o.fov_v_deg > 1 && o.fov_v_deg < 170)) throw InputError("fov_v_deg: expected a vertical FOV in (1, 170) degrees");
  if (!(o.rate_hz > 0)) throw InputError("rate_hz: expected a positive frame rate");
  if (o.jobs < 0) throw InputError("--jobs " + std::to_string(o.jobs) + ": expected 0 (all cores) or more");
  // Bounded before the frame list is allocated: 10 million frames is ~40
  // times the GTA V dataset of the paper.
  constexpr long long kMaxTotalFrames = 10'000'000;
  const long long conditions = o.conditions.empty() ? static_cast<long long>(DefaultSampleConditions().size())
                                                    : static_cast<long long>(o.conditions.size());
  if (static_cast<long long>(o.clips_per_condition) * o.frames * conditions > kMaxTotalFrames) {
    throw InputError("--clips " + std::to_string(o.clips_per_condition) + " x --frames " + std::to_string(o.frames) +
                     " x " + std::to_string(conditions) + " conditions: expected at most " +
                     std::to_string(kMaxTotalFrames) + " frames in all");
  }
  for (const std::string& name : o.conditions) {
    if (FindSynthCondition(name) == nullptr) {
      std::string known;
      for (const std::string& n : DefaultSampleConditions()) known += (known.empty() ? "" : ", ") + n;
      throw InputError("--conditions " + name + ": unknown condition; expected a comma-separated list of " + known);
    }
  }
}

std::vector<SynthClipPlan> PlanSynthDataset(const SynthOptions& options) {
  CheckSynthOptions(options);
  const std::vector<std::string> names = options.conditions.empty() ? DefaultSampleConditions() : options.conditions;
  std::vector<SynthClipPlan> plans;
  for (const std::string& name : names) {
    const Condition* c = FindSynthCondition(name);
    for (int k = 0; k < options.clips_per_condition; ++k) {
      SynthClipPlan plan;
      plan.condition = c;
      plan.index_in_condition = k;
      plan.clip_number = static_cast<int>(plans.size());
      plan.route_seed = HashCombine(options.seed, (c->scene == SceneKind::kCity ? 0ULL : 1000ULL) + static_cast<std::uint64_t>(k));
      // Sensor noise from (seed, condition, k), not from the clip's position in
      // this dataset: `--conditions day,fog` renders exactly the day and fog
      // clips of the full sample.
      const auto condition_index = static_cast<std::uint64_t>(c - SynthConditions().data());
      plan.noise_seed = HashCombine(HashCombine(HashCombine(options.seed, 7000ULL), condition_index),
                                    static_cast<std::uint64_t>(k));
      const Scene scene = MakeSynthScene(plan, options);
      const CameraPath path = PlanCameraPath(scene, plan.route_seed, options.frames, options.rate_hz);
      plan.T_world_cam = path.T_world_cam;
      // The sun is placed relative to the initial heading (ahead for low_sun).
      const Eigen::Vector3d f = plan.T_world_cam.front().rotation.col(2);
      const double az = std::atan2(f.y(), f.x()) + c->sun_azimuth_deg * kPi / 180.0;
      const double el = c->sun_elevation_deg * kPi / 180.0;
      plan.sun_dir = Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));

      GtaClip& clip = plan.clip;
      char id[96];
      std::snprintf(id, sizeof id, "synth_%s_%02d", c->name.c_str(), k);
      clip.clip_id = id;
      clip.split = "test";
      clip.rate_hz = options.rate_hz;
      clip.width = options.width;
      clip.height = options.height;
      clip.rotation_order = kSynthRotationOrder;
      clip.game_weather = c->game_weather;
      clip.game_clock_start = c->clock;
      clip.capture_tool = kSynthCaptureTool;
      clip.camera_height_m = kCameraHeight;
      clip.tags = c->tags;
      for (int i = 0; i < options.frames; ++i) {
        GtaFrame fr;
        fr.index = i;
        fr.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(i) * 1e9 / options.rate_hz));
        fr.game_time = ClockPlus(c->clock, 30.0 * static_cast<double>(i) / options.rate_hz);
        fr.image = GtaDefaultImagePath(i);
        fr.position_m = plan.T_world_cam[static_cast<std::size_t>(i)].translation;
        fr.rotation_deg = GtaEulerFromCameraToWorld(plan.T_world_cam[static_cast<std::size_t>(i)], kSynthRotationOrder);
        fr.fov_v_deg = options.fov_v_deg;
        fr.vehicle_speed_mps = path.speed_mps[static_cast<std::size_t>(i)];
        fr.vehicle_state = "driving";
        clip.frames.push_back(fr);
      }
      FillDerivedGtaTags(clip);
      plans.push_back(std::move(plan));
    }
  }
  return plans;
}

Scene MakeSynthScene(const SynthClipPlan& plan, const SynthOptions& options) {
  Eigen::Vector2d lo, hi;
  const double duration = static_cast<double>(options.frames - 1) / options.rate_hz;
  PathBounds(plan.condition->scene, duration, &lo, &hi);
  return Scene(plan.condition->scene, plan.route_seed, lo, hi);
}

LensLayer MakeSynthLens(const SynthClipPlan& plan, const SynthOptions& options) {
  return MakeLensLayer(*plan.condition, options.width, options.height, HashCombine(plan.noise_seed, 0xdeadULL));
}

cv::Mat RenderSynthFrame(const SynthClipPlan& plan, const Scene& scene, const LensLayer& lens, std::size_t frame,
                         const SynthOptions& options) {
  const GtaIntrinsics K = GtaIntrinsicsFromVerticalFov(plan.clip.frames[frame].fov_v_deg, options.width, options.height, plan.clip.clip_id);
  const RenderedFrame r = RenderFrame(scene, *plan.condition, plan.sun_dir, plan.T_world_cam[frame], K, options.width, options.height);
  cv::Mat linear = r.linear_bgr;
  if (plan.condition->shutter_s > 0) {
    // The pose when the shutter opened, interpolated towards the previous frame
    // (the first frame: extrapolated back from the second). Images are stamped
    // at the end of the exposure.
    const std::size_t other = frame > 0 ? frame - 1 : std::min<std::size_t>(1, plan.T_world_cam.size() - 1);
    const Rigid3d& now = plan.T_world_cam[frame];
    const Rigid3d& ref = plan.T_world_cam[other];
    const double a = std::min(1.0, plan.condition->shutter_s * options.rate_hz) * (other < frame ? 1.0 : -1.0);
    const Eigen::Quaterniond q_now(now.rotation), q_ref(ref.rotation);
    const Eigen::Quaterniond q = a >= 0 ? q_now.slerp(a, q_ref) : q_now * q_now.slerp(-a, q_ref).inverse() * q_now;
    const Rigid3d open(q.normalized().toRotationMatrix(), now.translation + a * (ref.translation - now.translation));
    linear = MotionBlur(r, now, open, K);
  }
  return FinishFrame(*plan.condition, linear, r.sun_px, lens, HashCombine(plan.noise_seed, 1 + frame));
}

namespace {

// Moves the finished sample from `staging` into `out`, which holds other
// files (a previous sample, or anything with --force): dataset.json goes
// first, so that the folder reads as an interrupted render until the new
// dataset.json lands last; clips/ is replaced whole in between.
void PublishInto(const std::filesystem::path& staging, const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const char* name : {"dataset.json", "clips"}) {
    fs::remove_all(out / name, ec);
    if (ec) throw InputError((out / name).string() + ": cannot replace the previous sample (" + ec.message() + ")");
  }
  for (const char* name : {"clips", "dataset.json"}) {
    fs::rename(staging / name, out / name, ec);
    if (ec) throw InputError((out / name).string() + ": cannot move the rendered sample into place (" + ec.message() + ")");
  }
  SyncDirectory(out);
}

// Renders every clip into `staging` and publishes it onto `final_out`.
SynthSummary RenderInto(AtomicDirectory& staging, const std::filesystem::path& final_out, bool replace_into,
                        const SynthOptions& options);

}  // namespace

SynthSummary WriteSynthDataset(const std::filesystem::path& final_out, const SynthOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(final_out, ec) && !fs::is_directory(final_out, ec)) {
    throw InputError(final_out.string() + ": exists and is not a folder");
  }
  const bool replace_into = fs::is_directory(final_out, ec) && !fs::is_empty(final_out, ec);
  // Rendered under a temporary name beside the output and published at the
  // end (util/output_file.h): a failure leaves nothing half-written behind.
  const fs::path parent = final_out.parent_path().empty() ? fs::path(".") : final_out.parent_path();
  fs::create_directories(parent, ec);
  AtomicDirectory staging(replace_into ? TemporarySibling(final_out) : final_out);
  try {
    return RenderInto(staging, final_out, replace_into, options);
  } catch (const InputError& e) {
    // The paths inside are temporary ones: say which output was not written.
    throw InputError(final_out.string() + ": sample not written (" + e.what() + ")");
  }
}

namespace {

SynthSummary RenderInto(AtomicDirectory& staging, const std::filesystem::path& final_out, bool replace_into,
                        const SynthOptions& options) {
  namespace fs = std::filesystem;
  const fs::path& out = staging.path();
  const auto start = std::chrono::steady_clock::now();
  const std::vector<SynthClipPlan> plans = PlanSynthDataset(options);
  std::vector<Scene> scenes;
  std::vector<LensLayer> lenses;
  SynthSummary summary;
  GtaDatasetManifest manifest;
  manifest.name = kSynthDatasetName;
  struct Job {
    std::size_t plan, frame;
  };
  std::vector<Job> jobs;
  for (std::size_t p = 0; p < plans.size(); ++p) {
    scenes.push_back(MakeSynthScene(plans[p], options));
    lenses.push_back(MakeSynthLens(plans[p], options));
    WriteGtaClip(GtaClipDir(out, plans[p].clip.clip_id), plans[p].clip);
    manifest.clip_ids.push_back(plans[p].clip.clip_id);
    for (std::size_t f = 0; f < plans[p].clip.frames.size(); ++f) jobs.push_back({p, f});
  }
  int threads = options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min<int>(threads, static_cast<int>(jobs.size()));
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto worker = [&]() {
    const std::vector<int> jpeg{cv::IMWRITE_JPEG_QUALITY, 90};
    while (true) {
      const std::size_t j = next.fetch_add(1);
      if (j >= jobs.size()) return;
      try {
        const SynthClipPlan& plan = plans[jobs[j].plan];
        const cv::Mat image = RenderSynthFrame(plan, scenes[jobs[j].plan], lenses[jobs[j].plan], jobs[j].frame, options);
        const std::filesystem::path path = GtaClipDir(out, plan.clip.clip_id) / plan.clip.frames[jobs[j].frame].image;
        std::vector<unsigned char> bytes;
        if (!cv::imencode(".jpg", image, bytes, jpeg)) throw InputError(path.string() + ": cannot encode the image");
        WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(jobs.size());
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  WriteGtaDatasetManifest(out, manifest);
  if (replace_into) {
    PublishInto(out, final_out);
  } else {
    staging.Commit();
  }
  summary.clip_ids = manifest.clip_ids;
  summary.frames = jobs.size();
  summary.threads = threads;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace

}  // namespace vo::synth
