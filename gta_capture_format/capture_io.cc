#include "gta_capture_format/capture_io.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/output_file.h"

namespace vo {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr std::uintmax_t kMaxJsonBytes = 16u << 20;
constexpr std::uintmax_t kMaxCsvBytes = 1024u << 20;

const std::array<const char*, 13> kRequiredColumns = {
    "frame_idx",     "t_ns",         "game_time",   "image",     "cam_x_m",       "cam_y_m",  "cam_z_m",
    "cam_pitch_deg", "cam_roll_deg", "cam_yaw_deg", "fov_v_deg", "veh_speed_mps", "veh_state"};

std::string MatrixColumn(const char* prefix, int row, int col) {
  return std::string(prefix) + std::to_string(row) + std::to_string(col);
}

json ParseJsonFile(const fs::path& path, const fs::path& root) {
  const std::string text = ReadWholeFile(RequireInsideRoot(root, path), kMaxJsonBytes, "a JSON file");
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is a 1-based offset; report the line it falls on.
    const std::size_t upto = std::min<std::size_t>(e.byte, text.size());
    const std::size_t line =
        1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(upto), '\n'));
    throw InputError(path.string(), line, std::string("invalid JSON (") + e.what() + "); expected a JSON object");
  } catch (const json::exception& e) {
    // A number beyond a double (out_of_range 406) is no syntax error and has no offset.
    throw InputError(path.string(), 0, std::string("invalid JSON (") + e.what() + "); expected a JSON object");
  }
}

// Typed access to a JSON object's fields with errors naming file and field.
class Fields {
 public:
  Fields(const json& object, const fs::path& file, std::string prefix)
      : object_(object), file_(file.string()), prefix_(std::move(prefix)) {
    if (!object_.is_object())
      throw InputError(file_, 0, Name("") + "is " + object_.type_name() + "; expected an object");
  }
  bool Has(const char* key) const { return object_.contains(key) && !object_.at(key).is_null(); }
  std::string String(const char* key, bool required, const std::string& fallback = "") const {
    if (!Has(key)) return Missing(key, required, "a string", fallback);
    const json& v = object_.at(key);
    if (!v.is_string()) Wrong(key, v, "a string");
    return v.get<std::string>();
  }
  double Number(const char* key, bool required, double fallback = 0) const {
    if (!Has(key)) return Missing(key, required, "a number", fallback);
    const json& v = object_.at(key);
    if (!v.is_number()) Wrong(key, v, "a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) Wrong(key, v, "a finite number");
    return d;
  }
  long long Integer(const char* key, bool required, long long fallback = 0) const {
    if (!Has(key)) return Missing(key, required, "an integer", fallback);
    const json& v = object_.at(key);
    if (!v.is_number_integer()) Wrong(key, v, "an integer");
    return v.get<long long>();
  }
  const json& Object(const char* key) const { return object_.at(key); }
  [[noreturn]] void Fail(const char* key, const std::string& found, const std::string& expected) const {
    throw InputError(file_, 0, Name(key) + found + "; expected " + expected);
  }
  const std::string& file() const { return file_; }

 private:
  std::string Name(const char* key) const { return "field '" + prefix_ + key + "': "; }
  template <typename T>
  T Missing(const char* key, bool required, const char* expected, T fallback) const {
    if (required) throw InputError(file_, 0, Name(key) + "missing; expected " + expected);
    return fallback;
  }
  [[noreturn]] void Wrong(const char* key, const json& v, const char* expected) const {
    std::string shown = v.dump();
    if (shown.size() > 40) shown = shown.substr(0, 40) + "...";
    throw InputError(file_, 0, Name(key) + shown + "; expected " + expected);
  }
  const json& object_;
  std::string file_;
  std::string prefix_;
};

bool ParseInt64(std::string_view text, std::int64_t& out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && !text.empty();
}

bool ParseFiniteDouble(std::string_view text, double& out) {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(out);
}

std::vector<std::string_view> SplitCsv(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(line.substr(start));
      return fields;
    }
    fields.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

// A relative path inside the clip folder, safe to write into CSV.
bool IsSafeRelativePath(const std::string& path) {
  if (path.empty() || path.front() == '/' || path.find('\\') != std::string::npos ||
      path.find(',') != std::string::npos || path.find('"') != std::string::npos) {
    return false;
  }
  for (const auto& part : fs::path(path)) {
    if (part == "..") return false;
  }
  for (const char c : path) {
    if (static_cast<unsigned char>(c) < 0x20) return false;
  }
  return true;
}

std::string FormatDouble(double value) {
  char buffer[64];
  // 64 bytes hold any double's shortest form: to_chars cannot fail here.
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof(buffer), value).ptr);
}

