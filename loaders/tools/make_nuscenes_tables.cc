// Writes synthetic nuScenes tables at any scale, for the index benchmark:
//   make_nuscenes_tables --out DIR [--scenes 850] [--sample-data 2600000] [--version v1.0-trainval] [--seed 1]
// Output: DIR/<version>/{scene,sample,sample_data,ego_pose,calibrated_sensor,sensor,log,map}.json.
//
// The rows have the nuScenes field layout: the keys, and their order, of the
// Lyft L5 sample tables (which use the nuScenes schema), nuScenes-style
// 32-hex-digit tokens, integer microsecond timestamps and
// samples/|sweeps/<CHANNEL>/<logfile>__<CHANNEL>__<timestamp>.<ext> filenames;
// one row per line. Sensors and rates are nuScenes': 6 cameras at 12 Hz
// (1600x900), LIDAR_TOP at 20 Hz, 5 radars at 13 Hz; samples at 2 Hz; one
// ego_pose per sample_data row with the same token (as in nuScenes); one
// calibrated_sensor per sensor and scene. No images are written.

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace {

struct SensorSpec {
  const char* channel;
  const char* modality;
  double rate_hz;
  double yaw_deg;  // mounting direction
};

constexpr std::array<SensorSpec, 12> kSensors = {{
    {"CAM_FRONT", "camera", 12, 0},          {"CAM_FRONT_RIGHT", "camera", 12, -55},
    {"CAM_BACK_RIGHT", "camera", 12, -110},  {"CAM_BACK", "camera", 12, 180},
    {"CAM_BACK_LEFT", "camera", 12, 110},    {"CAM_FRONT_LEFT", "camera", 12, 55},
    {"LIDAR_TOP", "lidar", 20, 0},           {"RADAR_FRONT", "radar", 13, 0},
    {"RADAR_FRONT_LEFT", "radar", 13, 90},   {"RADAR_FRONT_RIGHT", "radar", 13, -90},
    {"RADAR_BACK_LEFT", "radar", 13, 180},   {"RADAR_BACK_RIGHT", "radar", 13, 180},
}};

constexpr const char* kLocations[] = {"singapore-onenorth", "boston-seaport", "singapore-queenstown",
                                      "singapore-hollandvillage"};
constexpr const char* kDescriptions[] = {
    "Night, big street, bus stop, high speed",  "Rain, parking lot, peds, construction",
    "Night, after rain, many peds, PMD",        "Wait at intersection, peds, trucks, bicycle",
    "Construction, train station, terrain",     "Heavy rain, nightlife district, peds crossing",
    "Parked cars, ped with umbrella, overtake", "Night, peds in sidewalk, difficult lighting",
};

std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

std::uint64_t g_seed = 1;

// 32 hex digits determined by (kind, a, b, c): no token needs storing.
void AppendToken(std::string& out, std::uint64_t kind, std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  static const char* hex = "0123456789abcdef";
  const std::uint64_t h1 = SplitMix(g_seed ^ SplitMix(kind ^ SplitMix(a ^ SplitMix(b ^ SplitMix(c)))));
  const std::uint64_t h2 = SplitMix(h1);
  out.push_back('"');
  for (const std::uint64_t h : {h1, h2}) {
    for (int i = 15; i >= 0; --i) out.push_back(hex[(h >> (4 * i)) & 0xF]);
  }
  out.push_back('"');
}

void AppendDouble(std::string& out, double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  std::string_view text(buffer, static_cast<std::size_t>(result.ptr - buffer));
  out.append(text);
  if (text.find_first_of(".e") == std::string_view::npos) out.append(".0");  // Python repr style
}

void AppendInt(std::string& out, std::int64_t x) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  out.append(buffer, static_cast<std::size_t>(result.ptr - buffer));
}

void AppendQuaternionYaw(std::string& out, double yaw, double pitch) {
  // w, x, y, z of Rz(yaw) * Ry(pitch).
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2), cp = std::cos(pitch / 2), sp = std::sin(pitch / 2);
  out.push_back('[');
  AppendDouble(out, cy * cp);
  out.append(", ");
  AppendDouble(out, -sy * sp);
  out.append(", ");
  AppendDouble(out, cy * sp);
  out.append(", ");
  AppendDouble(out, sy * cp);
  out.push_back(']');
}

