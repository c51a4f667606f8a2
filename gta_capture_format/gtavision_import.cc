#include "gta_capture_format/gtavision_import.h"

#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

#include "gta_capture_format/conventions.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kNonFiniteMarker = "\"\\u0000vo-non-finite\"";
constexpr std::uintmax_t kMaxRecordBytes = 64u << 20;

bool IsWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'; }

void CollectMarkers(json& value, const std::string& pointer, std::vector<std::string>& found) {
  static const std::string marker = std::string(1, '\0') + "vo-non-finite";
  if (value.is_string() && value.get_ref<const std::string&>() == marker) {
    found.push_back(pointer);
    value = nullptr;
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) CollectMarkers(value[i], pointer + "/" + std::to_string(i), found);
  } else if (value.is_object()) {
    for (auto& [key, item] : value.items()) CollectMarkers(item, pointer + "/" + key, found);
  }
}

[[noreturn]] void Fail(const std::string& origin, const std::string& field, const std::string& found,
                       const std::string& expected) {
  throw InputError(origin, 0, "field '" + field + "': " + found + "; expected " + expected);
}

std::string Shown(const json& value) {
  std::string text = value.dump();
  return text.size() > 40 ? text.substr(0, 40) + "..." : text;
}

Eigen::Vector3d Vector3(const json& record, const char* key, const std::string& origin) {
  if (!record.contains(key)) Fail(origin, key, "missing", "[x, y, z]");
  const json& v = record.at(key);
  if (!v.is_array() || v.size() != 3) Fail(origin, key, Shown(v), "[x, y, z]");
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[static_cast<std::size_t>(i)].is_number()) Fail(origin, key, Shown(v), "three finite numbers");
    out[i] = v[static_cast<std::size_t>(i)].get<double>();
    // Positions, angles and speeds alike: the bound on positions holds them all.
    if (!IsFiniteWithin(out[i], kMaxAbsPositionM)) {
      Fail(origin, key, Shown(v), "three finite numbers with |value| <= 1e9 (the bound on positions)");
    }
  }
  return out;
}

std::optional<Eigen::Matrix4d> Matrix4(const json& record, const char* key, const std::string& origin) {
  if (!record.contains(key) || record.at(key).is_null()) return std::nullopt;
  const json& m = record.at(key);
  if (!m.is_array() || m.size() != 4) Fail(origin, key, Shown(m), "a 4x4 array of rows");
  Eigen::Matrix4d out;
  for (std::size_t r = 0; r < 4; ++r) {
    if (!m[r].is_array() || m[r].size() != 4) Fail(origin, key, Shown(m), "a 4x4 array of rows");
    for (std::size_t c = 0; c < 4; ++c) {
      if (!m[r][c].is_number() || !IsFiniteWithin(m[r][c].get<double>(), kMaxAbsPositionM)) {
        Fail(origin, key, Shown(m[r]), "finite numbers with |value| <= 1e9");
      }
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = m[r][c].get<double>();
    }
  }
  return out;
}

std::string String(const json& record, const char* key, const std::string& origin, bool required) {
  if (!record.contains(key) || record.at(key).is_null()) {
    if (required) Fail(origin, key, "missing", "a string");
    return "";
  }
  if (!record.at(key).is_string()) Fail(origin, key, Shown(record.at(key)), "a string");
  return record.at(key).get<std::string>();
}

}  // namespace

std::string ReplaceNonFiniteJsonTokens(std::string_view text, std::string_view replacement,
                                       std::vector<std::size_t>* offsets) {
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[++i];  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      continue;
    }
    bool replaced = false;
    if (i == 0 || !IsWordChar(text[i - 1])) {
      for (std::string_view token : {"-Infinity", "+Infinity", "Infinity", "NaN"}) {
        if (text.substr(i, token.size()) == token &&
            (i + token.size() == text.size() || !IsWordChar(text[i + token.size()]))) {
          if (offsets != nullptr) offsets->push_back(i);
          out += replacement;
          i += token.size() - 1;
          replaced = true;
          break;
        }
      }
    }
    if (!replaced) out += c;
  }
  return out;
}