json TagsToJson(const GtaClipTags& tags) {
  json out = json::object();
  auto put = [&](const char* key, const std::string& value) {
    if (!value.empty()) out[key] = value;
  };
  put("weather", tags.weather);
  put("time_of_day", tags.time_of_day);
  put("road", tags.road);
  put("terrain", tags.terrain);
  put("lens", tags.lens);
  put("lighting", tags.lighting);
  put("location", tags.location);
  return out;
}

GtaClipTags TagsFromJson(const json& object, const fs::path& file) {
  const Fields f(object, file, "tags.");
  for (const auto& item : object.items()) {
    const std::string& key = item.key();
    static const char* const kKnown[] = {"weather", "time_of_day", "road", "terrain", "lens", "lighting", "location"};
    if (std::find_if(std::begin(kKnown), std::end(kKnown), [&](const char* k) { return key == k; }) ==
        std::end(kKnown)) {
      f.Fail(key.c_str(), "unknown tag key", "one of weather, time_of_day, road, terrain, lens, lighting, location");
    }
  }
  GtaClipTags tags;
  tags.weather = f.String("weather", false);
  tags.time_of_day = f.String("time_of_day", false);
  tags.road = f.String("road", false);
  tags.terrain = f.String("terrain", false);
  tags.lens = f.String("lens", false);
  tags.lighting = f.String("lighting", false);
  tags.location = f.String("location", false);
  return tags;
}

void WriteText(const fs::path& path, const std::string& text) { WriteFileAtomically(path, text); }

GtaClip ClipFromJson(const json& doc, const fs::path& file, std::size_t* num_frames) {
  const Fields f(doc, file, "");
  const std::string format = f.String("format", true);
  if (format != kGtaFormatName) f.Fail("format", "'" + format + "'", std::string("'") + kGtaFormatName + "'");
  const long long version = f.Integer("version", true);
  if (version != kGtaFormatVersion) {
    f.Fail("version", std::to_string(version), std::to_string(kGtaFormatVersion) + " (this reader's version)");
  }
  GtaClip clip;
  clip.clip_id = f.String("clip_id", true);
  if (!IsValidGtaClipId(clip.clip_id)) f.Fail("clip_id", "'" + clip.clip_id + "'", "[A-Za-z0-9_.-]+");
  clip.split = f.String("split", false, "test");
  clip.rate_hz = f.Number("rate_hz", true);
  clip.duration_s = f.Number("duration_s", true);
  const long long frames = f.Integer("num_frames", true);
  if (frames < 0) f.Fail("num_frames", std::to_string(frames), "a count >= 0");
  if (num_frames != nullptr) *num_frames = static_cast<std::size_t>(frames);
  const long long width = f.Integer("width", true);
  const long long height = f.Integer("height", true);
  if (width <= 0 || width > 65535) f.Fail("width", std::to_string(width), "1..65535 pixels");
  if (height <= 0 || height > 65535) f.Fail("height", std::to_string(height), "1..65535 pixels");
  clip.width = static_cast<int>(width);
  clip.height = static_cast<int>(height);
  const long long order = f.Integer("rotation_order", true);
  const auto parsed_order = GtaRotationOrderFromInt(order);
  if (!parsed_order) {
    f.Fail("rotation_order", std::to_string(order),
           "a GTA rotation order 0..5 (0 ZYX, 1 YZX, 2 ZXY, 3 XZY, 4 YXZ, 5 XYZ)");
  }
  clip.rotation_order = *parsed_order;
  if (f.Has("rotation_order_name")) {
    const std::string name = f.String("rotation_order_name", false);
    if (name != GtaRotationOrderName(clip.rotation_order)) {
      f.Fail("rotation_order_name", "'" + name + "'",
             "'" + GtaRotationOrderName(clip.rotation_order) + "' (the name of rotation_order " +
                 std::to_string(order) + ")");
    }
  }
  clip.game_weather = f.String("game_weather", false);
  clip.game_clock_start = f.String("game_clock_start", false);
  clip.capture_tool = f.String("capture_tool", false);
  if (f.Has("camera_height_m")) {
    const double h = f.Number("camera_height_m", false);
    if (!(h > 0 && h <= kGtaMaxCameraHeightM)) {
      f.Fail("camera_height_m", FormatDouble(h),
             "the camera's height above the road in metres, > 0 and <= " + FormatDouble(kGtaMaxCameraHeightM));
    }
    clip.camera_height_m = h;
  }
  if (f.Has("tags")) clip.tags = TagsFromJson(f.Object("tags"), file);
  return clip;
}

