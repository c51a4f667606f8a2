#include "loaders/nuscenes.h"

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <unordered_map>

#include <Eigen/Geometry>

#include "loaders/condition_phrases.h"
#include "loaders/dataset_paths.h"
#include "util/finite_number.h"
#include "util/input_file.h"
#include "loaders/json_rows.h"
#include "loaders/nuscenes_tokens.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
namespace od = simdjson::ondemand;
namespace ni = nuscenes_index;
using json_rows::RowContext;
using nuscenes_tokens::ParseToken;
using nuscenes_tokens::TokenHash;
using nuscenes_tokens::TokenKey;
using nuscenes_tokens::TokenMap;
using nuscenes_tokens::TokenText;

// The tables the loader reads; their sizes and mtimes stamp the index.
constexpr const char* kTables[] = {"scene.json",  "sample.json",  "sample_data.json", "ego_pose.json",
                                   "calibrated_sensor.json", "sensor.json", "log.json"};
constexpr const char* kVersions[] = {"v1.0-trainval", "v1.0-test", "v1.0-mini"};
constexpr const char* kIndexName = ".vo_bench_index.bin";
constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

bool HasTables(const fs::path& dir) {
  std::error_code ec;
  for (const char* table : kTables) {
    if (!fs::is_regular_file(dir / table, ec)) return false;
  }
  return true;
}

// Tracks which of a table's required fields a row had.
class Fields {
 public:
  Fields(std::string table, std::vector<std::string_view> names) : table_(std::move(table)), names_(std::move(names)) {}
  // Bit of `key`, or -1 when the table does not need it.
  int Bit(std::string_view key) const {
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if (names_[i] == key) return static_cast<int>(i);
    }
    return -1;
  }
  std::uint32_t Mask(std::initializer_list<std::string_view> keys) const {
    std::uint32_t mask = 0;
    for (std::string_view key : keys) mask |= 1u << Bit(key);
    return mask;
  }
  // The one field loop of every table: calls on_field(bit, key, value) for
  // each field of `row` the table needs (others are skipped unread) and
  // returns the bits of the fields seen.
  template <typename OnField>
  std::uint32_t Visit(od::object& row, const RowContext& c, OnField&& on_field) const {
    std::uint32_t seen = 0;
    for (auto field_result : row) {
      od::field field;
      if (std::move(field_result).get(field)) c.Fail("unreadable field");
      const std::string_view key = json_rows::RawKey(field, c);
      const int bit = Bit(key);
      if (bit < 0) continue;
      seen |= 1u << bit;
      od::value value = field.value();
      on_field(bit, key, value);
    }
    return seen;
  }
  void Require(std::uint32_t seen, std::uint32_t required, const RowContext& context, const std::string& token) const {
    if ((seen & required) == required) return;
    for (std::size_t i = 0; i < names_.size(); ++i) {
      if ((required >> i & 1u) && !(seen >> i & 1u)) {
        context.Fail("table " + table_ + (token.empty() ? "" : ", token " + token) + ": missing field '" +
                     std::string(names_[i]) + "'; expected every " + table_ + " row to have it");
      }
    }
  }

 private:
  std::string table_;
  std::vector<std::string_view> names_;
};

void CheckRotation(const double* q, const RowContext& context, const std::string& table, const std::string& token,
                   std::string_view field) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-2) {
    context.Fail("table " + table + ", token " + token + ": field '" + std::string(field) + "' has norm " +
                 std::to_string(norm) + "; expected a unit quaternion (w, x, y, z)");
  }
}

// A translation: finite and within the physical bound on positions.
void CheckPosition(const double* x, std::size_t n, const RowContext& context, const std::string& table,
                   const std::string& token, std::string_view field) {
  for (std::size_t i = 0; i < n; ++i) {
    const std::string why = PositionViolation(x[i]);
    if (!why.empty()) {
      context.Fail("table " + table + ", token " + token + ": field '" + std::string(field) + "' [" +
                   std::to_string(i) + "]: " + why);
    }
  }
}

bool ParseBool(const std::string& text, const std::string& key) {
  if (text == "true" || text == "1" || text == "yes") return true;
  if (text == "false" || text == "0" || text == "no") return false;
  throw InputError("nuscenes option " + key + "=" + text + ": expected true or false");
}

std::string CacheFileName(const fs::path& tables_dir) {
  std::error_code ec;
  const fs::path absolute = fs::weakly_canonical(fs::absolute(tables_dir, ec), ec);
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(Fnv1a64(absolute.string())));
  std::string base = absolute.filename().string();
  for (char& c : base) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-')) c = '_';
  }
  return "nuscenes-" + base + "-" + hex + ".bin";
}

std::vector<ni::SourceStamp> StampSources(const fs::path& root, const fs::path& tables_dir) {
  std::vector<ni::SourceStamp> stamps;
  for (const char* table : kTables) {
    const fs::path file = RequireInsideRoot(root, tables_dir / table);
    struct stat st;
    if (::stat(file.c_str(), &st) != 0) {
      throw InputError(file.string() + ": cannot stat (" + std::strerror(errno) + "); expected the nuScenes table");
    }
    ni::SourceStamp stamp;
    stamp.name = table;
    stamp.size = static_cast<std::uint64_t>(st.st_size);
    stamp.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
    stamp.content_hash = ni::ContentHash(file);
    stamps.push_back(stamp);
  }
  return stamps;
}

