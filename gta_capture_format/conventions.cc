#include "gta_capture_format/conventions.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "util/input_error.h"

namespace vo {
namespace {

constexpr std::array<const char*, 6> kOrderNames = {"ZYX", "YZX", "ZXY", "XZY", "YXZ", "XYZ"};

Eigen::Matrix3d AxisRotation(char axis, double degrees) {
  const double radians = degrees * M_PI / 180.0;
  const Eigen::Vector3d unit = axis == 'X'   ? Eigen::Vector3d::UnitX()
                               : axis == 'Y' ? Eigen::Vector3d::UnitY()
                                             : Eigen::Vector3d::UnitZ();
  return Eigen::AngleAxisd(radians, unit).toRotationMatrix();
}

std::string Upper(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

// The one weather table. Native names first, then the ScriptHookVDotNet
// enum spellings (upper-cased) that GTAVisionExport stores. NEUTRAL is a
// clear sky with a neutral grade; HALLOWEEN a dark, foggy sky.
struct WeatherRow {
  const char* name;
  const char* native_name;
  const char* tag;
};
constexpr WeatherRow kWeatherTable[] = {
    {"EXTRASUNNY", "EXTRASUNNY", "clear"},
    {"CLEAR", "CLEAR", "clear"},
    {"NEUTRAL", "NEUTRAL", "clear"},
    {"CLOUDS", "CLOUDS", "cloudy"},
    {"OVERCAST", "OVERCAST", "cloudy"},
    {"RAIN", "RAIN", "rain"},
    {"THUNDER", "THUNDER", "rain"},
    {"CLEARING", "CLEARING", "wet_after_rain"},
    {"SMOG", "SMOG", "fog"},
    {"FOGGY", "FOGGY", "fog"},
    {"HALLOWEEN", "HALLOWEEN", "fog"},
    {"SNOW", "SNOW", "snow"},
    {"SNOWLIGHT", "SNOWLIGHT", "snow"},
    {"BLIZZARD", "BLIZZARD", "snow"},
    {"XMAS", "XMAS", "snow"},
    // ScriptHookVDotNet Weather enum names.
    {"RAINING", "RAIN", "rain"},
    {"THUNDERSTORM", "THUNDER", "rain"},
    {"SNOWING", "SNOW", "snow"},
    {"CHRISTMAS", "XMAS", "snow"},
};

}  // namespace

std::optional<GtaRotationOrder> GtaRotationOrderFromInt(long long value) {
  if (value < 0 || value > 5) return std::nullopt;
  return static_cast<GtaRotationOrder>(value);
}

std::optional<GtaRotationOrder> GtaRotationOrderFromName(std::string_view name) {
  for (std::size_t i = 0; i < kOrderNames.size(); ++i) {
    if (name == kOrderNames[i]) return static_cast<GtaRotationOrder>(i);
  }
  return std::nullopt;
}

std::string GtaRotationOrderName(GtaRotationOrder order) { return kOrderNames[static_cast<std::size_t>(order)]; }

Eigen::Matrix3d GtaLocalToWorldRotation(const Eigen::Vector3d& rotation_deg, GtaRotationOrder order) {
  const std::string name = GtaRotationOrderName(order);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (const char axis : name) {
    // x = pitch, y = roll, z = yaw: the angle index is the axis index.
    r = r * AxisRotation(axis, rotation_deg[axis - 'X']);
  }
  return r;
}

Rigid3d GtaCameraToWorld(const Eigen::Vector3d& position_m, const Eigen::Vector3d& rotation_deg,
                         GtaRotationOrder order) {
  // Columns: the OpenCV camera axes expressed in GTA camera axes.
  Eigen::Matrix3d m;
  m << 1, 0, 0,  //
      0, 0, 1,   //
      0, -1, 0;
  return Rigid3d(GtaLocalToWorldRotation(rotation_deg, order) * m, position_m);
}

Eigen::Vector3d GtaEulerFromLocalToWorld(const Eigen::Matrix3d& r, GtaRotationOrder order) {
  // For R = A(a) B(b) C(c) with distinct axes (i, j, k) = axis indices of A, B, C:
  // sin b = s * R(i, k), where s = +1 for a cyclic (i, j, k) and -1 otherwise;
  // a = atan2(-s R(j, k), R(k, k)), c = atan2(-s R(i, j), R(i, i)).
  const std::string name = GtaRotationOrderName(order);
  const int i = name[0] - 'X', j = name[1] - 'X', k = name[2] - 'X';
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sin_b = std::clamp(s * r(i, k), -1.0, 1.0);
  double a = 0, b = std::asin(sin_b), c = 0;
  if (std::abs(sin_b) < 1.0 - 1e-12) {
    a = std::atan2(-s * r(j, k), r(k, k));
    c = std::atan2(-s * r(i, j), r(i, i));
  } else {
    // Gimbal lock: only a +- c is defined; put it all in a.
    a = std::atan2(s * r(k, j), r(j, j));
  }
  Eigen::Vector3d angles_deg;
  angles_deg[i] = a * 180.0 / M_PI;
  angles_deg[j] = b * 180.0 / M_PI;
  angles_deg[k] = c * 180.0 / M_PI;
  return angles_deg;
}

Eigen::Vector3d GtaEulerFromCameraToWorld(const Rigid3d& T_world_cam, GtaRotationOrder order) {
  Eigen::Matrix3d m;
  m << 1, 0, 0,  //
      0, 0, 1,   //
      0, -1, 0;
  return GtaEulerFromLocalToWorld(T_world_cam.rotation * m.transpose(), order);
}

Rigid3d GtaCameraToWorldFromViewMatrix(const Eigen::Matrix4d& view, const std::string& origin) {
  const Eigen::RowVector4d unit_row(0, 0, 0, 1);
  Eigen::Matrix4d v;
  if ((view.row(3) - unit_row).cwiseAbs().maxCoeff() <= 1e-6) {
    v = view;
  } else if ((view.col(3).transpose() - unit_row).cwiseAbs().maxCoeff() <= 1e-6) {
    v = view.transpose();
  } else {
    throw InputError(origin +
                     ": view matrix has neither a last row nor a last column (0, 0, 0, 1); "
                     "expected a rigid world-to-view transform");
  }
  const Eigen::Matrix3d r_view_world = v.topLeftCorner<3, 3>();
  if (!r_view_world.allFinite() || !v.col(3).allFinite() || !IsRotation(r_view_world, 1e-4)) {
    throw InputError(origin + ": view matrix 3x3 block is not a rotation (orthonormality error " +
                     std::to_string(OrthonormalityError(r_view_world)) + "); expected a rigid transform");
  }
  // View axes (x right, y up, z backward) -> OpenCV axes flips y and z.
  const Eigen::Matrix3d r_world_view = r_view_world.transpose();
  const Eigen::Matrix3d r_world_cam = r_world_view * Eigen::Vector3d(1, -1, -1).asDiagonal();
  return Rigid3d(r_world_cam, -(r_world_view * v.block<3, 1>(0, 3)));
}

GtaIntrinsics GtaIntrinsicsFromVerticalFov(double fov_v_deg, int width, int height, const std::string& origin) {
  if (!(fov_v_deg > 0.0 && fov_v_deg < 180.0)) {
    throw InputError(origin + ": vertical FOV " + std::to_string(fov_v_deg) + " deg; expected a value in (0, 180)");
  }
  if (width <= 0 || height <= 0) {
    throw InputError(origin + ": image size " + std::to_string(width) + "x" + std::to_string(height) +
                     "; expected positive width and height");
  }
  GtaIntrinsics k;
  k.fy = (0.5 * height) / std::tan(0.5 * fov_v_deg * M_PI / 180.0);
  k.fx = k.fy;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  return k;
}

std::optional<GtaWeather> LookupGtaWeather(std::string_view game_weather) {
  const std::string key = Upper(game_weather);
  for (const WeatherRow& row : kWeatherTable) {
    if (key == row.name) return GtaWeather{row.native_name, row.tag};
  }
  return std::nullopt;
}

std::string GtaTimeOfDayFromHour(int hour) {
  if (hour < 0 || hour > 23) return "";
  if (hour >= 20 || hour < 5) return "night";
  if (hour < 7) return "dawn";
  if (hour < 18) return "day";
  return "dusk";
}

std::optional<int> ParseGtaGameClock(std::string_view text) {
  if (text.size() != 5 && text.size() != 8) return std::nullopt;
  auto two = [&](std::size_t at, int max) -> std::optional<int> {
    if (!std::isdigit(static_cast<unsigned char>(text[at])) ||
        !std::isdigit(static_cast<unsigned char>(text[at + 1]))) {
      return std::nullopt;
    }
    const int value = (text[at] - '0') * 10 + (text[at + 1] - '0');
    if (value > max) return std::nullopt;
    return value;
  };
  const auto hours = two(0, 23);
  const auto minutes = text[2] == ':' ? two(3, 59) : std::nullopt;
  std::optional<int> seconds = 0;
  if (text.size() == 8) seconds = text[5] == ':' ? two(6, 59) : std::nullopt;
  if (!hours || !minutes || !seconds) return std::nullopt;
  return *hours * 3600 + *minutes * 60 + *seconds;
}

}  // namespace vo
