#include "loaders/sequence.h"

namespace vo {

Trajectory Sequence::GroundTruth() const {
  Trajectory trajectory;
  if (!has_gt) return trajectory;
  trajectory.poses.reserve(frames.size());
  trajectory.t_ns.reserve(frames.size());
  for (const Frame& frame : frames) {
    if (!frame.T_world_cam) continue;
    trajectory.poses.push_back(*frame.T_world_cam);
    trajectory.t_ns.push_back(frame.t_ns);
    trajectory.frame_ids.push_back(frame.index);
  }
  return trajectory;
}

std::optional<std::string> Sequence::Tag(const std::string& key) const {
  for (const ConditionTag& tag : tags) {
    if (tag.key == key) return tag.value;
  }
  return std::nullopt;
}

std::string ToString(CameraProvenance provenance) {
  switch (provenance) {
    case CameraProvenance::kCalibrated: return "calibrated";
    case CameraProvenance::kEstimated: return "estimated";
    case CameraProvenance::kUnknown: return "unknown";
  }
  return "unknown";
}

std::string ToString(TagSource source) {
  switch (source) {
    case TagSource::kDatasetField: return "dataset_field";
    case TagSource::kParsedDescription: return "parsed_description";
    case TagSource::kCaptureMetadata: return "capture_metadata";
    case TagSource::kUserLabelFile: return "user_label_file";
    case TagSource::kInferred: return "inferred";
  }
  return "inferred";
}

}  // namespace vo