Rigid3d PoseFrom(const double* rotation_wxyz, const double* translation) {
  return Rigid3d::FromQuaternion(
      Eigen::Quaterniond(rotation_wxyz[0], rotation_wxyz[1], rotation_wxyz[2], rotation_wxyz[3]),
      Eigen::Vector3d(translation[0], translation[1], translation[2]));
}

Camera CameraFrom(const ni::Calib& calib, std::uint32_t width, std::uint32_t height) {
  Camera camera;
  camera.width = static_cast<int>(width);
  camera.height = static_cast<int>(height);
  camera.fx = calib.camera_intrinsic[0];
  camera.fy = calib.camera_intrinsic[4];
  camera.cx = calib.camera_intrinsic[2];
  camera.cy = calib.camera_intrinsic[5];
  camera.provenance = CameraProvenance::kCalibrated;
  return camera;
}

// The camera's height: calibrated_sensor.translation z in the ego body frame,
// whose origin the devkit's maintainers place at the centre of the rear axle
// projected onto the ground, z up (nuscenes-devkit issues #161 and #122; an
// earlier answer in #108 put it at the axle itself, ~0.12 m higher).
CameraHeight CameraHeightFrom(const ni::Calib& calib, const std::string& channel) {
  return {calib.translation[2],
          "nuScenes calibrated_sensor.translation z of " + channel +
              " (ego frame origin: rear axle centre projected onto the ground), first frame of the scene"};
}

bool SameCamera(const Camera& a, const Camera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy;
}

// ---------------------------------------------------------------------------
// Index build: parse the tables once, keep only what camera sequences need.

struct Log {
  std::string logfile, vehicle, date_captured, location;
};

struct Row {  // one camera sample_data row
  std::int64_t t_ns;
  double ego_translation[3];
  double ego_rotation[4];
  std::uint32_t scene, calib, width, height;
  std::uint32_t strings;  // arena offset of token, timestamp text and filename, back to back
  std::uint32_t next_same_ego;
  std::uint16_t channel, token_size, time_size, filename_size;
  bool key_frame, has_pose;
};

struct Built {
  ni::Directory directory;
  std::string arena;
  std::vector<Row> rows;
  std::vector<std::vector<std::uint32_t>> block_rows;  // per directory block, in time order
};

// sensor: token -> camera channel (kNone for lidar/radar).
// Fills the directory's camera channels (sorted names).
TokenMap<std::uint32_t> ParseSensors(const fs::path& dir, ni::Directory& d) {
  TokenMap<std::uint32_t> channel_of_sensor;
  std::vector<std::pair<TokenKey, std::string>> cameras;
  const Fields fields("sensor", {"token", "channel", "modality"});
  json_rows::ForEachRow(dir / "sensor.json", [&](od::object& row, const RowContext& c) {
    TokenKey token;
    std::string channel, modality;
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      if (bit == 0) token = ParseToken(json_rows::GetRawString(value, c, key), c, key);
      if (bit == 1) channel = json_rows::GetString(value, c, key);
      if (bit == 2) modality = json_rows::GetString(value, c, key);
    });
    fields.Require(seen, 0b111, c, seen & 1u ? TokenText(token) : "");
    if (modality == "camera") {
      cameras.emplace_back(token, channel);
    } else {
      channel_of_sensor[token] = kNone;
    }
  });
  for (const auto& camera : cameras) d.channels.push_back(camera.second);
  std::sort(d.channels.begin(), d.channels.end());
  d.channels.erase(std::unique(d.channels.begin(), d.channels.end()), d.channels.end());
  for (const auto& [token, channel] : cameras) {
    channel_of_sensor[token] = static_cast<std::uint32_t>(
        std::lower_bound(d.channels.begin(), d.channels.end(), channel) - d.channels.begin());
  }
  return channel_of_sensor;
}