GtaVisionRecord ParseGtaVisionRecord(std::string_view text, const std::string& origin) {
  json record;
  try {
    record = json::parse(ReplaceNonFiniteJsonTokens(text, kNonFiniteMarker));
  } catch (const json::exception& e) {
    throw InputError(origin, 0, std::string("invalid JSON (") + e.what() + "); expected a GTAVisionExport record");
  }
  if (!record.is_object()) throw InputError(origin, 0, "not a JSON object; expected a GTAVisionExport record");
  GtaVisionRecord out;
  CollectMarkers(record, "", out.non_finite_fields);
  out.imagepath = String(record, "imagepath", origin, false);
  out.timestamp = String(record, "timestamp", origin, false);
  out.timeofday = String(record, "timeofday", origin, false);
  out.currentweather = String(record, "currentweather", origin, false);
  for (auto [key, target] : {std::pair{"width", &out.width}, std::pair{"height", &out.height}}) {
    if (!record.contains(key) || !record.at(key).is_number_integer() || record.at(key).get<long long>() <= 0 ||
        record.at(key).get<long long>() > 65535) {
      Fail(origin, key, record.contains(key) ? Shown(record.at(key)) : "missing", "a size in pixels 1..65535");
    }
    *target = record.at(key).get<int>();
  }
  if (record.contains("snapshot_id") && record.at("snapshot_id").is_number_integer()) {
    out.snapshot_id = record.at("snapshot_id").get<std::int64_t>();
  }
  out.camera_pos = Vector3(record, "camera_pos", origin);
  out.camera_rot = Vector3(record, "camera_rot", origin);
  if (!record.contains("camera_fov") || !record.at("camera_fov").is_number()) {
    Fail(origin, "camera_fov", record.contains("camera_fov") ? Shown(record.at("camera_fov")) : "missing",
         "the vertical FOV in degrees");
  }
  out.camera_fov = record.at("camera_fov").get<double>();
  if (!std::isfinite(out.camera_fov)) Fail(origin, "camera_fov", Shown(record.at("camera_fov")), "a finite number of degrees");
  out.view_matrix = Matrix4(record, "view_matrix", origin);
  out.proj_matrix = Matrix4(record, "proj_matrix", origin);
  if (record.contains("velocity") && !record.at("velocity").is_null())
    out.velocity = Vector3(record, "velocity", origin);
  return out;
}

GtaVisionRecord ReadGtaVisionRecord(const fs::path& path) {
  const std::string text = ReadWholeFile(path, kMaxRecordBytes, "a GTAVisionExport JSON record");
  return ParseGtaVisionRecord(WithoutUtf8Bom(text), path.string());
}

GtaFrame GtaFrameFromGtaVision(const GtaVisionRecord& record, std::int64_t index, std::int64_t t_ns) {
  GtaFrame frame;
  frame.index = index;
  frame.t_ns = t_ns;
  frame.game_time = ParseGtaGameClock(record.timeofday) ? record.timeofday : "";
  frame.image = GtaDefaultImagePath(index);
  frame.position_m = record.camera_pos;
  frame.rotation_deg = record.camera_rot;
  frame.fov_v_deg = record.camera_fov;
  if (record.velocity) frame.vehicle_speed_mps = record.velocity->norm();
  frame.view_matrix = record.view_matrix;
  frame.projection_matrix = record.proj_matrix;
  return frame;
}

GtaClip GtaClipFromGtaVision(const std::vector<GtaVisionRecord>& records, const std::string& clip_id, double rate_hz) {
  GtaClip clip;
  clip.clip_id = clip_id;
  clip.rate_hz = rate_hz;
  clip.rotation_order = kGtaVisionRotationOrder;
  clip.capture_tool = "GTAVisionExport";
  if (!records.empty()) {
    const GtaVisionRecord& first = records.front();
    clip.width = first.width;
    clip.height = first.height;
    const auto weather = LookupGtaWeather(first.currentweather);
    clip.game_weather = weather ? weather->native_name : first.currentweather;
    clip.game_clock_start = ParseGtaGameClock(first.timeofday) ? first.timeofday : "";
  }
  for (std::size_t i = 0; i < records.size(); ++i) {
    const auto index = static_cast<std::int64_t>(i);
    const auto t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(i) * 1e9 / rate_hz));
    clip.frames.push_back(GtaFrameFromGtaVision(records[i], index, t_ns));
  }
  clip.duration_s = static_cast<double>(records.size()) / rate_hz;
  FillDerivedGtaTags(clip);
  return clip;
}

}  // namespace vo
