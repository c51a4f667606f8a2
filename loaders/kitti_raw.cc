#include "loaders/kitti_raw.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

#include <GeographicLib/Geocentric.hpp>
#include <GeographicLib/LocalCartesian.hpp>

#include "loaders/calib_parsers.h"
#include "loaders/kitti_odometry.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

constexpr std::uintmax_t kMaxOxtsPacketBytes = 64 * 1024;
// A drive's timestamps.txt: 30 bytes a frame; the longest raw drive has ~5000.
constexpr std::uint64_t kMaxTimestampsBytes = std::uint64_t{256} << 20;

bool IsDigits(std::string_view text) {
  if (text.empty()) return false;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// "YYYY_MM_DD"
bool IsDateFolder(const std::string& name) {
  return name.size() == 10 && IsDigits(std::string_view(name).substr(0, 4)) && name[4] == '_' &&
         IsDigits(std::string_view(name).substr(5, 2)) && name[7] == '_' &&
         IsDigits(std::string_view(name).substr(8, 2));
}

// "<date>_drive_<NNNN>": the date part, or "" when `id` is not of that form.
std::string DateOfDrive(const std::string& id) {
  if (id.size() != 21 || !IsDateFolder(id.substr(0, 10)) || id.compare(10, 7, "_drive_") != 0 ||
      !IsDigits(std::string_view(id).substr(17, 4))) {
    return "";
  }
  return id.substr(0, 10);
}

int ParseFixedDigits(std::string_view text) {
  int value = 0;
  for (char c : text) value = value * 10 + (c - '0');
  return value;
}

std::vector<ConditionTag> KittiRawTags() { return KittiKarlsruheTags("KITTI raw drives are daytime dry Karlsruhe"); }

// timestamps.txt: one wall-clock string per line.
std::vector<std::int64_t> ReadTimestamps(const fs::path& path, std::vector<std::string>* texts) {
  std::istringstream in{std::string(WithoutUtf8Bom(
      ReadWholeFile(path, kMaxTimestampsBytes, "timestamps 'YYYY-MM-DD HH:MM:SS.fffffffff', one per line")))};
  std::vector<std::int64_t> t_ns;
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
    if (line.empty()) continue;
    const std::optional<std::int64_t> ns = ParseKittiRawTimestamp(line);
    if (!ns) {
      throw InputError(path.string(), line_number,
                       "'" + line + "' is not a timestamp; expected 'YYYY-MM-DD HH:MM:SS.fffffffff' between the years 1678 and 2261");
    }
    t_ns.push_back(*ns);
    if (texts != nullptr) texts->push_back(line);
  }
  if (t_ns.empty()) throw InputError(path.string() + ": no timestamps; expected one per frame");
  return t_ns;
}

Rigid3d RotationOnly(const Eigen::Matrix3d& r) { return Rigid3d(r, Eigen::Vector3d::Zero()); }

}  // namespace

std::int64_t DaysFromCivil(std::int64_t year, unsigned month, unsigned day) {
  // Shift the year to start in March so the leap day is the last day of the year.
  year -= month <= 2 ? 1 : 0;
  const std::int64_t era = (year >= 0 ? year : year - 399) / 400;
  const std::int64_t year_of_era = year - era * 400;
  const std::int64_t month_from_march = month > 2 ? month - 3 : month + 9;
  const std::int64_t day_of_year = (153 * month_from_march + 2) / 5 + day - 1;
  const std::int64_t day_of_era = year_of_era * 365 + year_of_era / 4 - year_of_era / 100 + day_of_year;
  return era * 146097 + day_of_era - 719468;
}

