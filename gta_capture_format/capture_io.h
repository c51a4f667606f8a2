#pragma once

// Reader and writer of the GTA capture format (docs/gta-capture-format.md):
//   <root>/dataset.json                      format, version, clip ids
//   <root>/clips/<clip_id>/clip.json         clip manifest and condition tags
//   <root>/clips/<clip_id>/frames.csv        one row per frame
//   <root>/clips/<clip_id>/images/%06d.jpg   the frames (written by the capture tool / renderer)
//
// Readers throw vo::InputError "FILE:LINE: field: what was found; what was
// expected" for unreadable files, wrong types, non-finite numbers, unknown
// columns, a rotation order outside 0..5 and image paths that are absolute
// or contain "..". Semantic checks (ranges, monotonic time, pose continuity,
// vocabulary, images on disk) are the validator's job (validator.h).

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "gta_capture_format/conventions.h"

namespace vo {

inline constexpr const char* kGtaFormatName = "vo-gta-capture";
inline constexpr int kGtaFormatVersion = 1;
// Upper bound of clip.json camera_height_m: a truck cab's camera is ~3.5 m up;
// a larger value is a unit mistake (centimetres) or a drone, not a road rig.
inline constexpr double kGtaMaxCameraHeightM = 10.0;

struct GtaFrame {
  std::int64_t index = 0;                                  // 0-based, row order
  std::int64_t t_ns = 0;                                   // capture time since the clip's first frame, nanoseconds
  std::string game_time;                                   // game clock "HH:MM:SS", "" when not recorded
  std::string image;                                       // relative to the clip folder, e.g. "images/000000.jpg"
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    // camera, GTA world (x east, y north, z up)
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Zero();  // camera (pitch, roll, yaw), clip's rotation order
  double fov_v_deg = 50.0;                                 // vertical field of view, degrees
  std::optional<double> vehicle_speed_mps;
  std::string vehicle_state;  // "", driving, stopped, reversing, airborne, crashed
  // Game matrices as [row][col] acting on column vectors (view: world -> view, -z forward).
  std::optional<Eigen::Matrix4d> view_matrix;
  std::optional<Eigen::Matrix4d> projection_matrix;
};

// Condition tags of a clip; "" = not recorded. Vocabulary in docs/gta-capture-format.md and GtaTagVocabulary().
struct GtaClipTags {
  std::string weather;      // clear, cloudy, rain, snow, fog, wet_after_rain
  std::string time_of_day;  // night, dawn, day, dusk
  std::string road;         // on_road, off_road
  std::string
      terrain;       // urban, suburban, highway, rural, desert, mountain, forest, beach, dirt_track, tunnel, snowfield
  std::string lens;  // clean, raindrops, dirt
  std::string lighting;  // normal, strong_light, low_sun
  std::string location;  // free text (map area), e.g. "downtown_los_santos"
};

struct GtaClip {
  std::string clip_id;  // [A-Za-z0-9_.-]+, also the folder name
  std::string split = "test";
  double rate_hz = 10.0;
  double duration_s = 0.0;  // nominal: num_frames / rate_hz when written by WriteGtaClip with 0
  int width = 1920;
  int height = 1080;
  GtaRotationOrder rotation_order = GtaRotationOrder::kZXY;
  std::string game_weather;      // native name (EXTRASUNNY, RAIN, ...) at the clip start
  std::string game_clock_start;  // "HH:MM:SS" at the first frame
  std::string capture_tool;      // e.g. "GTAVisionExport", "DeepGTAV", "vo-bench synth"
  // The camera's height above the road, metres, when the capture tool knows it
  // (vo-bench synth: its rig; a game capture can read it from the vehicle
  // model and the camera offset). Optional: absent in older captures.
  std::optional<double> camera_height_m;
  GtaClipTags tags;
  std::vector<GtaFrame> frames;
};

struct GtaDatasetManifest {
  std::string name;
  int version = kGtaFormatVersion;
  std::vector<std::string> clip_ids;  // folders clips/<id>
};

struct GtaDataset {
  GtaDatasetManifest manifest;
  std::vector<GtaClip> clips;
};

// "images/%06d.jpg".
std::string GtaDefaultImagePath(std::int64_t index);

// Weather and time_of_day tags derived from game_weather / game_clock_start
// when they are empty (others are left as they are).
void FillDerivedGtaTags(GtaClip& clip);

// Reads clip.json and frames.csv of the clip folder `dir`.
GtaClip ReadGtaClip(const std::filesystem::path& dir);
// clip.json only (frames left empty); the frame count is in `num_frames`.
GtaClip ReadGtaClipManifest(const std::filesystem::path& dir, std::size_t* num_frames);
// Writes clip.json and frames.csv into `dir` (created, with dir/images).
// duration_s 0 is written as frames / rate. Doubles are written with 17
// significant digits, so a read gives back the same values.
void WriteGtaClip(const std::filesystem::path& dir, const GtaClip& clip);

GtaDatasetManifest ReadGtaDatasetManifest(const std::filesystem::path& root);
void WriteGtaDatasetManifest(const std::filesystem::path& root, const GtaDatasetManifest& manifest);
// Every clip of the manifest.
GtaDataset ReadGtaDataset(const std::filesystem::path& root);
// dataset.json (clip ids taken from the clips) and every clip folder.
void WriteGtaDataset(const std::filesystem::path& root, const GtaDataset& dataset);

std::filesystem::path GtaClipDir(const std::filesystem::path& root, const std::string& clip_id);
// The dataset root of a clip folder <root>/clips/<id> (the folder itself for a
// clip outside a dataset): every file the clip's readers and the validator
// open must resolve inside it (util/input_file.h).
std::filesystem::path GtaDatasetRootOfClip(const std::filesystem::path& clip_dir);
bool IsValidGtaClipId(const std::string& clip_id);

}  // namespace vo