// Streams one table: "[\n" row ",\n" row ... "\n]\n".
class TableWriter {
 public:
  explicit TableWriter(const std::filesystem::path& path) : file_(std::fopen(path.c_str(), "wb")), path_(path) {
    if (file_ == nullptr) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      std::exit(1);
    }
    buffer_ = "[\n";
  }
  ~TableWriter() {
    buffer_.append(rows_ == 0 ? "]\n" : "\n]\n");
    Flush();
    std::fclose(file_);
  }
  TableWriter(const TableWriter&) = delete;
  TableWriter& operator=(const TableWriter&) = delete;
  // Starts a row; the caller appends the object text to the returned string.
  std::string& Row() {
    if (rows_++ > 0) buffer_.append(",\n");
    return buffer_;
  }
  void MaybeFlush() {
    if (buffer_.size() > (std::size_t{8} << 20)) Flush();
  }
  std::uint64_t bytes() const { return written_ + buffer_.size(); }

 private:
  void Flush() {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
      std::fprintf(stderr, "write error on %s\n", path_.c_str());
      std::exit(1);
    }
    written_ += buffer_.size();
    buffer_.clear();
  }
  std::FILE* file_;
  std::filesystem::path path_;
  std::string buffer_;
  std::uint64_t rows_ = 0;
  std::uint64_t written_ = 0;
};

enum Kind : std::uint64_t { kSensorTok = 1, kCalibTok, kLogTok, kSceneTok, kSampleTok, kDataTok, kMapTok };

struct Options {
  std::filesystem::path out;
  std::int64_t scenes = 850;
  std::int64_t sample_data_rows = 2600000;
  std::string version = "v1.0-trainval";
};

// The command line; exits 2 with the usage on a bad argument.
Options ParseArguments(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--out") {
      o.out = value();
    } else if (arg == "--scenes") {
      o.scenes = std::atoll(value().c_str());
    } else if (arg == "--sample-data") {
      o.sample_data_rows = std::atoll(value().c_str());
    } else if (arg == "--version") {
      o.version = value();
    } else if (arg == "--seed") {
      g_seed = std::strtoull(value().c_str(), nullptr, 10);
    } else {
      std::fprintf(stderr,
                   "usage: make_nuscenes_tables --out DIR [--scenes 850] [--sample-data 2600000] "
                   "[--version v1.0-trainval] [--seed 1]\n");
      std::exit(2);
    }
  }
  if (o.out.empty() || o.scenes <= 0 || o.sample_data_rows < o.scenes * 12) {
    std::fprintf(stderr, "need --out DIR, --scenes > 0 and --sample-data >= 12 * scenes\n");
    std::exit(2);
  }
  return o;
}

// nuScenes-style log names: vehicle, date and time, time zone.
std::string LogfileName(std::int64_t log) {
  char name[64];
  std::snprintf(name, sizeof(name), "n%03d-2018-%02d-%02d-%02d-%02d-%02d%s", 8 + static_cast<int>(log % 8),
                1 + static_cast<int>(log % 9), 1 + static_cast<int>(log % 28), static_cast<int>(log % 24),
                static_cast<int>((log * 7) % 60), static_cast<int>((log * 13) % 60), log % 4 == 1 ? "-0400" : "+0800");
  return std::string(name);
}

void WriteSensors(const std::filesystem::path& dir) {
  TableWriter sensor(dir / "sensor.json");
  for (std::size_t s = 0; s < kSensors.size(); ++s) {
    std::string& r = sensor.Row();
    r.append("{\"modality\": \"").append(kSensors[s].modality).append("\", \"channel\": \"");
    r.append(kSensors[s].channel).append("\", \"token\": ");
    AppendToken(r, kSensorTok, s, 0, 0);
    r.append("}");
  }
}

void WriteLogs(const std::filesystem::path& dir, std::int64_t logs) {
  TableWriter log(dir / "log.json");
  for (std::int64_t l = 0; l < logs; ++l) {
    const std::string name = LogfileName(l);
    std::string& r = log.Row();
    r.append("{\"date_captured\": \"").append(name.substr(5, 10)).append("\", \"location\": \"");
    r.append(kLocations[l % 4]).append("\", \"token\": ");
    AppendToken(r, kLogTok, static_cast<std::uint64_t>(l), 0, 0);
    r.append(", \"vehicle\": \"").append(name.substr(0, 4)).append("\", \"logfile\": \"").append(name).append("\"}");
  }
}