// Lines of a text held in memory, each without its '\n' and a trailing '\r'.
class TextLines {
 public:
  explicit TextLines(std::string_view text) : text_(text) {}
  bool Next(std::string_view& line) {
    if (position_ >= text_.size()) return false;
    const std::size_t end = std::min(text_.find('\n', position_), text_.size());
    line = text_.substr(position_, end - position_);
    position_ = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return true;
  }

 private:
  std::string_view text_;
  std::size_t position_ = 0;
};

void ReadFramesCsv(const fs::path& path, const fs::path& root, GtaClip& clip) {
  const std::string text = ReadWholeFile(RequireInsideRoot(root, path), kMaxCsvBytes, "the frame table frames.csv");
  TextLines lines(WithoutUtf8Bom(text));
  const std::string file = path.string();
  std::string_view line;
  if (!lines.Next(line) || line.empty()) throw InputError(file, 1, "empty file; expected a header row");
  const std::vector<std::string_view> header = SplitCsv(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) {
    const std::string name(header[i]);
    if (!column.emplace(name, i).second) throw InputError(file, 1, "column '" + name + "' repeated");
  }
  for (const char* required : kRequiredColumns) {
    if (!column.count(required)) throw InputError(file, 1, std::string("column '") + required + "' missing");
  }
  bool has_view = column.count("view_m00") > 0, has_proj = column.count("proj_m00") > 0;
  std::size_t known = kRequiredColumns.size();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) {
      for (auto [prefix, has] : {std::pair{"view_m", has_view}, std::pair{"proj_m", has_proj}}) {
        const std::string name = MatrixColumn(prefix, r, c);
        if (column.count(name) != (has ? 1u : 0u)) {
          throw InputError(file, 1,
                           "column '" + name + (has ? "' missing" : "' without " + std::string(prefix) + "00") +
                               "; expected all 16 " + prefix + "RC columns or none");
        }
        if (has) ++known;
      }
    }
  }
  if (known != header.size()) {
    for (const auto& entry : column) {
      const std::string& name = entry.first;
      bool ok = std::find(kRequiredColumns.begin(), kRequiredColumns.end(), name) != kRequiredColumns.end() ||
                name.rfind("view_m", 0) == 0 || name.rfind("proj_m", 0) == 0;
      if (!ok) {
        throw InputError(file, 1,
                         "unknown column '" + name + "'; expected the frames.csv columns of docs/gta-capture-format.md");
      }
    }
  }
  std::size_t line_number = 1;
  while (lines.Next(line)) {
    ++line_number;
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = SplitCsv(line);
    if (fields.size() != header.size()) {
      throw InputError(file, line_number,
                       std::to_string(fields.size()) + " fields; expected " + std::to_string(header.size()) +
                           " (one per header column)");
    }
    auto field = [&](const std::string& name) { return fields[column.at(name)]; };
    auto fail = [&](const std::string& name, const std::string& expected) -> void {
      throw InputError(file, line_number, name + " '" + std::string(field(name)) + "'; expected " + expected);
    };
    auto number = [&](const std::string& name) {
      double v = 0;
      if (!ParseFiniteDouble(field(name), v)) fail(name, "a finite number");
      return v;
    };
    GtaFrame frame;
    if (!ParseInt64(field("frame_idx"), frame.index)) fail("frame_idx", "an integer");
    if (!ParseInt64(field("t_ns"), frame.t_ns)) fail("t_ns", "an integer (nanoseconds)");
    frame.game_time = std::string(field("game_time"));
    if (!frame.game_time.empty() && !ParseGtaGameClock(frame.game_time)) fail("game_time", "HH:MM:SS or empty");
    frame.image = std::string(field("image"));
    if (!IsSafeRelativePath(frame.image)) fail("image", "a relative path inside the clip folder (no '..')");
    auto position = [&](const std::string& name) {
      const double v = number(name);
      const std::string why = PositionViolation(v);
      if (!why.empty()) throw InputError(file, line_number, name + ": " + why);
      return v;
    };
    frame.position_m = {position("cam_x_m"), position("cam_y_m"), position("cam_z_m")};
    frame.rotation_deg = {number("cam_pitch_deg"), number("cam_roll_deg"), number("cam_yaw_deg")};
    frame.fov_v_deg = number("fov_v_deg");
    if (!field("veh_speed_mps").empty()) frame.vehicle_speed_mps = number("veh_speed_mps");
    frame.vehicle_state = std::string(field("veh_state"));
    for (auto [prefix, has, target] : {std::tuple{"view_m", has_view, &frame.view_matrix},
                                       std::tuple{"proj_m", has_proj, &frame.projection_matrix}}) {
      if (!has || field(MatrixColumn(prefix, 0, 0)).empty()) continue;
      Eigen::Matrix4d m;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) m(r, c) = position(MatrixColumn(prefix, r, c));
      }
      *target = m;
    }
    clip.frames.push_back(std::move(frame));
  }
}

}  // namespace

