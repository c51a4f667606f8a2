#include "loaders/gta.h"

#include <algorithm>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/conventions.h"
#include "util/input_file.h"
#include "util/input_error.h"

namespace vo {
namespace fs = std::filesystem;

namespace {

std::vector<ConditionTag> ClipTags(const GtaClip& clip) {
  std::vector<ConditionTag> tags;
  const std::pair<const char*, const std::string*> fields[] = {
      {"weather", &clip.tags.weather},  {"time_of_day", &clip.tags.time_of_day},
      {"road", &clip.tags.road},        {"terrain", &clip.tags.terrain},
      {"lens", &clip.tags.lens},        {"lighting", &clip.tags.lighting},
      {"location", &clip.tags.location}};
  for (const auto& [key, value] : fields) {
    if (!value->empty()) {
      tags.push_back({key, *value, TagSource::kCaptureMetadata, std::string("clip.json tags.") + key});
    }
  }
  return tags;
}

GtaClip ManifestWithDerivedTags(const fs::path& dir, std::size_t* num_frames) {
  GtaClip clip = ReadGtaClipManifest(dir, num_frames);
  FillDerivedGtaTags(clip);
  return clip;
}

Camera CameraFromFov(double fov_v_deg, const GtaClip& clip, const std::string& origin) {
  const GtaIntrinsics k = GtaIntrinsicsFromVerticalFov(fov_v_deg, clip.width, clip.height, origin);
  Camera camera;
  camera.width = clip.width;
  camera.height = clip.height;
  camera.fx = k.fx;
  camera.fy = k.fy;
  camera.cx = k.cx;
  camera.cy = k.cy;
  camera.provenance = CameraProvenance::kCalibrated;
  return camera;
}

}  // namespace

GtaLoader::GtaLoader(const fs::path& root, const LoaderOptions& options) : root_(root) {
  if (!options.empty()) {
    throw InputError("gta loader: unknown option '" + options.begin()->first + "'; the gta loader takes no options");
  }
  clip_ids_ = ReadGtaDatasetManifest(root_).clip_ids;
}

std::vector<SequenceInfo> GtaLoader::ListSequences() const {
  std::vector<SequenceInfo> infos;
  for (const std::string& id : clip_ids_) {
    const fs::path dir = ResolveInsideRoot(root_, "clips/" + id, (root_ / "dataset.json").string() + ": clips");
    std::size_t num_frames = 0;
    const GtaClip clip = ManifestWithDerivedTags(dir, &num_frames);
    infos.push_back({id, clip.split, num_frames, true, ClipTags(clip)});
  }
  return infos;
}

Sequence GtaLoader::LoadSequence(const std::string& id) const {
  if (std::find(clip_ids_.begin(), clip_ids_.end(), id) == clip_ids_.end()) {
    throw InputError((root_ / "dataset.json").string(), 0, "no clip '" + id + "'; expected a clip id it lists");
  }
  const fs::path dir = ResolveInsideRoot(root_, "clips/" + id, (root_ / "dataset.json").string() + ": clips");
  GtaClip clip = ReadGtaClip(dir);
  FillDerivedGtaTags(clip);
  const std::string csv = (dir / "frames.csv").string();
  if (clip.frames.empty()) throw InputError(csv, 0, "no frames; expected at least one row");

  Sequence sequence;
  sequence.dataset = "gta";
  sequence.id = id;
  sequence.split = clip.split;
  sequence.has_gt = true;
  sequence.tags = ClipTags(clip);
  sequence.camera = CameraFromFov(clip.frames.front().fov_v_deg, clip, csv + ":2: fov_v_deg");
  if (clip.camera_height_m) {
    sequence.camera_height = CameraHeight{*clip.camera_height_m, "clip.json camera_height_m (capture tool " +
                                                                     (clip.capture_tool.empty() ? std::string("not recorded") : clip.capture_tool) + ")"};
  }
  sequence.metadata["game_weather"] = clip.game_weather;
  sequence.metadata["game_clock_start"] = clip.game_clock_start;
  sequence.metadata["capture_tool"] = clip.capture_tool;
  sequence.metadata["rotation_order"] = GtaRotationOrderName(clip.rotation_order);
  sequence.metadata["rate_hz"] = clip.rate_hz;
  sequence.metadata["world_frame"] = "GTA world: x east, y north, z up, metres";
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const GtaFrame& f = clip.frames[i];
    const std::string line = csv + ":" + std::to_string(i + 2);
    if (i > 0 && f.t_ns <= clip.frames[i - 1].t_ns) {
      throw InputError(line + ": t_ns " + std::to_string(f.t_ns) + " not after the previous frame's " +
                       std::to_string(clip.frames[i - 1].t_ns) + "; expected strictly increasing clip time");
    }
    Frame frame;
    frame.index = f.index;
    frame.t_ns = f.t_ns;
    frame.source_time = std::to_string(f.t_ns);
    frame.image_path = ResolveInsideRoot(root_, "clips/" + id + "/" + f.image, line + ": image").string();
    frame.T_world_cam = GtaCameraToWorld(f.position_m, f.rotation_deg, clip.rotation_order);
    if (f.fov_v_deg != clip.frames.front().fov_v_deg)
      frame.camera = CameraFromFov(f.fov_v_deg, clip, line + ": fov_v_deg");
    sequence.frames.push_back(std::move(frame));
  }
  return sequence;
}

bool DetectGta(const fs::path& root) {
  return FileHeadOrEmpty(root / "dataset.json", 4096).find(std::string("\"") + kGtaFormatName + "\"") !=
         std::string::npos;
}

std::unique_ptr<DatasetLoader> OpenGta(const fs::path& root, const LoaderOptions& options) {
  return std::make_unique<GtaLoader>(root, options);
}

}  // namespace vo
