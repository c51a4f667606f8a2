#pragma once

// KITTI raw recordings (registry name "kitti_raw"):
//   <root>/<date>/calib_cam_to_cam.txt, calib_imu_to_velo.txt, calib_velo_to_cam.txt
//   <root>/<date>/<date>_drive_<NNNN>_sync/image_0X/{data/%010d.png, timestamps.txt}
//   <root>/<date>/<date>_drive_<NNNN>_sync/oxts/{data/%010d.txt, timestamps.txt}
// Sequence id "<date>_drive_<NNNN>" (the folder name without "_sync"; only
// synced drives, whose OXTS packets are one per image, are listed).
//
// Ground truth from OXTS (GPS/IMU). Packet i (one line of 30 numbers: lat,
// lon, alt, roll, pitch, yaw, ...) gives T_enu_imu(i) = [Rz(yaw) Ry(pitch)
// Rx(roll) | p(i)] with the IMU body x forward, y left, z up and yaw 0 = east.
// p(i) is GeographicLib LocalCartesian(lat0, lon0, alt0 of packet 0) ->
// east, north, up (through ECEF, on the WGS84 ellipsoid).
// Camera X: T_camX_imu = [I | t_X] R_rect_00 T_cam0unrect_velo T_velo_imu,
// t_X = K^-1 P_rect_0X[:, 3]; T_enu_camX = T_enu_imu inv(T_camX_imu). Then the
// world is re-based onto the first camera frame, T_world_cam(i) =
// inv(T_enu_cam(0)) T_enu_cam(i), the convention of KITTI odometry poses.
//
// Options: camera=image_00|image_01|image_02|image_03 (default image_00, the
// left gray camera, as for "kitti"); world=first_camera (default) | enu (keep
// the ENU frame at packet 0); position=local_cartesian (default) |
// devkit_mercator (the devkit's convertOxtsToPose.m recipe, to reproduce
// poses made with it; in the enu world its first position is subtracted, as
// pykitti does).
//
// Why LocalCartesian and not the devkit's Mercator: the recipe uses the
// equatorial radius a for both axes with scale cos(lat0), while the true east
// scale is N cos(lat) and the north scale is M. Measured in kitti_test.cc
// (KittiRawGeodesy) at lat 49.0112, lon 8.4229 with geodesic points 1 km away:
// LocalCartesian's distance matches the geodesic to 1e-6 m; the Mercator
// recipe is short by 1.909 m east (-0.1909 % = a/N - 1) and long by 1.075 m
// north (+0.1075 % = a/M - 1 plus the sec(lat) growth over the step), and its
// z is 0.078 m high (no curvature): a scale error comparable to good VO drift
// on KITTI. It also ignores the altitude in the east scale (a/(N+h)).
//
// Timestamps "YYYY-MM-DD HH:MM:SS.fffffffff" are read as UTC (the files state
// no zone) and converted with integer calendar arithmetic to ns since the
// Unix epoch; t_ns comes from the camera's timestamps.txt.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "loaders/loader.h"
#include "metrics/pose.h"

namespace vo {

// "2011-09-26 13:02:25.964389445" -> ns since 1970-01-01 00:00:00 UTC; 0 to 9
// fraction digits. std::nullopt for anything else (bad field, out-of-range
// month/day/hour/minute/second).
std::optional<std::int64_t> ParseKittiRawTimestamp(std::string_view text);

// Days since 1970-01-01 of a proleptic Gregorian date (no time-zone functions).
std::int64_t DaysFromCivil(std::int64_t year, unsigned month, unsigned day);

// The first six of the 30 OXTS values (the rest is not needed for poses).
struct OxtsPacket {
  double lat = 0, lon = 0, alt = 0;  // degrees, degrees, metres (WGS84)
  double roll = 0, pitch = 0, yaw = 0;  // radians
};
// One oxts/data/*.txt file: one line of exactly 30 numbers.
OxtsPacket ReadOxtsPacket(const std::filesystem::path& path);

// R_enu_imu = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d OxtsRotation(const OxtsPacket& packet);

// The devkit's scaled spherical Mercator (latlonToMercator.m), er = 6378137 m:
// (scale lon pi er / 180, scale er ln tan((90 + lat) pi / 360), alt), scale = cos(lat0).
Eigen::Vector3d DevkitMercatorPosition(double lat_deg, double lon_deg, double alt, double lat0_deg);

enum class OxtsPositionModel { kLocalCartesian, kDevkitMercator };

// T_enu_imu for every packet, positions relative to packet 0 (LocalCartesian
// origin, or Mercator minus its first value).
std::vector<Rigid3d> OxtsToImuPoses(const std::vector<OxtsPacket>& packets, OxtsPositionModel model);

class KittiRawLoader : public DatasetLoader {
 public:
  KittiRawLoader(const std::filesystem::path& root, const LoaderOptions& options);

  std::string name() const override { return "kitti_raw"; }
  const std::filesystem::path& root() const override { return root_; }
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

 private:
  std::filesystem::path root_;
  std::string camera_ = "image_00";
  bool world_enu_ = false;
  OxtsPositionModel position_ = OxtsPositionModel::kLocalCartesian;
};

// True when some <root>/<YYYY_MM_DD>/calib_cam_to_cam.txt exists.
bool DetectKittiRaw(const std::filesystem::path& root);
LoaderRegistration KittiRawRegistration();

}  // namespace vo
