#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/pose.h"
#include "metrics/trajectory.h"

namespace vo {

// Where a camera model came from. Images are rectified: a pinhole model with
// zero skew and no distortion is all a sequence carries.
enum class CameraProvenance { kCalibrated, kEstimated, kUnknown };

struct Camera {
  int width = 0;
  int height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  CameraProvenance provenance = CameraProvenance::kUnknown;
  // A camera with provenance kUnknown has no usable intrinsics (a YouTube clip).
  bool has_intrinsics() const { return fx > 0 && fy > 0; }
};

// Where a condition tag's value came from.
enum class TagSource { kDatasetField, kParsedDescription, kCaptureMetadata, kUserLabelFile, kInferred };

// One condition tag: a key from the controlled vocabulary (time_of_day,
// weather, lighting, road, terrain, lens, location, camera_kind, ...) and its
// value, with its provenance and, for kParsedDescription/kDatasetField, the
// field or phrase it was read from.
struct ConditionTag {
  std::string key;
  std::string value;
  TagSource source = TagSource::kDatasetField;
  std::string evidence;
};

// How high the camera's optical centre sits above the road the vehicle stands
// on, where the dataset documents or calibrates it. Monocular methods recover
// metric scale from it (the ground-plane height: scale = known height /
// height estimated from the images); it is a property of the rig, so a method
// run with --intrinsics none still gets it.
struct CameraHeight {
  double metres = 0;
  std::string source;  // where the number comes from, and its caveats (docs/datasets.md)
};

struct Frame {
  std::int64_t index = 0;
  std::int64_t t_ns = 0;  // int64 nanoseconds; the source's own value is in `source_time`
  std::string source_time;
  std::string image_path;                    // absolute, inside the dataset root
  std::optional<Rigid3d> T_world_cam;        // OpenCV camera axes: x right, y down, z forward
  std::optional<Camera> camera;              // only when it differs from the sequence camera
  bool pose_interpolated = false;            // GT pose interpolated between two pose stamps
};

struct Sequence {
  std::string dataset;   // registry name: kitti, kitti_raw, nuscenes, argoverse2, gta, youtube
  std::string id;        // unique inside the dataset
  std::string split;     // dataset split (train/val/test/...) or the paper's split name
  std::vector<Frame> frames;
  Camera camera;
  std::vector<ConditionTag> tags;
  nlohmann::json metadata = nlohmann::json::object();  // log, location, city, description...
  bool has_gt = false;
  std::optional<CameraHeight> camera_height;  // absent when the dataset does not say

  // The GT poses as a trajectory with stamps (empty when has_gt is false).
  Trajectory GroundTruth() const;
  // First value of tag `key`, if any.
  std::optional<std::string> Tag(const std::string& key) const;
};

std::string ToString(CameraProvenance provenance);
std::string ToString(TagSource source);

}  // namespace vo