void WriteMaps(const std::filesystem::path& dir, std::int64_t logs) {
  TableWriter map(dir / "map.json");
  for (int m = 0; m < 4; ++m) {
    std::string& r = map.Row();
    r.append("{\"log_tokens\": [");
    bool first = true;
    for (std::int64_t l = m; l < logs; l += 4) {
      if (!first) r.append(", ");
      first = false;
      AppendToken(r, kLogTok, static_cast<std::uint64_t>(l), 0, 0);
    }
    r.append("], \"token\": ");
    AppendToken(r, kMapTok, static_cast<std::uint64_t>(m), 0, 0);
    r.append(", \"filename\": \"maps/").append(kLocations[m]).append(".png\", \"category\": \"semantic_prior\"}");
  }
}

// How one scene's rows are laid out in time.
struct SceneLayout {
  std::array<std::int64_t, kSensors.size()> per_sensor{};  // sample_data rows per sensor
  std::int64_t samples = 0;                                // at 2 Hz
  std::int64_t t0_us = 0;
};

SceneLayout LayOutScene(std::int64_t scene, const Options& o) {
  double rate_sum = 0;
  for (const SensorSpec& s : kSensors) rate_sum += s.rate_hz;
  SceneLayout layout;
  const std::int64_t rows = o.sample_data_rows / o.scenes + (scene < o.sample_data_rows % o.scenes ? 1 : 0);
  // Rows per sensor, by rate; the remainder goes to the lidar.
  std::int64_t assigned = 0;
  for (std::size_t s = 0; s < kSensors.size(); ++s) {
    layout.per_sensor[s] =
        static_cast<std::int64_t>(std::floor(static_cast<double>(rows) * kSensors[s].rate_hz / rate_sum));
    assigned += layout.per_sensor[s];
  }
  layout.per_sensor[6] += rows - assigned;
  const double duration = static_cast<double>(layout.per_sensor[0]) / kSensors[0].rate_hz;
  layout.samples = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(duration * 2)));
  layout.t0_us = 1526915243047392 + scene * 40000000;
  return layout;
}

void WriteSceneRow(TableWriter& scene_table, std::int64_t scene, std::int64_t log, const SceneLayout& layout) {
  const auto sc = static_cast<std::uint64_t>(scene);
  const std::int64_t samples = layout.samples;
  std::string& r = scene_table.Row();
  r.append("{\"description\": \"").append(kDescriptions[scene % 8]).append("\", \"log_token\": ");
  AppendToken(r, kLogTok, static_cast<std::uint64_t>(log), 0, 0);
  char name[32];
  std::snprintf(name, sizeof(name), "scene-%04lld", static_cast<long long>(scene + 1));
  r.append(", \"name\": \"").append(name).append("\", \"first_sample_token\": ");
  AppendToken(r, kSampleTok, sc, 0, 0);
  r.append(", \"last_sample_token\": ");
  AppendToken(r, kSampleTok, sc, static_cast<std::uint64_t>(samples - 1), 0);
  r.append(", \"nbr_samples\": ");
  AppendInt(r, samples);
  r.append(", \"token\": ");
  AppendToken(r, kSceneTok, sc, 0, 0);
  r.append("}");
}

void WriteSampleRows(TableWriter& sample_table, std::int64_t scene, const SceneLayout& layout) {
  const auto sc = static_cast<std::uint64_t>(scene);
  const std::int64_t samples = layout.samples;
  const std::int64_t t0 = layout.t0_us;
  for (std::int64_t k = 0; k < samples; ++k) {
    std::string& r = sample_table.Row();
    r.append("{\"next\": ");
    if (k + 1 < samples) AppendToken(r, kSampleTok, sc, static_cast<std::uint64_t>(k + 1), 0); else r.append("\"\"");
    r.append(", \"prev\": ");
    if (k > 0) AppendToken(r, kSampleTok, sc, static_cast<std::uint64_t>(k - 1), 0); else r.append("\"\"");
    r.append(", \"token\": ");
    AppendToken(r, kSampleTok, sc, static_cast<std::uint64_t>(k), 0);
    r.append(", \"scene_token\": ");
    AppendToken(r, kSceneTok, sc, 0, 0);
    r.append(", \"timestamp\": ");
    AppendInt(r, t0 + k * 500000);
    r.append("}");
  }
}

