#pragma once

// Import of GTAVisionExport capture records (umautobots/GTAVisionExport and the
// racinmat fork; one JSON object per snapshot, as the racinmat postprocessing
// dumps them next to the image).
//
// The records are not strict JSON: the 2-D boxes of entities that are not on
// screen are written as [[Infinity, Infinity], [-Infinity, -Infinity]]
// (entities[i].bbox in the shared fixture: 112 tokens, nowhere else). The
// tokens Infinity, -Infinity and NaN outside strings are replaced with null
// before parsing; the fields they were in are listed in non_finite_fields.
//
// Rotation order: GTAVisionExport stores camera_rot = (pitch, roll, yaw) in
// degrees, and the record's view_matrix is exactly R = Rz(yaw) Ry(roll)
// Rx(pitch) (order 0, ZYX) applied to the camera position (checked on the
// fixture to 1e-15), so imported clips carry rotation order 0.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gta_capture_format/capture_io.h"

namespace vo {

inline constexpr GtaRotationOrder kGtaVisionRotationOrder = GtaRotationOrder::kZYX;

struct GtaVisionRecord {
  std::string imagepath;       // image name without extension
  std::string timestamp;       // wall clock "YYYY-MM-DD HH:MM:SS" (UTC, seconds resolution)
  std::string timeofday;       // game clock "HH:MM:SS"
  std::string currentweather;  // ScriptHookVDotNet weather name (Clear, ExtraSunny, Raining, ...)
  int width = 0, height = 0;
  std::int64_t snapshot_id = 0;
  Eigen::Vector3d camera_pos = Eigen::Vector3d::Zero();  // GTA world, m
  Eigen::Vector3d camera_rot = Eigen::Vector3d::Zero();  // (pitch, roll, yaw) deg
  double camera_fov = 0;                                 // vertical, deg
  std::optional<Eigen::Matrix4d> view_matrix;            // [row][col], column vectors
  std::optional<Eigen::Matrix4d> proj_matrix;
  std::optional<Eigen::Vector3d> velocity;     // m/s, when the fork recorded it
  std::vector<std::string> non_finite_fields;  // JSON pointers, e.g. "/entities/0/bbox/0/0"
};

// Replaces the bare tokens Infinity, -Infinity, +Infinity and NaN that stand
// outside JSON strings with `replacement` (a valid JSON value). `offsets`
// receives the byte offset of each replaced token in `text`.
std::string ReplaceNonFiniteJsonTokens(std::string_view text, std::string_view replacement,
                                       std::vector<std::size_t>* offsets = nullptr);

// Parses one record; throws InputError naming `origin` and the field.
GtaVisionRecord ParseGtaVisionRecord(std::string_view text, const std::string& origin);
GtaVisionRecord ReadGtaVisionRecord(const std::filesystem::path& path);

// One frame (image path images/%06d.jpg of `index`; the caller copies the image).
GtaFrame GtaFrameFromGtaVision(const GtaVisionRecord& record, std::int64_t index, std::int64_t t_ns);
// A clip of consecutive records at `rate_hz` (t_ns = index / rate: the records'
// wall clock has one-second resolution). Size, weather and clock come from the
// first record; weather and time_of_day tags are derived from them.
GtaClip GtaClipFromGtaVision(const std::vector<GtaVisionRecord>& records, const std::string& clip_id, double rate_hz);

}  // namespace vo
