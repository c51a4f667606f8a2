#include "gta_capture_format/validator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <span>
#include <string_view>
#include <set>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/conventions.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo {
namespace fs = std::filesystem;

namespace {

std::string Fixed(double value, int digits = 1) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

// The controlled tag vocabulary (location is free text).
struct Vocabulary {
  const char* key;
  std::vector<std::string> values;
};
const std::vector<Vocabulary>& TagVocabulary() {
  static const std::vector<Vocabulary> vocabulary = {
      {"weather", {"clear", "cloudy", "rain", "snow", "fog", "wet_after_rain"}},
      {"time_of_day", {"night", "dawn", "day", "dusk"}},
      {"road", {"on_road", "off_road"}},
      {"terrain",
       {"urban", "suburban", "highway", "rural", "desert", "mountain", "forest", "beach", "dirt_track", "tunnel",
        "snowfield"}},
      {"lens", {"clean", "raindrops", "dirt"}},
      {"lighting", {"normal", "strong_light", "low_sun"}},
  };
  return vocabulary;
}

std::string Join(const std::vector<std::string>& values) {
  std::string out;
  for (const std::string& v : values) out += (out.empty() ? "" : ", ") + v;
  return out;
}

class Issues {
 public:
  explicit Issues(ValidationReport& report) : report_(report) {}
  void Error(const fs::path& file, std::size_t line, std::int64_t frame, const std::string& message) {
    report_.issues.push_back({IssueSeverity::kError, file.string(), line, frame, message});
  }
  void Warning(const fs::path& file, std::size_t line, std::int64_t frame, const std::string& message) {
    report_.issues.push_back({IssueSeverity::kWarning, file.string(), line, frame, message});
  }
  void FromInputError(const InputError& e) {
    std::string message = e.what();
    const std::string prefix = e.line() == 0 ? e.file() + ": " : e.file() + ":" + std::to_string(e.line()) + ": ";
    if (!e.file().empty() && message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    Error(e.file(), e.line(), -1, message);
  }

 private:
  ValidationReport& report_;
};

double WrapDegrees(double degrees) {
  double wrapped = std::fmod(degrees + 180.0, 360.0);
  if (wrapped < 0) wrapped += 360.0;
  return wrapped - 180.0;
}

void CheckManifest(const GtaClip& clip, std::size_t num_frames, const fs::path& file, Issues& issues) {
  if (!(clip.rate_hz > 0 && clip.rate_hz <= 1000)) {
    issues.Error(file, 0, -1, "rate_hz " + Fixed(clip.rate_hz, 3) + "; expected a rate in (0, 1000] Hz");
  } else if (std::abs(clip.duration_s - static_cast<double>(num_frames) / clip.rate_hz) > 1.0 / clip.rate_hz) {
    issues.Warning(file, 0, -1,
                   "duration_s " + Fixed(clip.duration_s, 3) + " but num_frames / rate_hz = " +
                       Fixed(static_cast<double>(num_frames) / clip.rate_hz, 3) + " s");
  }
  if (clip.frames.size() != num_frames) {
    issues.Error(file, 0, -1,
                 "num_frames " + std::to_string(num_frames) + " but frames.csv has " +
                     std::to_string(clip.frames.size()) + " rows");
  }
  if (clip.game_weather.empty()) {
    issues.Warning(file, 0, -1, "game_weather not recorded");
  } else if (const auto weather = LookupGtaWeather(clip.game_weather); !weather) {
    issues.Error(file, 0, -1,
                 "game_weather '" + clip.game_weather +
                     "' is not a GTA weather name; expected one of EXTRASUNNY, CLEAR, NEUTRAL, CLOUDS, OVERCAST, "
                     "RAIN, THUNDER, CLEARING, SMOG, FOGGY, HALLOWEEN, SNOW, SNOWLIGHT, BLIZZARD, XMAS");
  } else if (!clip.tags.weather.empty() && clip.tags.weather != weather->weather_tag) {
    issues.Warning(file, 0, -1,
                   "tags.weather '" + clip.tags.weather + "' but game_weather " + weather->native_name + " maps to '" +
                       weather->weather_tag + "'");
  }
  if (!clip.game_clock_start.empty() && !ParseGtaGameClock(clip.game_clock_start)) {
    issues.Error(file, 0, -1, "game_clock_start '" + clip.game_clock_start + "'; expected HH:MM:SS");
  }
  const std::array<std::pair<const char*, const std::string*>, 6> tags = {{{"weather", &clip.tags.weather},
                                                                           {"time_of_day", &clip.tags.time_of_day},
                                                                           {"road", &clip.tags.road},
                                                                           {"terrain", &clip.tags.terrain},
                                                                           {"lens", &clip.tags.lens},
                                                                           {"lighting", &clip.tags.lighting}}};
  for (const auto& [key, value] : tags) {
    if (value->empty()) continue;
    for (const Vocabulary& v : TagVocabulary()) {
      if (std::string(v.key) == key && std::find(v.values.begin(), v.values.end(), *value) == v.values.end()) {
        issues.Error(file, 0, -1, std::string("tags.") + key + " '" + *value + "'; expected one of " + Join(v.values));
      }
    }
  }
}

void CheckFrames(const GtaClip& clip, const fs::path& dir, Issues& issues) {
  const fs::path csv = dir / "frames.csv";
  static const std::vector<std::string> kStates = {"", "driving", "stopped", "reversing", "airborne", "crashed"};
  std::set<fs::path> referenced;
  for (std::size_t i = 0; i < clip.frames.size(); ++i) {
    const GtaFrame& f = clip.frames[i];
    const std::size_t line = i + 2;
    if (f.index != static_cast<std::int64_t>(i)) {
      issues.Error(csv, line, f.index,
                   "frame_idx " + std::to_string(f.index) + " at row " + std::to_string(i) + "; expected " +
                       std::to_string(i) + " (frames missing, repeated or out of order)");
    }
    if (i == 0 && f.t_ns < 0) issues.Error(csv, line, f.index, "t_ns " + std::to_string(f.t_ns) + "; expected >= 0");
    if (i > 0 && f.t_ns <= clip.frames[i - 1].t_ns) {
      issues.Error(csv, line, f.index,
                   "t_ns " + std::to_string(f.t_ns) + " not after the previous frame's " +
                       std::to_string(clip.frames[i - 1].t_ns) + "; expected strictly increasing clip time");
    }
    if (!(f.fov_v_deg > 0 && f.fov_v_deg < 180)) {
      issues.Error(csv, line, f.index, "fov_v_deg " + Fixed(f.fov_v_deg, 3) + "; expected a value in (0, 180)");
    }
    for (int a = 0; a < 3; ++a) {
      if (std::abs(f.rotation_deg[a]) > 720) {
        static const char* const kNames[] = {"cam_pitch_deg", "cam_roll_deg", "cam_yaw_deg"};
        issues.Warning(
            csv, line, f.index,
            std::string(kNames[a]) + " " + Fixed(f.rotation_deg[a], 3) + "; expected degrees within [-720, 720]");
      }
    }
    if (f.vehicle_speed_mps && *f.vehicle_speed_mps < 0) {
      issues.Error(csv, line, f.index, "veh_speed_mps " + Fixed(*f.vehicle_speed_mps, 3) + "; expected >= 0");
    }
    if (std::find(kStates.begin(), kStates.end(), f.vehicle_state) == kStates.end()) {
      issues.Error(csv, line, f.index,
                   "veh_state '" + f.vehicle_state +
                       "'; expected empty or one of driving, stopped, reversing, "
                       "airborne, crashed");
    }
    if (f.view_matrix) {
      try {
        const Rigid3d from_view = GtaCameraToWorldFromViewMatrix(*f.view_matrix, "view matrix");
        const Rigid3d from_euler = GtaCameraToWorld(f.position_m, f.rotation_deg, clip.rotation_order);
        const double angle_deg = RotationAngle(from_view.rotation.transpose() * from_euler.rotation) * 180.0 / M_PI;
        const double offset_m = (from_view.translation - from_euler.translation).norm();
        if (angle_deg > 0.05 || offset_m > 0.05) {
          issues.Warning(csv, line, f.index,
                         "view matrix and Euler pose (rotation order " + GtaRotationOrderName(clip.rotation_order) +
                             ") differ by " + Fixed(angle_deg, 3) + " deg and " + Fixed(offset_m, 3) + " m");
        }
      } catch (const InputError& e) {
        issues.Error(csv, line, f.index, e.what());
      }
    }
    // Images: inside the dataset, present and of the manifest size.
    const fs::path image = dir / f.image;
    referenced.insert(image.lexically_normal());
    try {
      RequireInsideRoot(GtaDatasetRootOfClip(dir), image);
    } catch (const InputError& e) {
      issues.Error(csv, line, f.index, "image " + f.image + ": " + e.what());
      continue;
    }
    std::error_code ec;
    if (!fs::exists(image, ec)) {
      issues.Error(csv, line, f.index, "image " + f.image + " missing");
      continue;
    }
    std::string why;
    const auto size = ReadImageHeaderSize(image, &why);
    if (!size) {
      issues.Error(image, 0, f.index, "image header unreadable: " + why);
    } else if (size->width != clip.width || size->height != clip.height) {
      issues.Error(image, 0, f.index,
                   "image " + f.image + " is " + std::to_string(size->width) + "x" + std::to_string(size->height) +
                       "; expected " + std::to_string(clip.width) + "x" + std::to_string(clip.height) +
                       " (clip.json width x height)");
    }
  }
  std::error_code ec;
  std::size_t unreferenced = 0;
  if (fs::is_directory(dir / "images", ec)) {
    for (const auto& entry : fs::directory_iterator(dir / "images", ec)) {
      if (entry.is_regular_file(ec) && !referenced.count(entry.path().lexically_normal())) ++unreferenced;
    }
  }
  if (unreferenced > 0) {
    issues.Warning(dir / "images", 0, -1,
                   std::to_string(unreferenced) + " image files not referenced by frames.csv (frames missing?)");
  }

  // Pose continuity: finite differences between consecutive frames.
  Eigen::Vector3d previous_velocity = Eigen::Vector3d::Zero();
  bool has_previous_velocity = false;
  for (std::size_t i = 1; i < clip.frames.size(); ++i) {
    const GtaFrame& a = clip.frames[i - 1];
    const GtaFrame& b = clip.frames[i];
    const double dt = static_cast<double>(b.t_ns - a.t_ns) * 1e-9;
    if (!(dt > 0)) {
      has_previous_velocity = false;
      continue;
    }
    const std::size_t line = i + 2;
    const Eigen::Vector3d velocity = (b.position_m - a.position_m) / dt;
    const double speed = velocity.norm();
    if (speed > kGtaMaxSpeedMps) {
      issues.Error(csv, line, b.index,
                   "camera moves " + Fixed((b.position_m - a.position_m).norm(), 2) + " m in " + Fixed(dt, 3) +
                       " s from frame " + std::to_string(a.index) + " (" + Fixed(speed) + " m/s); expected at most " +
                       Fixed(kGtaMaxSpeedMps) + " m/s (teleport or camera switch?)");
    }
    if (has_previous_velocity) {
      const double acceleration = (velocity - previous_velocity).norm() / dt;
      if (acceleration > kGtaMaxAccelerationMps2) {
        issues.Warning(csv, line, b.index,
                       "camera acceleration " + Fixed(acceleration) + " m/s^2; expected at most " +
                           Fixed(kGtaMaxAccelerationMps2) + " m/s^2");
      }
    }
    previous_velocity = velocity;
    has_previous_velocity = true;
    const double yaw_rate = std::abs(WrapDegrees(b.rotation_deg[2] - a.rotation_deg[2])) / dt;
    if (yaw_rate > kGtaMaxYawRateDegPerS) {
      issues.Warning(
          csv, line, b.index,
          "yaw rate " + Fixed(yaw_rate) + " deg/s; expected at most " + Fixed(kGtaMaxYawRateDegPerS) + " deg/s");
    }
  }
}

std::uint32_t BigEndian(const unsigned char* p, int bytes) {
  std::uint32_t value = 0;
  for (int i = 0; i < bytes; ++i) value = (value << 8) | p[i];
  return value;
}

std::string JpegProblem(std::span<const std::uint8_t> b) {
  const std::size_t n = b.size();
  std::size_t pos = 2;
  while (pos < n) {
    if (b[pos] != 0xFF) return "no JPEG marker at byte " + std::to_string(pos) + " (corrupt segment lengths)";
    while (pos < n && b[pos] == 0xFF) ++pos;
    if (pos >= n) break;
    const std::uint8_t marker = b[pos++];
    if (marker == 0xD9) return "";
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (pos + 2 > n) break;
    const std::size_t length = BigEndian(&b[pos], 2);
    if (length < 2) return "JPEG segment at byte " + std::to_string(pos - 2) + " has length " + std::to_string(length);
    if (pos + length > n) break;
    pos += length;
    if (marker != 0xDA) continue;
    // Entropy-coded data: 0xFF is followed by 0x00 (a stuffed byte) or a
    // restart marker inside it; any other marker ends it.
    while (true) {
      const auto* found = pos < n ? static_cast<const std::uint8_t*>(std::memchr(b.data() + pos, 0xFF, n - pos))
                                  : nullptr;
      if (found == nullptr) return "truncated JPEG: the file ends inside the compressed data, before the end-of-image marker";
      const std::size_t q = static_cast<std::size_t>(found - b.data());
      if (q + 1 >= n) return "truncated JPEG: the file ends inside the compressed data, before the end-of-image marker";
      const std::uint8_t next = b[q + 1];
      if (next == 0x00 || (next >= 0xD0 && next <= 0xD7)) {
        pos = q + 2;
      } else if (next == 0xFF) {
        pos = q + 1;
      } else {
        pos = q;
        break;
      }
    }
  }
  return "truncated JPEG: the file ends before the end-of-image marker (" + std::to_string(n) + " bytes)";
}

std::string PngProblem(std::span<const std::uint8_t> b) {
  const std::size_t n = b.size();
  std::size_t pos = 8;
  std::string last = "the signature";
  while (pos + 8 <= n) {
    const std::size_t length = BigEndian(&b[pos], 4);
    const std::string type(reinterpret_cast<const char*>(&b[pos + 4]), 4);
    if (length > 0x7fffffffu) return "PNG chunk " + type + " at byte " + std::to_string(pos) + " has an invalid length";
    if (pos + 12 + length > n) {
      return "truncated PNG: chunk " + type + " at byte " + std::to_string(pos) + " runs past the end of the file (" +
             std::to_string(n) + " bytes)";
    }
    if (type == "IEND") return "";
    last = "chunk " + type;
    pos += 12 + length;
  }
  return "truncated PNG: no IEND chunk; the file ends after " + last + " (" + std::to_string(n) + " bytes)";
}

}  // namespace

std::span<const std::uint8_t> AsBytes(std::string_view bytes) {
  return {reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()};
}

std::string ImageCompletenessProblem(std::span<const std::uint8_t> bytes) {
  static const std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return JpegProblem(bytes);
  if (bytes.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, bytes.begin())) return PngProblem(bytes);
  return "";
}