// calibrated_sensor: token -> calib index (kNone for non-camera sensors).
// Fills the directory's camera calibrations.
TokenMap<std::uint32_t> ParseCalibratedSensors(const fs::path& dir, const TokenMap<std::uint32_t>& channel_of_sensor,
                                               ni::Directory& d) {
  TokenMap<std::uint32_t> calib_of;
  const Fields fields("calibrated_sensor", {"token", "sensor_token", "translation", "rotation", "camera_intrinsic"});
  json_rows::ForEachRow(dir / "calibrated_sensor.json", [&](od::object& row, const RowContext& c) {
    TokenKey token, sensor;
    ni::Calib calib;
    std::size_t k_rows = 0;
    bool k_ok = true;
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      switch (bit) {
        case 0: token = ParseToken(json_rows::GetRawString(value, c, key), c, key); break;
        case 1: sensor = ParseToken(json_rows::GetRawString(value, c, key), c, key); break;
        case 2: json_rows::GetDoubles(value, c, key, calib.translation, 3); break;
        case 3: json_rows::GetDoubles(value, c, key, calib.rotation, 4); break;
        case 4: {
          od::array matrix;
          if (value.get_array().get(matrix)) c.Fail("field 'camera_intrinsic': expected an array");
          for (auto matrix_row : matrix) {
            od::value row_value;
            if (matrix_row.get(row_value)) c.Fail("field 'camera_intrinsic': invalid JSON");
            if (k_rows < 3) {
              json_rows::GetDoubles(row_value, c, key, calib.camera_intrinsic + 3 * k_rows, 3);
            } else {
              k_ok = false;
            }
            ++k_rows;
          }
          break;
        }
      }
    });
    const std::string token_text = seen & 1u ? TokenText(token) : "";
    fields.Require(seen, 0b11111, c, token_text);
    const auto sensor_it = channel_of_sensor.find(sensor);
    if (sensor_it == channel_of_sensor.end()) {
      c.Fail("table calibrated_sensor, token " + token_text + ": field 'sensor_token' " + TokenText(sensor) +
             " is not in sensor.json; expected a sensor token");
    }
    if (sensor_it->second == kNone) {
      calib_of[token] = kNone;
      return;
    }
    calib.channel = sensor_it->second;
    CheckPosition(calib.translation, 3, c, "calibrated_sensor", token_text, "translation");
    CheckRotation(calib.rotation, c, "calibrated_sensor", token_text, "rotation");
    const double* K = calib.camera_intrinsic;
    if (!k_ok || k_rows != 3 || !(K[0] > 0) || !(K[4] > 0) || !std::isfinite(K[2]) || !std::isfinite(K[5])) {
      c.Fail("table calibrated_sensor, token " + token_text + ": field 'camera_intrinsic' of camera " +
             d.channels[calib.channel] + " is not a 3x3 matrix with fx, fy > 0; expected [[fx,0,cx],[0,fy,cy],[0,0,1]]");
    }
    calib_of[token] = static_cast<std::uint32_t>(d.calibs.size());
    d.calibs.push_back(calib);
  });
  return calib_of;
}

// log: token -> what a scene takes from its log.
TokenMap<Log> ParseLogs(const fs::path& dir) {
  TokenMap<Log> logs;
  const Fields fields("log", {"token", "logfile", "vehicle", "date_captured", "location"});
  json_rows::ForEachRow(dir / "log.json", [&](od::object& row, const RowContext& c) {
    TokenKey token;
    Log log;
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      switch (bit) {
        case 0: token = ParseToken(json_rows::GetRawString(value, c, key), c, key); break;
        case 1: log.logfile = json_rows::GetString(value, c, key); break;
        case 2: log.vehicle = json_rows::GetString(value, c, key); break;
        case 3: log.date_captured = json_rows::GetString(value, c, key); break;
        case 4: log.location = json_rows::GetString(value, c, key); break;
      }
    });
    fields.Require(seen, fields.Mask({"token", "location"}), c, seen & 1u ? TokenText(token) : "");
    logs[token] = log;
  });
  return logs;
}

// scene: token -> scene index; fills the directory's scenes.
TokenMap<std::uint32_t> ParseScenes(const fs::path& dir, const TokenMap<Log>& logs, ni::Directory& d) {
  TokenMap<std::uint32_t> scene_of_token;
  const Fields fields("scene", {"token", "name", "description", "log_token", "nbr_samples"});
  json_rows::ForEachRow(dir / "scene.json", [&](od::object& row, const RowContext& c) {
    TokenKey token, log_token;
    ni::Scene scene;
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      switch (bit) {
        case 0: scene.token = json_rows::GetString(value, c, key); token = ParseToken(scene.token, c, key); break;
        case 1: scene.name = json_rows::GetString(value, c, key); break;
        case 2: scene.description = json_rows::GetString(value, c, key); break;
        case 3:
          scene.log_token = json_rows::GetString(value, c, key);
          log_token = ParseToken(scene.log_token, c, key);
          break;
        case 4: scene.nbr_samples = static_cast<std::uint32_t>(std::min<std::uint64_t>(
                    json_rows::GetUint(value, c, key), std::numeric_limits<std::uint32_t>::max()));
          break;
      }
    });
    fields.Require(seen, fields.Mask({"token", "name", "description", "log_token"}), c, scene.token);
    const auto log = logs.find(log_token);
    if (log == logs.end()) {
      c.Fail("table scene, token " + scene.token + ": field 'log_token' " + scene.log_token +
             " is not in log.json; expected a log token");
    }
    scene.logfile = log->second.logfile;
    scene.vehicle = log->second.vehicle;
    scene.date_captured = log->second.date_captured;
    scene.location = log->second.location;
    scene_of_token[token] = static_cast<std::uint32_t>(d.scenes.size());
    d.scenes.push_back(std::move(scene));
  });
  return scene_of_token;
}

