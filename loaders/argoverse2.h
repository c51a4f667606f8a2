#pragma once

// The Argoverse 2 sensor dataset (registry name "argoverse2"):
//   <root>/{train,val,test}/<log_id>/
//     city_SE3_egovehicle.feather                 T_city_ego per timestamp_ns
//     calibration/egovehicle_SE3_sensor.feather   T_ego_sensor per sensor_name
//     calibration/intrinsics.feather              fx_px fy_px cx_px cy_px width_px height_px per camera
//     map/log_map_archive_<log_id>____<CITY>_city_<n>.json
//     sensors/cameras/<camera>/<timestamp_ns>.jpg
// <root> is the folder holding the split folders (the download's "sensor/").
//
// Option camera=<name> (default ring_front_center) gives one sequence per log,
// id = log id; camera=all gives one sequence per log and camera that has an
// image folder, id = "<log_id>/<camera>". Cameras: the 7 ring cameras and the
// stereo pair (Argoverse2CameraNames()).
//
// Frames are the image files, in time order; t_ns is the file name (int64 ns,
// kept as text in source_time). The pose is
//   T_world_cam = T_city_ego(t) * T_ego_cam        (world = the log's city frame)
// with T_city_ego taken at the exact stamp when a row has it, else slerp +
// linear interpolation between the two neighbouring rows (pose_interpolated).
// Frames before the first or after the last ego pose are dropped, never
// extrapolated; metadata "frames_dropped_outside_poses" counts them.
// Quaternions are stored qw,qx,qy,qz (scalar first); AV2 camera frames already
// have OpenCV axes. Intrinsics: the images are undistorted, so only fx, fy,
// cx, cy and the size are used (provenance calibrated). Tag location = the
// city code from the map file name (source dataset_field).
//
// A log without the selected camera's image folder is still listed, with 0
// frames; loading it gives a sequence with no frames, has_gt false and
// metadata "missing_camera" and kNoFramesKey saying which folder is absent
// (av2-api#274: some val logs lack the stereo pair). LoadPoses gives such a
// log's camera trajectory all the same: one frame per ego pose row, T_world_cam
// = T_city_ego * T_ego_cam, no image (`convert --poses-only`). With
// camera=all such a camera is not listed.
// A log without city_SE3_egovehicle.feather loads without poses (has_gt false).
//
// Every path is resolved with ResolveInsideRoot: a log, camera folder or image
// that is a symlink to a place outside <root> is refused with an InputError.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "loaders/loader.h"

namespace vo {

// ring_front_center, ring_front_left, ring_front_right, ring_side_left,
// ring_side_right, ring_rear_left, ring_rear_right, stereo_front_left,
// stereo_front_right (av2 constants.py order).
const std::vector<std::string>& Argoverse2CameraNames();

// The city code in a vector-map file name
// "log_map_archive_<log_id>____<CITY>_city_<n>.json", or "" when the name
// does not have that form.
std::string Argoverse2CityFromMapFileName(const std::string& file_name);

class Argoverse2Loader : public DatasetLoader {
 public:
  // Throws InputError for an unknown option key or camera name.
  Argoverse2Loader(const std::filesystem::path& root, const LoaderOptions& options);

  std::string name() const override { return "argoverse2"; }
  const std::filesystem::path& root() const override { return root_; }
  // Logs of train, val, test (in that order, logs sorted by id); frames = the
  // number of .jpg files of the camera.
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;
  Sequence LoadPoses(const std::string& id) const override;

 private:
  struct LogRef {
    std::string split;
    std::string log_id;
    std::string camera;
  };
  std::vector<LogRef> Logs() const;
  LogRef FindSequence(const std::string& id) const;

  std::filesystem::path root_;
  std::string camera_ = "ring_front_center";  // or "all"
};

// True when some <root>/{train,val,test}/<log>/ holds city_SE3_egovehicle.feather
// or calibration/egovehicle_SE3_sensor.feather.
bool DetectArgoverse2(const std::filesystem::path& root);
std::unique_ptr<DatasetLoader> OpenArgoverse2(const std::filesystem::path& root, const LoaderOptions& options);

}  // namespace vo