std::size_t ValidationReport::errors() const {
  return static_cast<std::size_t>(std::count_if(
      issues.begin(), issues.end(), [](const ValidationIssue& i) { return i.severity == IssueSeverity::kError; }));
}

std::size_t ValidationReport::warnings() const { return issues.size() - errors(); }

std::string ValidationReport::ToText() const {
  std::string out;
  for (const ValidationIssue& issue : issues) {
    out += issue.severity == IssueSeverity::kError ? "error " : "warning ";
    out += issue.file;
    if (issue.line > 0) out += ":" + std::to_string(issue.line);
    out += ": ";
    if (issue.frame >= 0) out += "frame " + std::to_string(issue.frame) + ": ";
    out += issue.message + "\n";
  }
  return out;
}

std::optional<ImageSize> ReadImageHeaderSize(const fs::path& path, std::string* why) {
  auto fail = [&](const std::string& reason) -> std::optional<ImageSize> {
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  std::optional<ReadableFile> opened;
  try {
    opened = ReadableFile::Open(path, "an image file");
  } catch (const InputError& e) {
    std::string message = e.what();
    const std::string prefix = path.string() + ": ";
    if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    return fail(message);
  }
  const ReadableFile& file = *opened;
  const std::uint64_t file_size = file.size();
  auto read = [&](std::uint64_t offset, unsigned char* out, std::size_t count) {
    return file.ReadSomeAt(offset, out, count) == count;
  };
  // The cheap screen reads the last bytes only; a file that fails it (cut
  // short, or with bytes after its end marker, which some cameras append)
  // is read whole and judged by the one completeness rule.
  auto whole_file_problem = [&]() -> std::string {
    constexpr std::uint64_t kMaxImageBytes = std::uint64_t{1} << 30;
    if (file_size > kMaxImageBytes) return "image file of " + std::to_string(file_size) + " bytes; expected at most 1 GiB";
    std::string bytes(static_cast<std::size_t>(file_size), '\0');
    if (!read(0, reinterpret_cast<unsigned char*>(bytes.data()), bytes.size())) return "image file unreadable";
    return ImageCompletenessProblem(AsBytes(bytes));
  };
  unsigned char head[24] = {};
  const std::size_t got = file.ReadSomeAt(0, head, sizeof(head));
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (got >= 24 && std::equal(kPng, kPng + 8, head)) {
    if (!std::equal(head + 12, head + 16, reinterpret_cast<const unsigned char*>("IHDR"))) {
      return fail("PNG without IHDR as its first chunk");
    }
    const std::uint32_t w = BigEndian(head + 16, 4), h = BigEndian(head + 20, 4);
    if (w == 0 || h == 0 || w > 1u << 20 || h > 1u << 20) return fail("PNG IHDR size out of range");
    // A PNG ends with its 12-byte IEND chunk; a file cut short (a copy
    // interrupted, a full disk) does not, although its header is intact.
    static const unsigned char kIend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
    unsigned char tail[12] = {};
    if (file_size < 24 + 12 || !read(file_size - 12, tail, 12) || !std::equal(kIend, kIend + 12, tail)) {
      if (const std::string problem = whole_file_problem(); !problem.empty()) return fail(problem);
    }
    return ImageSize{static_cast<int>(w), static_cast<int>(h)};
  }
  if (got < 4 || head[0] != 0xFF || head[1] != 0xD8) return fail("neither a JPEG (FFD8) nor a PNG signature");
  // A JPEG ends with the EOI marker FFD9 (a few encoders pad with zero bytes
  // after it); checked once its header has given the size, so that a broken
  // header is named as such. libjpeg decodes a truncated file with a warning,
  // filling the missing rows grey, so only the end tells a cut file.
  auto complete_jpeg = [&](ImageSize size) -> std::optional<ImageSize> {
    unsigned char tail[64] = {};
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(sizeof(tail), file_size));
    if (!read(file_size - n, tail, n)) return fail("JPEG tail unreadable");
    std::size_t end = n;
    while (end > 0 && tail[end - 1] == 0x00) --end;
    if (end < 2 || tail[end - 2] != 0xFF || tail[end - 1] != 0xD9) {
      if (const std::string problem = whole_file_problem(); !problem.empty()) return fail(problem);
    }
    return size;
  };
  // Walk the JPEG marker segments up to the first SOFn.
  std::uint64_t offset = 2;
  for (int segment = 0; segment < 4096; ++segment) {
    unsigned char marker[4];
    if (!read(offset, marker, 2)) return fail("JPEG ends before a SOF marker");
    if (marker[0] != 0xFF) return fail("JPEG marker expected at byte " + std::to_string(offset));
    if (marker[1] == 0xFF) {  // fill byte
      offset += 1;
      continue;
    }
    const unsigned char m = marker[1];
    if (m == 0x01 || (m >= 0xD0 && m <= 0xD8)) {  // standalone markers
      offset += 2;
      continue;
    }
    if (m == 0xD9 || m == 0xDA) return fail("JPEG reaches scan data or EOI before a SOF marker");
    if (!read(offset + 2, marker + 2, 2)) return fail("JPEG segment length truncated");
    const std::uint32_t length = BigEndian(marker + 2, 2);
    if (length < 2 || offset + 2 + length > file_size) return fail("JPEG segment length beyond the file");
    const bool is_sof = m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC;
    if (is_sof) {
      unsigned char sof[5];
      if (length < 7) return fail("JPEG SOF segment too short");
      if (!read(offset + 4, sof, 5)) return fail("JPEG SOF truncated");
      const std::uint32_t h = BigEndian(sof + 1, 2), w = BigEndian(sof + 3, 2);
      if (w == 0 || h == 0) return fail("JPEG SOF with zero width or height (DNL not supported)");
      return complete_jpeg(ImageSize{static_cast<int>(w), static_cast<int>(h)});
    }
    offset += 2 + length;
  }
  return fail("no SOF marker in the first 4096 JPEG segments");
}