// sample: token -> scene.
TokenMap<std::uint32_t> ParseSamples(const fs::path& dir, const TokenMap<std::uint32_t>& scene_of_token) {
  TokenMap<std::uint32_t> scene_of_sample;
  const Fields fields("sample", {"token", "scene_token"});
  json_rows::ForEachRow(dir / "sample.json", [&](od::object& row, const RowContext& c) {
    TokenKey token, scene;
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      if (bit == 0) token = ParseToken(json_rows::GetRawString(value, c, key), c, key);
      if (bit == 1) scene = ParseToken(json_rows::GetRawString(value, c, key), c, key);
    });
    fields.Require(seen, 0b11, c, seen & 1u ? TokenText(token) : "");
    const auto it = scene_of_token.find(scene);
    if (it == scene_of_token.end()) {
      c.Fail("table sample, token " + TokenText(token) + ": field 'scene_token' " + TokenText(scene) +
             " is not in scene.json; expected a scene token");
    }
    scene_of_sample[token] = it->second;
  });
  return scene_of_sample;
}

// sample_data: keep the camera rows. Returns ego_pose token -> the last camera row
// using it (earlier ones chain through Row::next_same_ego).
TokenMap<std::uint32_t> ParseSampleData(const fs::path& dir, const TokenMap<std::uint32_t>& calib_of,
                                        const TokenMap<std::uint32_t>& scene_of_sample, Built& built) {
  const ni::Directory& d = built.directory;
  TokenMap<std::uint32_t> row_of_ego;
  const fs::path file = dir / "sample_data.json";
  const Fields fields("sample_data", {"token", "sample_token", "ego_pose_token", "calibrated_sensor_token",
                                      "timestamp", "is_key_frame", "filename", "width", "height"});
  const std::uint32_t any_row = fields.Mask({"token", "calibrated_sensor_token"});
  const std::uint32_t camera_row = (1u << 9) - 1;
  // Reserve for the camera rows (about half of all, ~500 bytes each): no
  // regrowth copies; pages never touched cost no memory.
  std::error_code ec;
  const std::uintmax_t bytes = fs::file_size(file, ec);
  if (!ec) {
    built.rows.reserve(static_cast<std::size_t>(bytes / 600));
    built.arena.reserve(static_cast<std::size_t>(bytes / 4));
    row_of_ego.reserve(static_cast<std::size_t>(bytes / 1000));
  }
  // Rows of one sensor often follow each other: remember the last sensor
  // and sample seen (their text is in the file buffer, so copy it).
  std::string last_calib_text, last_sample_text;
  std::uint32_t last_calib = kNone, last_scene = kNone;
  json_rows::ForEachRow(file, [&](od::object& row, const RowContext& c) {
    // Most rows are lidar or radar: look at the sensor first and skip those
    // whole (a missing or unknown token falls through to the full checks).
    od::value probe;
    if (!row.find_field_unordered("calibrated_sensor_token").get(probe)) {
      const std::string_view text = json_rows::GetRawString(probe, c, "calibrated_sensor_token");
      if (text != last_calib_text) {
        const auto probe_it = calib_of.find(ParseToken(text, c, "calibrated_sensor_token"));
        if (probe_it == calib_of.end()) {
          last_calib_text.clear();
        } else {
          last_calib_text = text;
          last_calib = probe_it->second;
        }
      }
      if (text == last_calib_text && last_calib == kNone) return;
    }
    if (row.reset().error()) c.Fail("invalid JSON object");
    std::string_view token, sample, ego, calib, time, filename;
    std::uint64_t width = 0, height = 0;
    bool key_frame = false;
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      switch (bit) {
        case 0: token = json_rows::GetRawString(value, c, key); break;
        case 1: sample = json_rows::GetRawString(value, c, key); break;
        case 2: ego = json_rows::GetRawString(value, c, key); break;
        case 3: calib = json_rows::GetRawString(value, c, key); break;
        case 4: time = json_rows::GetNumberText(value, c, key); break;
        case 5: key_frame = json_rows::GetBool(value, c, key); break;
        case 6: filename = json_rows::GetString(value, c, key); break;
        case 7: width = json_rows::GetUint(value, c, key); break;
        case 8: height = json_rows::GetUint(value, c, key); break;
      }
    });
    const std::string token_text(token);
    fields.Require(seen, any_row, c, token_text);
    const auto calib_it =
        calib == last_calib_text ? nullptr : calib_of.find(ParseToken(calib, c, "calibrated_sensor_token"));
    const std::uint32_t calib_index = calib == last_calib_text ? last_calib : calib_it == nullptr ? kNone
                                                                                                  : calib_it->second;
    if (calib != last_calib_text && calib_it == calib_of.end()) {
      c.Fail("table sample_data, token " + token_text + ": field 'calibrated_sensor_token' " + std::string(calib) +
             " is not in calibrated_sensor.json; expected a calibrated_sensor token");
    }
    if (calib_index == kNone) return;  // lidar / radar
    fields.Require(seen, camera_row, c, token_text);
    if (sample != last_sample_text) {
      const auto scene_it = scene_of_sample.find(ParseToken(sample, c, "sample_token"));
      if (scene_it == scene_of_sample.end()) {
        c.Fail("table sample_data, token " + token_text + ": field 'sample_token' " + std::string(sample) +
               " is not in sample.json; expected a sample token");
      }
      last_sample_text = sample;
      last_scene = scene_it->second;
    }
    if (width == 0 || height == 0 || width > 100000 || height > 100000) {
      c.Fail("table sample_data, token " + token_text + ": camera image size " + std::to_string(width) + "x" +
             std::to_string(height) + "; expected positive width and height");
    }
    if (token.size() > 0xFFFF || time.size() > 0xFFFF || filename.size() > 0xFFFF) {
      c.Fail("table sample_data, token " + token_text + ": a token, timestamp or filename of more than 65535 bytes");
    }
    if (built.arena.size() > 0xFFFF0000u) {
      c.Fail("more camera rows than one index can hold (string storage beyond 4 GB)");
    }
    Row r{};
    r.scene = last_scene;
    r.calib = calib_index;
    r.channel = static_cast<std::uint16_t>(d.calibs[r.calib].channel);
    r.width = static_cast<std::uint32_t>(width);
    r.height = static_cast<std::uint32_t>(height);
    r.key_frame = key_frame;
    r.t_ns = MicrosecondsTextToNanoseconds(time, file.string() + ": row " + std::to_string(c.row) + ", token " +
                                                     token_text + ", field 'timestamp'");
    r.next_same_ego = kNone;
    std::string& arena = built.arena;
    r.strings = static_cast<std::uint32_t>(arena.size());
    r.token_size = static_cast<std::uint16_t>(token.size());
    r.time_size = static_cast<std::uint16_t>(time.size());
    r.filename_size = static_cast<std::uint16_t>(filename.size());
    arena.append(token);
    arena.append(time);
    arena.append(filename);
    const auto row_index = static_cast<std::uint32_t>(built.rows.size());
    const auto [it, inserted] = row_of_ego.try_emplace(ParseToken(ego, c, "ego_pose_token"), row_index);
    if (!inserted) {
      r.next_same_ego = it->second;
      it->second = row_index;
    }
    built.rows.push_back(r);
  });
  return row_of_ego;
}