// One calibrated_sensor per sensor and scene.
void WriteCalibrations(TableWriter& calib_table, std::int64_t scene) {
  const auto sc = static_cast<std::uint64_t>(scene);
  for (std::size_t s = 0; s < kSensors.size(); ++s) {
    const SensorSpec& spec = kSensors[s];
    const bool camera = std::string_view(spec.modality) == "camera";
    std::string& r = calib_table.Row();
    r.append("{\"sensor_token\": ");
    AppendToken(r, kSensorTok, s, 0, 0);
    r.append(", \"rotation\": ");
    if (camera) {
      // Ego (x forward, z up) -> camera (z forward, y down), turned by the mounting yaw.
      const double yaw = spec.yaw_deg * M_PI / 180.0;
      const double c = std::cos(yaw / 2), sn = std::sin(yaw / 2);
      // q_yaw * q(0.5, -0.5, 0.5, -0.5), Hamilton product.
      const double w = 0.5 * c + 0.5 * sn;
      const double x = -0.5 * c - 0.5 * sn;
      const double y = 0.5 * c - 0.5 * sn;
      const double z = -0.5 * c + 0.5 * sn;
      r.append("[");
      AppendDouble(r, w);
      r.append(", ");
      AppendDouble(r, x);
      r.append(", ");
      AppendDouble(r, y);
      r.append(", ");
      AppendDouble(r, z);
      r.append("], \"camera_intrinsic\": [[1266.417203046554, 0.0, 816.2670197447984], [0.0, 1266.417203046554, "
               "491.50706579294757], [0.0, 0.0, 1.0]]");
    } else {
      AppendQuaternionYaw(r, spec.yaw_deg * M_PI / 180.0, 0.0);
      r.append(", \"camera_intrinsic\": []");
    }
    r.append(", \"translation\": [");
    AppendDouble(r, 1.70079118954 - 0.3 * static_cast<double>(s % 3));
    r.append(", ");
    AppendDouble(r, 0.0159456324149 + 0.1 * static_cast<double>(s % 5));
    r.append(", ");
    AppendDouble(r, 1.51095763913);
    r.append("], \"token\": ");
    AppendToken(r, kCalibTok, sc, s, 0);
    r.append("}");
  }
}