ValidationReport ValidateGtaClip(const fs::path& dir) {
  ValidationReport report;
  Issues issues(report);
  std::error_code ec;
  bool structure_ok = true;
  for (const char* name : {"clip.json", "frames.csv"}) {
    if (!fs::is_regular_file(dir / name, ec)) {
      issues.Error(dir / name, 0, -1, "file missing; expected the clip's " + std::string(name));
      structure_ok = false;
    }
  }
  if (!fs::is_directory(dir / "images", ec)) issues.Error(dir / "images", 0, -1, "folder missing");
  if (!structure_ok) return report;
  GtaClip clip;
  std::size_t num_frames = 0;
  try {
    ReadGtaClipManifest(dir, &num_frames);
    clip = ReadGtaClip(dir);
  } catch (const InputError& e) {
    issues.FromInputError(e);
    return report;
  }
  if (clip.clip_id != dir.filename().string()) {
    issues.Warning(dir / "clip.json", 0, -1,
                   "clip_id '" + clip.clip_id + "' differs from its folder name '" + dir.filename().string() + "'");
  }
  CheckManifest(clip, num_frames, dir / "clip.json", issues);
  CheckFrames(clip, dir, issues);
  return report;
}

namespace {

// The manifest's issues, and the clip ids to check once each.
ValidationReport CheckDatasetManifest(const fs::path& root, std::vector<std::string>* clips) {
  ValidationReport report;
  Issues issues(report);
  GtaDatasetManifest manifest;
  try {
    manifest = ReadGtaDatasetManifest(root);
  } catch (const InputError& e) {
    issues.FromInputError(e);
    return report;
  }
  std::set<std::string> seen;
  for (const std::string& id : manifest.clip_ids) {
    if (!seen.insert(id).second) {
      issues.Error(root / "dataset.json", 0, -1, "clip '" + id + "' listed twice");
      continue;
    }
    clips->push_back(id);
  }
  return report;
}

}  // namespace

ValidationReport ValidateGtaDatasetManifest(const fs::path& root) {
  std::vector<std::string> clips;
  return CheckDatasetManifest(root, &clips);
}

ValidationReport ValidateGtaDataset(const fs::path& root) {
  std::vector<std::string> clips;
  ValidationReport report = CheckDatasetManifest(root, &clips);
  for (const std::string& id : clips) {
    ValidationReport clip_report = ValidateGtaClip(GtaClipDir(root, id));
    report.issues.insert(report.issues.end(), clip_report.issues.begin(), clip_report.issues.end());
  }
  return report;
}

}  // namespace vo