// ego_pose: only the rows camera frames reference. Most rows are not
// referenced (lidar, radar): a 4 MB bit filter over the wanted tokens turns
// most of those lookups away without touching the big table.
void ParseEgoPoses(const fs::path& dir, const TokenMap<std::uint32_t>& row_of_ego, Built& built) {
  constexpr unsigned kFilterBits = 25;
  std::vector<std::uint64_t> wanted(std::size_t{1} << (kFilterBits - 6), 0);
  const auto filter_bit = [](const TokenKey& key) { return TokenHash()(key) >> (64 - kFilterBits); };
  row_of_ego.for_each([&](const TokenKey& key, std::uint32_t) {
    const std::uint64_t bit = filter_bit(key);
    wanted[bit >> 6] |= std::uint64_t{1} << (bit & 63);
  });
  const Fields fields("ego_pose", {"token", "translation", "rotation"});
  json_rows::ForEachRow(dir / "ego_pose.json", [&](od::object& row, const RowContext& c) {
    // Most ego poses belong to lidar/radar rows: look at the token first.
    od::value probe;
    if (!row.find_field_unordered("token").get(probe)) {
      const TokenKey key = ParseToken(json_rows::GetRawString(probe, c, "token"), c, "token");
      const std::uint64_t bit = filter_bit(key);
      if (((wanted[bit >> 6] >> (bit & 63)) & 1u) == 0) return;
      if (row_of_ego.find(key) == nullptr) return;
    }
    if (row.reset().error()) c.Fail("invalid JSON object");
    std::string_view token;
    double t[3], q[4];
    const std::uint32_t seen = fields.Visit(row, c, [&](int bit, std::string_view key, od::value& value) {
      switch (bit) {
        case 0: token = json_rows::GetRawString(value, c, key); break;
        case 1: json_rows::GetDoubles(value, c, key, t, 3); break;
        case 2: json_rows::GetDoubles(value, c, key, q, 4); break;
      }
    });
    fields.Require(seen, 0b111, c, std::string(token));
    const auto it = row_of_ego.find(ParseToken(token, c, "token"));
    if (it == row_of_ego.end()) return;
    CheckPosition(t, 3, c, "ego_pose", std::string(token), "translation");
    CheckRotation(q, c, "ego_pose", std::string(token), "rotation");
    for (std::uint32_t i = it->second; i != kNone; i = built.rows[i].next_same_ego) {
      Row& r = built.rows[i];
      std::copy(t, t + 3, r.ego_translation);
      std::copy(q, q + 4, r.ego_rotation);
      r.has_pose = true;
    }
  });
}

// Every camera row must have found its ego pose.
void CheckEveryRowHasAPose(const fs::path& dir, const TokenMap<std::uint32_t>& row_of_ego, const Built& built) {
  for (const Row& r : built.rows) {
    if (!r.has_pose) {
      std::string ego_token = "?";
      row_of_ego.for_each([&](const TokenKey& key, std::uint32_t first) {
        for (std::uint32_t i = first; i != kNone; i = built.rows[i].next_same_ego) {
          if (&built.rows[i] == &r) ego_token = TokenText(key);
        }
      });
      throw InputError((dir / "sample_data.json").string() + ": table sample_data, token " +
                       built.arena.substr(r.strings, r.token_size) + ": field 'ego_pose_token' " + ego_token +
                       " is not in ego_pose.json; expected an ego_pose token");
    }
  }
}