// sample_data and ego_pose rows (one ego pose per sample_data row, same token).
void WriteSensorData(TableWriter& data_table, TableWriter& ego_table, std::int64_t scene, const std::string& logname,
                     const SceneLayout& layout) {
  const auto sc = static_cast<std::uint64_t>(scene);
  const std::int64_t samples = layout.samples;
  const std::int64_t t0 = layout.t0_us;
  const auto& per_sensor = layout.per_sensor;
  // Ego trajectory of the scene: an arc at ~8 m/s.
  const double x0 = 300.0 + 37.0 * static_cast<double>(scene % 23), y0 = 600.0 + 53.0 * static_cast<double>(scene % 17);
  const double yaw0 = 0.37 * static_cast<double>(scene), yaw_rate = 0.02 * (scene % 2 == 0 ? 1 : -1), speed = 8.0;
  for (std::size_t s = 0; s < kSensors.size(); ++s) {
    const SensorSpec& spec = kSensors[s];
    const bool camera = std::string_view(spec.modality) == "camera";
    const std::string ext = camera ? "jpg" : (std::string_view(spec.modality) == "lidar" ? "pcd.bin" : "pcd");
    const std::int64_t n = per_sensor[s];
    const std::int64_t offset_us = static_cast<std::int64_t>(s) * 4167;
    for (std::int64_t j = 0; j < n; ++j) {
      const std::int64_t t_us = t0 + offset_us + std::llround(static_cast<double>(j) * 1e6 / spec.rate_hz);
      const double t = static_cast<double>(t_us - t0) * 1e-6;
      // A keyframe is the sensor's row nearest to a sample time (2 Hz); a
      // sweep belongs to the sample that follows it (nuScenes convention).
      const std::int64_t nearest = std::llround(static_cast<double>(j) * 2.0 / spec.rate_hz);
      const bool key = std::llround(0.5 * static_cast<double>(nearest) * spec.rate_hz) == j;
      std::int64_t sample = key ? nearest : static_cast<std::int64_t>(std::ceil(t * 2 - 1e-9));
      sample = std::min(sample, samples - 1);
      std::string& r = data_table.Row();
      r.append("{\"width\": ").append(camera ? "1600" : "0").append(", \"height\": ").append(camera ? "900" : "0");
      r.append(", \"calibrated_sensor_token\": ");
      AppendToken(r, kCalibTok, sc, s, 0);
      r.append(", \"token\": ");
      AppendToken(r, kDataTok, sc, s, static_cast<std::uint64_t>(j));
      r.append(", \"sample_token\": ");
      AppendToken(r, kSampleTok, sc, static_cast<std::uint64_t>(sample), 0);
      r.append(key ? ", \"is_key_frame\": true, \"prev\": " : ", \"is_key_frame\": false, \"prev\": ");
      if (j > 0) AppendToken(r, kDataTok, sc, s, static_cast<std::uint64_t>(j - 1)); else r.append("\"\"");
      r.append(", \"fileformat\": \"").append(camera ? "jpg" : "pcd").append("\", \"ego_pose_token\": ");
      AppendToken(r, kDataTok, sc, s, static_cast<std::uint64_t>(j));
      r.append(", \"timestamp\": ");
      AppendInt(r, t_us);
      r.append(", \"next\": ");
      if (j + 1 < n) AppendToken(r, kDataTok, sc, s, static_cast<std::uint64_t>(j + 1)); else r.append("\"\"");
      r.append(", \"filename\": \"").append(key ? "samples/" : "sweeps/").append(spec.channel).append("/");
      r.append(logname).append("__").append(spec.channel).append("__");
      AppendInt(r, t_us);
      r.append(".").append(ext).append("\"}");

      const double yaw = yaw0 + yaw_rate * t;
      const double x = x0 + speed / yaw_rate * (std::sin(yaw) - std::sin(yaw0));
      const double y = y0 - speed / yaw_rate * (std::cos(yaw) - std::cos(yaw0));
      std::string& e = ego_table.Row();
      e.append("{\"rotation\": ");
      AppendQuaternionYaw(e, yaw, 0.01 * std::sin(t));
      e.append(", \"translation\": [");
      AppendDouble(e, x);
      e.append(", ");
      AppendDouble(e, y);
      e.append(", 0.0], \"token\": ");
      AppendToken(e, kDataTok, sc, s, static_cast<std::uint64_t>(j));
      e.append(", \"timestamp\": ");
      AppendInt(e, t_us);
      e.append("}");
      data_table.MaybeFlush();
      ego_table.MaybeFlush();
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = ParseArguments(argc, argv);
  const std::filesystem::path dir = o.out / o.version;
  std::filesystem::create_directories(dir);
  const std::int64_t scenes = o.scenes, sample_data_rows = o.sample_data_rows;
  const std::int64_t logs = std::max<std::int64_t>(1, scenes * 68 / 850);
  WriteSensors(dir);
  WriteLogs(dir, logs);
  WriteMaps(dir, logs);

  TableWriter scene_table(dir / "scene.json");
  TableWriter sample_table(dir / "sample.json");
  TableWriter calib_table(dir / "calibrated_sensor.json");
  TableWriter data_table(dir / "sample_data.json");
  TableWriter ego_table(dir / "ego_pose.json");
  std::int64_t total_samples = 0;
  for (std::int64_t scene = 0; scene < scenes; ++scene) {
    const std::int64_t log = scene % logs;
    const SceneLayout layout = LayOutScene(scene, o);
    total_samples += layout.samples;
    WriteSceneRow(scene_table, scene, log, layout);
    WriteSampleRows(sample_table, scene, layout);
    WriteCalibrations(calib_table, scene);
    WriteSensorData(data_table, ego_table, scene, LogfileName(log), layout);
    sample_table.MaybeFlush();
  }
  std::printf("{\"dir\": \"%s\", \"scenes\": %lld, \"samples\": %lld, \"sample_data\": %lld, \"ego_pose\": %lld, "
              "\"calibrated_sensor\": %lld, \"logs\": %lld, \"sample_data_bytes\": %llu, \"ego_pose_bytes\": %llu}\n",
              dir.c_str(), static_cast<long long>(scenes), static_cast<long long>(total_samples),
              static_cast<long long>(sample_data_rows), static_cast<long long>(sample_data_rows),
              static_cast<long long>(scenes * 12), static_cast<long long>(logs),
              static_cast<unsigned long long>(data_table.bytes()), static_cast<unsigned long long>(ego_table.bytes()));
  return 0;
}