std::string GtaDefaultImagePath(std::int64_t index) {
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "images/%06lld.jpg", static_cast<long long>(index));
  return buffer;
}

void FillDerivedGtaTags(GtaClip& clip) {
  if (clip.tags.weather.empty()) {
    if (const auto weather = LookupGtaWeather(clip.game_weather)) clip.tags.weather = weather->weather_tag;
  }
  if (clip.tags.time_of_day.empty()) {
    if (const auto seconds = ParseGtaGameClock(clip.game_clock_start)) {
      clip.tags.time_of_day = GtaTimeOfDayFromHour(*seconds / 3600);
    }
  }
}

bool IsValidGtaClipId(const std::string& clip_id) {
  if (clip_id.empty() || clip_id == "." || clip_id == ".." || clip_id.size() > 200) return false;
  for (const char c : clip_id) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  }
  return true;
}

fs::path GtaClipDir(const fs::path& root, const std::string& clip_id) { return root / "clips" / clip_id; }

fs::path GtaDatasetRootOfClip(const fs::path& dir) {
  const fs::path normal = dir.lexically_normal();
  const fs::path folder = normal.has_filename() ? normal : normal.parent_path();
  const fs::path parent = folder.parent_path();
  if (parent.filename() == "clips") return parent.parent_path().empty() ? fs::path(".") : parent.parent_path();
  return folder;
}