void GroupIntoBlocks(Built& built) {
  ni::Directory& d = built.directory;
  // Blocks: one per (scene, channel), frames in time order (ties: file order).
  std::vector<std::uint32_t> order(built.rows.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const Row& x = built.rows[a];
    const Row& y = built.rows[b];
    if (x.scene != y.scene) return x.scene < y.scene;
    if (x.channel != y.channel) return x.channel < y.channel;
    return x.t_ns < y.t_ns;
  });
  for (std::size_t i = 0; i < order.size();) {
    const Row& first = built.rows[order[i]];
    ni::Block block;
    block.scene = first.scene;
    block.channel = first.channel;
    std::vector<std::uint32_t> rows;
    for (; i < order.size() && built.rows[order[i]].scene == first.scene &&
           built.rows[order[i]].channel == first.channel;
         ++i) {
      rows.push_back(order[i]);
      if (built.rows[order[i]].key_frame) ++block.key_frames;
    }
    block.frames = static_cast<std::uint32_t>(rows.size());
    d.blocks.push_back(block);
    built.block_rows.push_back(std::move(rows));
  }
}

Built ParseTables(const fs::path& dir) {
  Built built;
  ni::Directory& d = built.directory;
  TokenMap<std::uint32_t> channel_of_sensor = ParseSensors(dir, d);
  TokenMap<std::uint32_t> calib_of = ParseCalibratedSensors(dir, channel_of_sensor, d);
  TokenMap<Log> logs = ParseLogs(dir);
  TokenMap<std::uint32_t> scene_of_token = ParseScenes(dir, logs, d);
  TokenMap<std::uint32_t> scene_of_sample = ParseSamples(dir, scene_of_token);
  TokenMap<std::uint32_t> row_of_ego = ParseSampleData(dir, calib_of, scene_of_sample, built);
  ParseEgoPoses(dir, row_of_ego, built);
  CheckEveryRowHasAPose(dir, row_of_ego, built);
  GroupIntoBlocks(built);
  return built;
}

std::string EncodeBlock(const Built& built, std::size_t block) {
  std::string out;
  std::size_t bytes = 0;
  for (const std::uint32_t i : built.block_rows[block]) {
    const Row& r = built.rows[i];
    bytes += 100 + r.token_size + r.time_size + r.filename_size;
  }
  out.reserve(bytes);
  for (const std::uint32_t i : built.block_rows[block]) {
    const Row& r = built.rows[i];
    ni::Frame f;
    f.t_ns = r.t_ns;
    std::copy(r.ego_translation, r.ego_translation + 3, f.ego_translation);
    std::copy(r.ego_rotation, r.ego_rotation + 4, f.ego_rotation);
    f.calib = r.calib;
    f.width = r.width;
    f.height = r.height;
    f.key_frame = r.key_frame;
    const std::string_view strings = std::string_view(built.arena).substr(r.strings);
    f.token = strings.substr(0, r.token_size);
    f.time_text = strings.substr(r.token_size, r.time_size);
    f.filename = strings.substr(r.token_size + r.time_size, r.filename_size);
    ni::AppendFrame(f, out);
  }
  return out;
}

}  // namespace

std::int64_t MicrosecondsTextToNanoseconds(std::string_view text, const std::string& origin) {
  const auto fail = [&]() -> std::int64_t {
    throw InputError(origin + ": timestamp '" + std::string(text) + "'; expected microseconds (a JSON number)");
  };
  std::size_t p = 0;
  const bool negative = !text.empty() && text[0] == '-';
  if (negative) ++p;
  if (text.find_first_of("eE") != std::string_view::npos) {
    const std::string copy(text);
    char* end = nullptr;
    const long double us = std::strtold(copy.c_str(), &end);
    if (end != copy.c_str() + copy.size() || !std::isfinite(us) || std::fabs(us) > 9.2e15L) return fail();
    return static_cast<std::int64_t>(std::llround(us * 1000.0L));
  }
  std::int64_t us = 0;
  std::size_t digits = 0;
  for (; p < text.size() && text[p] >= '0' && text[p] <= '9'; ++p, ++digits) {
    if (__builtin_mul_overflow(us, 10, &us) || __builtin_add_overflow(us, text[p] - '0', &us)) return fail();
  }
  if (digits == 0) return fail();
  std::int64_t fraction = 0;  // nanoseconds
  if (p < text.size() && text[p] == '.') {
    ++p;
    int scale = 100;
    bool round_up = false;
    std::size_t fraction_digits = 0;
    for (; p < text.size() && text[p] >= '0' && text[p] <= '9'; ++p, ++fraction_digits) {
      if (scale > 0) {
        fraction += (text[p] - '0') * scale;
        scale /= 10;
      } else if (fraction_digits == 3) {
        round_up = text[p] >= '5';
      }
    }
    if (fraction_digits == 0) return fail();
    if (round_up) ++fraction;
  }
  if (p != text.size()) return fail();
  std::int64_t ns = 0;
  if (__builtin_mul_overflow(us, 1000, &ns) || __builtin_add_overflow(ns, fraction, &ns)) return fail();
  return negative ? -ns : ns;
}