std::optional<std::int64_t> ParseKittiRawTimestamp(std::string_view text) {
  // YYYY-MM-DD HH:MM:SS[.f{1,9}]
  if (text.size() < 19 || text[4] != '-' || text[7] != '-' || text[10] != ' ' || text[13] != ':' ||
      text[16] != ':') {
    return std::nullopt;
  }
  const std::string_view fields[] = {text.substr(0, 4),  text.substr(5, 2),  text.substr(8, 2),
                                     text.substr(11, 2), text.substr(14, 2), text.substr(17, 2)};
  for (std::string_view field : fields) {
    if (!IsDigits(field)) return std::nullopt;
  }
  const int year = ParseFixedDigits(fields[0]);
  const int month = ParseFixedDigits(fields[1]);
  const int day = ParseFixedDigits(fields[2]);
  const int hour = ParseFixedDigits(fields[3]);
  const int minute = ParseFixedDigits(fields[4]);
  const int second = ParseFixedDigits(fields[5]);
  static constexpr int kDaysInMonth[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (month < 1 || month > 12) return std::nullopt;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  const int month_days = kDaysInMonth[month - 1] + (month == 2 && leap ? 1 : 0);
  if (day < 1 || day > month_days || hour > 23 || minute > 59 || second > 60) return std::nullopt;
  std::int64_t fraction_ns = 0;
  if (text.size() > 19) {
    const std::string_view fraction = text.substr(20);
    if (text[19] != '.' || fraction.size() > 9 || !IsDigits(fraction)) return std::nullopt;
    for (std::size_t i = 0; i < 9; ++i) fraction_ns = fraction_ns * 10 + (i < fraction.size() ? fraction[i] - '0' : 0);
  }
  const std::int64_t days = DaysFromCivil(year, static_cast<unsigned>(month), static_cast<unsigned>(day));
  const std::int64_t seconds = days * 86400 + hour * 3600 + minute * 60 + second;
  // Nanoseconds since 1970 in an int64 reach the years 1677..2262; a stamp
  // outside them is no recording (and would overflow: the fuzzer's year 1201).
  std::int64_t ns = 0;
  if (__builtin_mul_overflow(seconds, std::int64_t{1'000'000'000}, &ns) || __builtin_add_overflow(ns, fraction_ns, &ns)) {
    return std::nullopt;
  }
  return ns;
}

OxtsPacket ReadOxtsPacket(const fs::path& path) {
  std::istringstream in{std::string(
      WithoutUtf8Bom(ReadWholeFile(path, kMaxOxtsPacketBytes, "an OXTS packet, one line of 30 numbers")))};
  std::string line;
  std::size_t line_number = 0;
  std::vector<double> values;
  while (std::getline(in, line)) {
    ++line_number;
    std::istringstream tokens(line);
    std::string token;
    if (!(tokens >> token)) continue;
    if (!values.empty()) throw InputError(path.string(), line_number, "a second data line; expected one OXTS line");
    do {
      double value = 0;
      const char* begin = token.data();
      const char* end = begin + token.size();
      const auto [ptr, ec2] = std::from_chars(begin, end, value);
      if (ec2 != std::errc() || ptr != end || !std::isfinite(value)) {
        throw InputError(path.string(), line_number, "'" + token + "' is not a finite number; expected 30 numbers");
      }
      values.push_back(value);
    } while (tokens >> token && values.size() <= 30);
    if (values.size() != 30) {
      throw InputError(path.string(), line_number,
                       "found " + std::string(values.size() > 30 ? "more than 30" : std::to_string(values.size())) +
                           " numbers; expected 30 (OXTS packet: lat lon alt roll pitch yaw ... orimode)");
    }
  }
  if (values.empty()) throw InputError(path.string() + ": empty; expected one line of 30 OXTS numbers");
  OxtsPacket packet{values[0], values[1], values[2], values[3], values[4], values[5]};
  if (std::abs(packet.lat) > 90 || std::abs(packet.lon) > 180 || std::abs(packet.alt) > kMaxAbsPositionM) {
    throw InputError(path.string(), 1,
                     "lat " + std::to_string(packet.lat) + ", lon " + std::to_string(packet.lon) + ", alt " +
                         NumberText(packet.alt) +
                         "; expected WGS84 degrees (|lat| <= 90, |lon| <= 180) and |alt| <= 1e9 m");
  }
  return packet;
}

Eigen::Matrix3d OxtsRotation(const OxtsPacket& packet) {
  return (Eigen::AngleAxisd(packet.yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(packet.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(packet.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d DevkitMercatorPosition(double lat_deg, double lon_deg, double alt, double lat0_deg) {
  constexpr double kEarthRadius = 6378137.0;
  const double pi = std::numbers::pi;
  const double scale = std::cos(lat0_deg * pi / 180.0);
  return Eigen::Vector3d(scale * lon_deg * pi * kEarthRadius / 180.0,
                         scale * kEarthRadius * std::log(std::tan((90.0 + lat_deg) * pi / 360.0)), alt);
}

std::vector<Rigid3d> OxtsToImuPoses(const std::vector<OxtsPacket>& packets, OxtsPositionModel model) {
  std::vector<Rigid3d> poses;
  if (packets.empty()) return poses;
  poses.reserve(packets.size());
  const OxtsPacket& first = packets.front();
  const GeographicLib::LocalCartesian enu(first.lat, first.lon, first.alt, GeographicLib::Geocentric::WGS84());
  const Eigen::Vector3d mercator0 = DevkitMercatorPosition(first.lat, first.lon, first.alt, first.lat);
  for (const OxtsPacket& packet : packets) {
    Eigen::Vector3d position;
    if (model == OxtsPositionModel::kLocalCartesian) {
      enu.Forward(packet.lat, packet.lon, packet.alt, position.x(), position.y(), position.z());
    } else {
      position = DevkitMercatorPosition(packet.lat, packet.lon, packet.alt, first.lat) - mercator0;
    }
    poses.emplace_back(OxtsRotation(packet), position);
  }
  return poses;
}

KittiRawLoader::KittiRawLoader(const fs::path& root, const LoaderOptions& options)
    : root_(fs::weakly_canonical(fs::absolute(root))) {
  for (const auto& [key, value] : options) {
    if (key == "camera") {
      if (value != "image_00" && value != "image_01" && value != "image_02" && value != "image_03") {
        throw InputError("kitti_raw loader: camera=" + value + "; expected image_00, image_01, image_02 or image_03");
      }
      camera_ = value;
    } else if (key == "world") {
      if (value != "first_camera" && value != "enu") {
        throw InputError("kitti_raw loader: world=" + value + "; expected first_camera or enu");
      }
      world_enu_ = value == "enu";
    } else if (key == "position") {
      if (value != "local_cartesian" && value != "devkit_mercator") {
        throw InputError("kitti_raw loader: position=" + value + "; expected local_cartesian or devkit_mercator");
      }
      position_ = value == "devkit_mercator" ? OxtsPositionModel::kDevkitMercator : OxtsPositionModel::kLocalCartesian;
    } else {
      throw InputError("kitti_raw loader: unknown option '" + key + "'; expected camera=, world= or position=");
    }
  }
}

std::vector<SequenceInfo> KittiRawLoader::ListSequences() const {
  std::vector<SequenceInfo> infos;
  std::error_code ec;
  std::vector<fs::path> dates;
  for (const fs::directory_entry& entry : fs::directory_iterator(root_, ec)) {
    if (entry.is_directory(ec) && IsDateFolder(entry.path().filename().string())) dates.push_back(entry.path());
  }
  std::sort(dates.begin(), dates.end());
  for (const fs::path& date_dir : dates) {
    std::vector<std::string> ids;
    for (const fs::directory_entry& entry : fs::directory_iterator(date_dir, ec)) {
      const std::string name = entry.path().filename().string();
      constexpr std::string_view kSync = "_sync";
      if (!entry.is_directory(ec) || name.size() <= kSync.size() ||
          name.compare(name.size() - kSync.size(), kSync.size(), kSync) != 0) {
        continue;
      }
      const std::string id = name.substr(0, name.size() - kSync.size());
      if (DateOfDrive(id) == date_dir.filename().string()) ids.push_back(id);
    }
    std::sort(ids.begin(), ids.end());
    for (const std::string& id : ids) {
      SequenceInfo info;
      info.id = id;
      info.split = "raw";
      info.has_gt = fs::is_directory(date_dir / (id + "_sync") / "oxts" / "data", ec);
      info.tags = KittiRawTags();
      infos.push_back(std::move(info));
    }
  }
  return infos;
}

Sequence KittiRawLoader::LoadSequence(const std::string& id) const {
  const std::string date = DateOfDrive(id);
  if (date.empty()) {
    throw InputError("kitti_raw: unknown sequence '" + id + "'; expected <YYYY_MM_DD>_drive_<NNNN>");
  }
  const fs::path date_dir = root_ / date;
  const fs::path drive_dir = date_dir / (id + "_sync");
  std::error_code ec;
  if (!fs::is_directory(drive_dir, ec)) {
    throw InputError(drive_dir.string() + ": not a directory; expected the synced drive " + id);
  }
  const std::size_t camera_index = static_cast<std::size_t>(camera_.back() - '0');

  const KittiRawCamToCam cam_to_cam = ReadKittiRawCamToCam(RequireInsideRoot(root_, date_dir / "calib_cam_to_cam.txt"));
  const std::optional<Matrix34d>& P = cam_to_cam.P_rect[camera_index];
  if (!P) {
    throw InputError(cam_to_cam.path + ": no P_rect_0" + std::to_string(camera_index) +
                     " line; expected the rectified projection of " + camera_);
  }
  const Rigid3d velo_from_imu = ReadKittiRawRigid(RequireInsideRoot(root_, date_dir / "calib_imu_to_velo.txt"));
  const Rigid3d cam0unrect_from_velo = ReadKittiRawRigid(RequireInsideRoot(root_, date_dir / "calib_velo_to_cam.txt"));
  // Every rectified camera shares R_rect_00; they differ by the translation in P_rect_0X.
  const Rigid3d camx_from_imu =
      CamiFromCam0(*P) * RotationOnly(*cam_to_cam.R_rect[0]) * cam0unrect_from_velo * velo_from_imu;
  const Rigid3d imu_from_camx = camx_from_imu.Inverse();

  const fs::path camera_dir = drive_dir / camera_;
  std::vector<std::string> source_times;
  const std::vector<std::int64_t> t_ns = ReadTimestamps(RequireInsideRoot(root_, camera_dir / "timestamps.txt"), &source_times);
  const std::size_t frame_count = t_ns.size();
  const fs::path image_dir = camera_dir / "data";
  if (!fs::is_directory(image_dir, ec)) {
    throw InputError(image_dir.string() + ": not a directory; expected the images of camera " + camera_);
  }
  CheckNumberedFiles(image_dir, 10, ".png", frame_count, camera_dir / "timestamps.txt");

  const fs::path oxts_dir = drive_dir / "oxts";
  const std::vector<std::int64_t> oxts_t_ns = ReadTimestamps(RequireInsideRoot(root_, oxts_dir / "timestamps.txt"), nullptr);
  if (oxts_t_ns.size() != frame_count) {
    throw InputError((oxts_dir / "timestamps.txt").string() + ": " + std::to_string(oxts_t_ns.size()) +
                     " packets; expected " + std::to_string(frame_count) + ", one per image of " +
                     (camera_dir / "timestamps.txt").string() + " (a _sync drive)");
  }
  CheckNumberedFiles(oxts_dir / "data", 10, ".txt", frame_count, oxts_dir / "timestamps.txt");
  std::vector<OxtsPacket> packets;
  packets.reserve(frame_count);
  for (std::size_t i = 0; i < frame_count; ++i) {
    packets.push_back(ReadOxtsPacket(RequireInsideRoot(root_, oxts_dir / "data" / NumberedFileName(i, 10, ".txt"))));
  }
  const std::vector<Rigid3d> enu_from_imu = OxtsToImuPoses(packets, position_);

  Sequence sequence;
  sequence.dataset = "kitti_raw";
  sequence.id = id;
  sequence.split = "raw";
  const ImageSize size = ReadPngSize(RequireInsideRoot(root_, image_dir / NumberedFileName(0, 10, ".png")));
  sequence.camera = CameraFromProjection(*P, size.width, size.height);
  sequence.tags = KittiRawTags();
  sequence.camera_height = KittiCameraHeight();
  sequence.has_gt = true;
  sequence.metadata["camera_folder"] = camera_;
  sequence.metadata["date"] = date;
  sequence.metadata["oxts_origin"] = {{"lat", packets[0].lat}, {"lon", packets[0].lon}, {"alt", packets[0].alt}};
  sequence.metadata["position_model"] =
      position_ == OxtsPositionModel::kLocalCartesian ? "GeographicLib LocalCartesian (WGS84)" : "devkit Mercator";
  sequence.metadata["world_frame"] =
      world_enu_ ? "ENU at the first OXTS packet (x east, y north, z up)" : "rectified " + camera_ + " of frame 0";
  sequence.metadata["time_reference"] = "UTC assumed (timestamps.txt states no zone), ns since the Unix epoch";

  const Rigid3d world_from_enu =
      world_enu_ ? Rigid3d() : (enu_from_imu[0] * imu_from_camx).Inverse();
  sequence.frames.resize(frame_count);
  for (std::size_t i = 0; i < frame_count; ++i) {
    Frame& frame = sequence.frames[i];
    frame.index = static_cast<std::int64_t>(i);
    frame.t_ns = t_ns[i];
    frame.source_time = source_times[i];
    frame.image_path = RequireInsideRoot(root_, image_dir / NumberedFileName(i, 10, ".png")).string();
    frame.T_world_cam = world_from_enu * enu_from_imu[i] * imu_from_camx;
  }
  return sequence;
}

bool DetectKittiRaw(const fs::path& root) {
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(root, ec)) {
    if (IsDateFolder(entry.path().filename().string()) &&
        fs::is_regular_file(entry.path() / "calib_cam_to_cam.txt", ec)) {
      return true;
    }
  }
  return false;
}

LoaderRegistration KittiRawRegistration() {
  return {"kitti_raw", "KITTI raw drives: <date>/<date>_drive_NNNN_sync with OXTS ground truth", DetectKittiRaw,
          [](const fs::path& root, const LoaderOptions& options) -> std::unique_ptr<DatasetLoader> {
            return std::make_unique<KittiRawLoader>(root, options);
          }};
}

}  // namespace vo