GtaClip ReadGtaClipManifest(const fs::path& dir, std::size_t* num_frames) {
  const fs::path path = dir / "clip.json";
  return ClipFromJson(ParseJsonFile(path, GtaDatasetRootOfClip(dir)), path, num_frames);
}

GtaClip ReadGtaClip(const fs::path& dir) {
  std::size_t num_frames = 0;
  GtaClip clip = ReadGtaClipManifest(dir, &num_frames);
  ReadWithinMemory((dir / "frames.csv").string(), [&] { ReadFramesCsv(dir / "frames.csv", GtaDatasetRootOfClip(dir), clip); });
  return clip;
}

void WriteGtaClip(const fs::path& dir, const GtaClip& clip) {
  const std::string origin = (dir / "clip.json").string();
  if (!IsValidGtaClipId(clip.clip_id)) {
    throw InputError(origin, 0, "field 'clip_id': '" + clip.clip_id + "'; expected [A-Za-z0-9_.-]+");
  }
  if (!(clip.rate_hz > 0) || !std::isfinite(clip.rate_hz)) {
    throw InputError(origin, 0, "field 'rate_hz': " + FormatDouble(clip.rate_hz) + "; expected a positive rate");
  }
  std::error_code ec;
  fs::create_directories(dir / "images", ec);
  if (ec) throw InputError(dir.string(), 0, "cannot create folder: " + ec.message());
  json doc = json::object();
  doc["format"] = kGtaFormatName;
  doc["version"] = kGtaFormatVersion;
  doc["clip_id"] = clip.clip_id;
  doc["split"] = clip.split;
  doc["rate_hz"] = clip.rate_hz;
  doc["duration_s"] = clip.duration_s > 0 ? clip.duration_s : static_cast<double>(clip.frames.size()) / clip.rate_hz;
  doc["num_frames"] = clip.frames.size();
  doc["width"] = clip.width;
  doc["height"] = clip.height;
  doc["rotation_order"] = static_cast<int>(clip.rotation_order);
  doc["rotation_order_name"] = GtaRotationOrderName(clip.rotation_order);
  doc["game_weather"] = clip.game_weather;
  doc["game_clock_start"] = clip.game_clock_start;
  doc["capture_tool"] = clip.capture_tool;
  if (clip.camera_height_m) doc["camera_height_m"] = *clip.camera_height_m;
  doc["tags"] = TagsToJson(clip.tags);
  WriteText(dir / "clip.json", doc.dump(2) + "\n");

  bool has_view = false, has_proj = false;
  for (const GtaFrame& frame : clip.frames) {
    has_view = has_view || frame.view_matrix.has_value();
    has_proj = has_proj || frame.projection_matrix.has_value();
  }
  std::string text;
  for (std::size_t i = 0; i < kRequiredColumns.size(); ++i) text += (i ? "," : "") + std::string(kRequiredColumns[i]);
  for (auto [prefix, has] : {std::pair{"view_m", has_view}, std::pair{"proj_m", has_proj}}) {
    if (!has) continue;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) text += "," + MatrixColumn(prefix, r, c);
    }
  }
  text += "\n";
  const std::string csv_origin = (dir / "frames.csv").string();
  for (const GtaFrame& frame : clip.frames) {
    if (!IsSafeRelativePath(frame.image)) {
      throw InputError(csv_origin, 0,
                       "frame " + std::to_string(frame.index) + ": image '" + frame.image +
                           "'; expected a relative path inside the clip folder without ',' or '..'");
    }
    if (frame.vehicle_state.find_first_of(",\n\r\"") != std::string::npos ||
        frame.game_time.find_first_of(",\n\r\"") != std::string::npos) {
      throw InputError(
          csv_origin, 0,
          "frame " + std::to_string(frame.index) + ": veh_state/game_time contains ',', '\"' or a line break");
    }
    std::ostringstream row;
    row << frame.index << ',' << frame.t_ns << ',' << frame.game_time << ',' << frame.image;
    for (int i = 0; i < 3; ++i) row << ',' << FormatDouble(frame.position_m[i]);
    for (int i = 0; i < 3; ++i) row << ',' << FormatDouble(frame.rotation_deg[i]);
    row << ',' << FormatDouble(frame.fov_v_deg) << ','
        << (frame.vehicle_speed_mps ? FormatDouble(*frame.vehicle_speed_mps) : "") << ',' << frame.vehicle_state;
    for (auto [has, matrix] :
         {std::pair{has_view, &frame.view_matrix}, std::pair{has_proj, &frame.projection_matrix}}) {
      if (!has) continue;
      for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) row << ',' << (*matrix ? FormatDouble((**matrix)(r, c)) : "");
      }
    }
    text += row.str() + "\n";
  }
  WriteText(dir / "frames.csv", text);
}

