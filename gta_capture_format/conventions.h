#pragma once

// GTA V -> toolkit conventions: camera pose, intrinsics, condition tags.
//
// GTA world: right-handed, metres, x east, y north, z up. A GTA camera's own
// axes: x right, y forward (the viewing direction), z up. Rotations are Euler
// angles in degrees, stored as the game does: (x, y, z) = (pitch, roll, yaw);
// yaw 0 looks north (+y), yaw 90 looks west (counter-clockwise seen from above);
// pitch > 0 looks up; roll > 0 lowers the camera's right side.
//
// The game's rotation "order" argument (GET_CAM_ROT, GET_ENTITY_ROTATION...)
// is kept with the angles. Order names read as a matrix product applied to
// column vectors: "ZXY" means R_world_local = Rz(yaw) * Rx(pitch) * Ry(roll),
// with Ra the right-handed rotation about world axis a.
//
// Checked on the real GTAVisionExport record in the shared fixtures (see the
// conventions test): its view matrix equals the Euler path with order 0 (ZYX)
// and positive roll to 1e-15 (it was computed from camera_rot by the capture
// postprocessing), order 2 (ZXY) to 2.6e-6 there (pitch is 0.015 deg), and the
// opposite roll sign is 2e-2 off.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

#include "metrics/pose.h"

namespace vo {

// The game's numbering (citizenfx natives, GET_ENTITY_ROTATION).
enum class GtaRotationOrder { kZYX = 0, kYZX = 1, kZXY = 2, kXZY = 3, kYXZ = 4, kXYZ = 5 };

// 0..5, or nullopt.
std::optional<GtaRotationOrder> GtaRotationOrderFromInt(long long value);
// "ZYX", "YZX", "ZXY", "XZY", "YXZ", "XYZ" (upper case), or nullopt.
std::optional<GtaRotationOrder> GtaRotationOrderFromName(std::string_view name);
std::string GtaRotationOrderName(GtaRotationOrder order);

// GTA camera-local axes (x right, y forward, z up) -> GTA world.
// rotation_deg = (pitch, roll, yaw) as stored by the game.
Eigen::Matrix3d GtaLocalToWorldRotation(const Eigen::Vector3d& rotation_deg, GtaRotationOrder order);

// Camera-to-world pose in OpenCV camera axes (x right, y down, z forward)
// with the GTA world as the world frame: R = R_world_local * M, where M maps
// OpenCV axes into GTA camera axes (x_cv = x, y_cv = -z, z_cv = y), and the
// translation is the camera position in metres.
Rigid3d GtaCameraToWorld(const Eigen::Vector3d& position_m, const Eigen::Vector3d& rotation_deg,
                         GtaRotationOrder order);

// The inverse of GtaLocalToWorldRotation (for writers that plan poses in
// toolkit axes): (pitch, roll, yaw) in degrees with the middle angle of the
// order in [-90, 90] and the others in (-180, 180]. At the gimbal lock (middle
// angle +-90) the last angle of the order is set to 0.
Eigen::Vector3d GtaEulerFromLocalToWorld(const Eigen::Matrix3d& r_world_local, GtaRotationOrder order);
// Same from a camera-to-world pose in OpenCV camera axes (undoes the axis change M).
Eigen::Vector3d GtaEulerFromCameraToWorld(const Rigid3d& T_world_cam, GtaRotationOrder order);

// The same pose from a game-style view matrix V (world -> view space, view x
// right, y up, looking down -z; V acts on column vectors [x y z 1]^T). The
// layout is taken from the data: a matrix whose last row is (0, 0, 0, 1) is
// used as is, one whose last column is (0, 0, 0, 1)^T with a non-zero last row
// is transposed first (a row-vector / DirectX-memory-order dump). Tolerates
// float32 rounding (orthonormality within 1e-4). Throws InputError naming
// `origin` when neither layout fits or the 3x3 block is not a rotation.
Rigid3d GtaCameraToWorldFromViewMatrix(const Eigen::Matrix4d& view, const std::string& origin);

// Pinhole intrinsics from the vertical field of view (the game's FOV is
// vertical): fy = (H/2) / tan(fov_v/2), fx = fy (square pixels), cx = W/2,
// cy = H/2 (pixel-edge convention: the image spans [0, W] x [0, H]).
struct GtaIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
};
// Throws InputError naming `origin` when fov is outside (0, 180) or the size is not positive.
GtaIntrinsics GtaIntrinsicsFromVerticalFov(double fov_v_deg, int width, int height, const std::string& origin);

// Game weather names -> the toolkit's weather tag. The one table lives in
// conventions.cc. Accepts the native names (EXTRASUNNY, CLEAR, ...; any case)
// and the ScriptHookVDotNet enum names GTAVisionExport writes (ExtraSunny,
// Raining, ThunderStorm, Snowing, Christmas, ...).
struct GtaWeather {
  std::string native_name;  // canonical native name, e.g. "THUNDER"
  std::string weather_tag;  // clear, cloudy, rain, snow, fog, wet_after_rain
};
std::optional<GtaWeather> LookupGtaWeather(std::string_view game_weather);

// Time of day tag from the game clock hour (0..23): night [20, 5), dawn
// [5, 7), day [7, 18), dusk [18, 20). Hours outside 0..23 give "".
std::string GtaTimeOfDayFromHour(int hour);
// "HH:MM" or "HH:MM:SS" (00..23, 00..59, 00..59) -> seconds since midnight, or nullopt.
std::optional<int> ParseGtaGameClock(std::string_view text);

}  // namespace vo