std::string ZeroVoSplit(const std::string& location) {
  if (location == "singapore-onenorth") return "zerovo_train";
  if (location == "boston-seaport" || location == "singapore-queenstown" || location == "singapore-hollandvillage") {
    return "zerovo_test";
  }
  return "other";
}

fs::path NuScenesTablesDir(const fs::path& root, const LoaderOptions& options) {
  if (const auto it = options.find("version"); it != options.end()) {
    return HasTables(root / it->second) ? root / it->second : fs::path();
  }
  if (HasTables(root)) return root;
  for (const char* version : kVersions) {
    if (HasTables(root / version)) return root / version;
  }
  return {};
}

NuScenesLoader::NuScenesLoader(const fs::path& root, const LoaderOptions& options) : root_(root) {
  for (const auto& [key, value] : options) {
    if (key == "camera") {
      camera_ = value;
    } else if (key == "keyframes_only") {
      keyframes_only_ = ParseBool(value, key);
    } else if (key == "version") {
      // read by NuScenesTablesDir
    } else if (key == "cache_dir") {
      cache_dir_ = value;
    } else if (key == "index_beside_data") {
      index_beside_data_ = ParseBool(value, key);
    } else if (key == "rebuild_index") {
      rebuild_index_ = ParseBool(value, key);
    } else {
      throw InputError("nuscenes option '" + key +
                       "': unknown; expected camera, keyframes_only, version, cache_dir, index_beside_data or "
                       "rebuild_index");
    }
  }
  tables_dir_ = NuScenesTablesDir(root, options);
  if (tables_dir_.empty()) {
    const auto version = options.find("version");
    throw InputError(root.string() + ": no nuScenes tables (scene.json, sample.json, sample_data.json, ego_pose.json, "
                                     "calibrated_sensor.json, sensor.json, log.json) in " +
                     (version != options.end() ? version->second : std::string("the root or v1.0-trainval/test/mini")));
  }
  const std::vector<ni::SourceStamp> stamps = StampSources(root_, tables_dir_);

  // Where an index is read from, and where a new one is written. Opening a
  // dataset never writes into it unless asked (index_beside_data=true, for a
  // shared dataset whose users should all find one index): the default is
  // the user's cache folder, which also reads an index someone put beside
  // the data.
  std::vector<fs::path> readable, writable;
  const fs::path beside = tables_dir_ / kIndexName;
  if (!cache_dir_.empty()) {
    writable.push_back(cache_dir_ / CacheFileName(tables_dir_));
  } else {
    if (index_beside_data_) writable.push_back(beside);
    if (const fs::path user = UserCacheDir(); !user.empty()) writable.push_back(user / CacheFileName(tables_dir_));
  }
  readable = writable;
  if (cache_dir_.empty() && !index_beside_data_) readable.push_back(beside);

  bool loaded = false;
  if (!rebuild_index_) {
    for (const fs::path& candidate : readable) {
      std::error_code ec;
      if (!fs::is_regular_file(candidate, ec)) continue;
      try {
        ni::Directory directory = ni::ReadDirectory(candidate);
        if (directory.sources != stamps) {
          index_note_ += candidate.string() + ": the tables changed since the index was built; ";
          continue;
        }
        directory_ = std::move(directory);
        index_path_ = candidate;
        index_origin_ = IndexOrigin::kCache;
        loaded = true;
        break;
      } catch (const InputError& error) {
        index_note_ += std::string(error.what()) + "; ";
      }
    }
  }
  if (!loaded) {
    Built built = ReadWithinMemory(tables_dir_.string(), [&] { return ParseTables(tables_dir_); });
    built.directory.sources = stamps;
    index_origin_ = IndexOrigin::kBuilt;
    for (const fs::path& candidate : writable) {
      ni::Directory directory = built.directory;
      const std::string why =
          ni::WriteIndex(candidate, directory, [&](std::size_t i) { return EncodeBlock(built, i); });
      if (why.empty()) {
        directory_ = std::move(directory);
        index_path_ = candidate;
        break;
      }
      index_note_ += why + "; ";
    }
    if (index_path_.empty()) {
      directory_ = std::move(built.directory);
      for (std::size_t i = 0; i < directory_.blocks.size(); ++i) memory_blocks_.push_back(EncodeBlock(built, i));
    }
  }

  const auto channel = std::find(directory_.channels.begin(), directory_.channels.end(), camera_);
  if (channel == directory_.channels.end()) {
    std::string known;
    for (const std::string& c : directory_.channels) known += (known.empty() ? "" : ", ") + c;
    throw InputError((tables_dir_ / "sensor.json").string() + ": camera=" + camera_ +
                     " is not a camera channel of this dataset; expected one of: " + known);
  }
  channel_ = static_cast<std::uint32_t>(channel - directory_.channels.begin());

  std::unordered_map<std::string, int> name_count;
  for (const ni::Scene& scene : directory_.scenes) ++name_count[scene.name];
  for (const ni::Scene& scene : directory_.scenes) {
    ids_.push_back(name_count[scene.name] > 1 ? scene.name + "_" + scene.token : scene.name);
  }
  blocks_.assign(directory_.scenes.size(), nullptr);
  for (const ni::Block& block : directory_.blocks) {
    if (block.channel == channel_) blocks_[block.scene] = &block;
  }
}