GtaDatasetManifest ReadGtaDatasetManifest(const fs::path& root) {
  const fs::path path = root / "dataset.json";
  const json doc = ParseJsonFile(path, root);
  const Fields f(doc, path, "");
  const std::string format = f.String("format", true);
  if (format != kGtaFormatName) f.Fail("format", "'" + format + "'", std::string("'") + kGtaFormatName + "'");
  GtaDatasetManifest manifest;
  const long long version = f.Integer("version", true);
  if (version != kGtaFormatVersion) {
    f.Fail("version", std::to_string(version), std::to_string(kGtaFormatVersion) + " (this reader's version)");
  }
  manifest.version = static_cast<int>(version);
  manifest.name = f.String("name", false);
  if (!f.Has("clips") || !doc.at("clips").is_array())
    f.Fail("clips", "missing or not an array", "an array of clip ids");
  for (const json& id : doc.at("clips")) {
    if (!id.is_string() || !IsValidGtaClipId(id.get<std::string>())) {
      f.Fail("clips", "entry " + id.dump(), "a clip id [A-Za-z0-9_.-]+ (folder clips/<id>)");
    }
    manifest.clip_ids.push_back(id.get<std::string>());
  }
  return manifest;
}

void WriteGtaDatasetManifest(const fs::path& root, const GtaDatasetManifest& manifest) {
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec) throw InputError(root.string(), 0, "cannot create folder: " + ec.message());
  json doc = json::object();
  doc["format"] = kGtaFormatName;
  doc["version"] = kGtaFormatVersion;
  doc["name"] = manifest.name;
  doc["world_frame"] = "GTA world: x east, y north, z up, metres";
  doc["clips"] = manifest.clip_ids;
  WriteText(root / "dataset.json", doc.dump(2) + "\n");
}

GtaDataset ReadGtaDataset(const fs::path& root) {
  GtaDataset dataset;
  dataset.manifest = ReadGtaDatasetManifest(root);
  for (const std::string& id : dataset.manifest.clip_ids) {
    dataset.clips.push_back(ReadGtaClip(GtaClipDir(root, id)));
    if (dataset.clips.back().clip_id != id) {
      throw InputError((GtaClipDir(root, id) / "clip.json").string(), 0,
                       "field 'clip_id': '" + dataset.clips.back().clip_id + "'; expected '" + id +
                           "' (its folder name in dataset.json)");
    }
  }
  return dataset;
}

void WriteGtaDataset(const fs::path& root, const GtaDataset& dataset) {
  GtaDatasetManifest manifest = dataset.manifest;
  manifest.clip_ids.clear();
  for (const GtaClip& clip : dataset.clips) manifest.clip_ids.push_back(clip.clip_id);
  WriteGtaDatasetManifest(root, manifest);
  for (const GtaClip& clip : dataset.clips) WriteGtaClip(GtaClipDir(root, clip.clip_id), clip);
}

}  // namespace vo
