#pragma once

// The built-in rendered sample (`vo-bench synth`): clips of a procedural
// street (or a dirt track) rendered on the CPU under the conditions of
// conditions.h and written in the GTA capture format (docs/gta-capture-format.md) through
// WriteGtaClip / WriteGtaDatasetManifest.
//
// Clip k of every on-road condition drives the same route in the same city
// (route seed = f(seed, k)), so conditions are compared on paired drives;
// the off-road clips have their own tracks. Poses are planned as T_world_cam
// (camera_path.h) and written as GTA Euler angles in rotation order 2 (ZXY)
// with GtaEulerFromCameraToWorld, so GtaCameraToWorld of the written angles
// gives the planned pose back. Rendering runs over (clip, frame) jobs on
// `jobs` threads; every frame is a function of (seed, condition, clip index k,
// frame) only, so the bytes depend neither on the thread count nor on which
// other conditions are rendered with it.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/synth/conditions.h"
#include "gta_capture_format/synth/scene.h"
#include "metrics/pose.h"

namespace vo::synth {

// dataset.json "name" of a synth output (how `vo-bench synth` recognises its own folders).
inline constexpr const char* kSynthDatasetName = "vo-bench-synth";
inline constexpr const char* kSynthCaptureTool = "vo-bench synth";
inline constexpr GtaRotationOrder kSynthRotationOrder = GtaRotationOrder::kZXY;

struct SynthOptions {
  // One 25 s clip per condition at 10 Hz, as the ZeroVO paper's GTA clips:
  // long enough for the protocol's 100 m segments, and a sample that renders
  // (~0.1 CPU-s a frame) and runs two CPU pipelines within the README demo's
  // budget. Clip k of every on-road condition drives the same route, so even
  // one clip each compares conditions on paired drives.
  int clips_per_condition = 1;
  int frames = 250;
  int width = 640;
  int height = 384;
  std::uint64_t seed = 1;
  std::vector<std::string> conditions;  // empty: DefaultSampleConditions()
  int jobs = 0;                         // threads; 0: hardware concurrency
  double fov_v_deg = 50.0;
  double rate_hz = 10.0;
};

// Every condition of SynthConditions(), in order (the default sample renders all of them).
std::vector<std::string> DefaultSampleConditions();

// Throws InputError naming the field for a bad value (unknown condition, size, counts).
void CheckSynthOptions(const SynthOptions& options);

struct SynthClipPlan {
  const Condition* condition = nullptr;
  int index_in_condition = 0;
  int clip_number = 0;          // position in the dataset
  std::uint64_t route_seed = 0;  // scene and trajectory
  std::uint64_t noise_seed = 0;  // sensor effects (per frame: combined with the frame index)
  Eigen::Vector3d sun_dir = Eigen::Vector3d::UnitZ();
  GtaClip clip;                       // manifest and frame rows (images not yet rendered)
  std::vector<Rigid3d> T_world_cam;   // planned GT, one per frame
};

// The clips, their GT poses and rows, without rendering. Deterministic.
std::vector<SynthClipPlan> PlanSynthDataset(const SynthOptions& options);
// The scene a plan drives through.
Scene MakeSynthScene(const SynthClipPlan& plan, const SynthOptions& options);
// Frame `frame` of the plan as the 8-bit BGR image that WriteSynthDataset writes.
cv::Mat RenderSynthFrame(const SynthClipPlan& plan, const Scene& scene, const LensLayer& lens, std::size_t frame,
                         const SynthOptions& options);
LensLayer MakeSynthLens(const SynthClipPlan& plan, const SynthOptions& options);

struct SynthSummary {
  std::vector<std::string> clip_ids;
  std::size_t frames = 0;
  int threads = 0;
  double seconds = 0;  // wall time
};

// Renders and writes the dataset into `out`: dataset.json, clips/<id>/{clip.json,
// frames.csv, images/%06d.jpg} (JPEG quality 90). Everything is rendered
// into a temporary folder beside `out` first; then that folder becomes `out`
// (missing or empty), or its dataset.json and clips/ replace those of `out`
// (a previous sample), dataset.json last. A failure leaves `out` as it was.
SynthSummary WriteSynthDataset(const std::filesystem::path& out, const SynthOptions& options);

}  // namespace vo::synth