const ni::Block* NuScenesLoader::FindBlock(std::size_t scene) const { return blocks_[scene]; }

std::vector<ConditionTag> NuScenesLoader::SceneTags(const ni::Scene& scene) const {
  std::vector<ConditionTag> tags;
  tags.push_back({"location", scene.location, TagSource::kDatasetField, "log.location"});
  for (ConditionTag& tag : TagsFromDescription(scene.description)) tags.push_back(std::move(tag));
  return tags;
}

std::vector<SequenceInfo> NuScenesLoader::ListSequences() const {
  std::vector<SequenceInfo> infos;
  for (std::size_t i = 0; i < directory_.scenes.size(); ++i) {
    const ni::Block* block = blocks_[i];
    if (block == nullptr) continue;
    const std::size_t frames = keyframes_only_ ? block->key_frames : block->frames;
    if (frames == 0) continue;
    SequenceInfo info;
    info.id = ids_[i];
    info.split = ZeroVoSplit(directory_.scenes[i].location);
    info.frames = frames;
    info.has_gt = true;
    info.tags = SceneTags(directory_.scenes[i]);
    infos.push_back(std::move(info));
  }
  return infos;
}

Sequence NuScenesLoader::LoadSequence(const std::string& id) const {
  const std::size_t scene_index = static_cast<std::size_t>(std::find(ids_.begin(), ids_.end(), id) - ids_.begin());
  if (scene_index == ids_.size()) {
    throw InputError((tables_dir_ / "scene.json").string() + ": no scene named '" + id +
                     "'; expected an id from ListSequences()");
  }
  const ni::Scene& scene = directory_.scenes[scene_index];
  const ni::Block* block = FindBlock(scene_index);
  if (block == nullptr || (keyframes_only_ ? block->key_frames : block->frames) == 0) {
    throw InputError((tables_dir_ / "sample_data.json").string() + ": scene '" + id + "' has no " + camera_ +
                     (keyframes_only_ ? " keyframes" : " frames") + "; expected camera sample_data rows");
  }
  std::string bytes;
  if (index_path_.empty()) {
    bytes = memory_blocks_[static_cast<std::size_t>(block - directory_.blocks.data())];
  } else {
    bytes = ni::ReadBlock(index_path_, *block);
  }
  const ni::DecodedBlock decoded = ni::DecodeFrames(
      std::move(bytes), block->frames, directory_.calibs.size(),
      (index_path_.empty() ? std::string("<in-memory index>") : index_path_.string()) + " (scene " + id + ")");

  Sequence sequence;
  sequence.dataset = "nuscenes";
  sequence.id = id;
  sequence.split = ZeroVoSplit(scene.location);
  sequence.has_gt = true;
  sequence.tags = SceneTags(scene);
  const std::string sample_data_file = (tables_dir_ / "sample_data.json").string();
  nlohmann::json keyframe_indices = nlohmann::json::array();
  for (const ni::Frame& f : decoded.frames) {
    if (keyframes_only_ && !f.key_frame) continue;
    const ni::Calib& calib = directory_.calibs[f.calib];
    const Camera camera = CameraFrom(calib, f.width, f.height);
    Frame frame;
    frame.index = static_cast<std::int64_t>(sequence.frames.size());
    frame.t_ns = f.t_ns;
    frame.source_time = std::string(f.time_text);
    frame.image_path = ResolveInsideRoot(root_, std::string(f.filename),
                                         sample_data_file + ": table sample_data, token " + std::string(f.token) +
                                             ", field 'filename'")
                           .string();
    frame.T_world_cam = PoseFrom(f.ego_rotation, f.ego_translation) * PoseFrom(calib.rotation, calib.translation);
    if (sequence.frames.empty()) {
      sequence.camera = camera;
      sequence.camera_height = CameraHeightFrom(calib, camera_);
    } else if (!SameCamera(camera, sequence.camera)) {
      frame.camera = camera;
    }
    if (f.key_frame) keyframe_indices.push_back(frame.index);
    sequence.frames.push_back(std::move(frame));
  }
  sequence.metadata = {
      {"scene_token", scene.token},   {"scene_name", scene.name},       {"description", scene.description},
      {"log_token", scene.log_token}, {"logfile", scene.logfile},       {"vehicle", scene.vehicle},
      {"date_captured", scene.date_captured}, {"location", scene.location}, {"nbr_samples", scene.nbr_samples},
      {"channel", camera_},           {"keyframes_only", keyframes_only_}, {"tables_dir", tables_dir_.string()},
      {"keyframe_indices", keyframe_indices}, {"time_source", "sample_data.timestamp (microseconds, UTC)"},
  };
  return sequence;
}

bool DetectNuScenes(const fs::path& root) { return !NuScenesTablesDir(root, {}).empty(); }

std::unique_ptr<DatasetLoader> OpenNuScenes(const fs::path& root, const LoaderOptions& options) {
  return std::make_unique<NuScenesLoader>(root, options);
}

}  // namespace vo
