#include "loaders/argoverse2.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <optional>

#include <Eigen/Geometry>

#include "loaders/arrow_ipc.h"
#include "util/finite_number.h"
#include "util/input_file.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSplits[] = {"train", "val", "test"};
constexpr const char* kPoseFile = "city_SE3_egovehicle.feather";
constexpr const char* kExtrinsicsFile = "calibration/egovehicle_SE3_sensor.feather";
constexpr const char* kIntrinsicsFile = "calibration/intrinsics.feather";

// Height of the egovehicle frame's origin (the centre of the rear axle) above
// the ground. The Argoverse maintainers give ~0.33 m for the Argoverse 1 fleet
// (argoverse-api issue #286: ring cameras ~1.68 m above the ground); AV2's
// documentation states no figure. The AV2 calibrations agree with the same
// offset: ring_front_center sits at tz_m ~1.40 m, which would put a
// roof-mounted camera below a Ford Fusion's roof if the origin were on the
// ground.
constexpr double kEgoOriginAboveGroundM = 0.33;

struct StampedPose {
  std::int64_t t_ns = 0;
  Eigen::Quaterniond rotation;
  Eigen::Vector3d translation;
};

std::string Rel(const std::string& split, const std::string& log, const std::string& tail = "") {
  fs::path p = fs::path(split) / log;
  if (!tail.empty()) p /= tail;
  return p.generic_string();
}

bool Exists(const fs::path& path) {
  std::error_code ec;
  return fs::exists(path, ec);
}

bool IsDirectory(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec);
}

// Quaternion qw,qx,qy,qz (scalar first, as AV2 stores it) and tx_m,ty_m,tz_m
// of row `row`, checked to be finite and of unit norm.
StampedPose PoseRow(const ArrowTable& table, std::size_t row) {
  const double qw = table.DoubleColumn("qw")[row], qx = table.DoubleColumn("qx")[row];
  const double qy = table.DoubleColumn("qy")[row], qz = table.DoubleColumn("qz")[row];
  const Eigen::Vector3d t(table.DoubleColumn("tx_m")[row], table.DoubleColumn("ty_m")[row],
                          table.DoubleColumn("tz_m")[row]);
  const Eigen::Quaterniond q(qw, qx, qy, qz);
  const double norm = q.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > 1e-3 || !t.allFinite()) {
    throw InputError(table.source + ": row " + std::to_string(row) + ": quaternion (qw,qx,qy,qz) = (" +
                     std::to_string(qw) + ", " + std::to_string(qx) + ", " + std::to_string(qy) + ", " +
                     std::to_string(qz) + ") with norm " + std::to_string(norm) +
                     ", translation finite: " + (t.allFinite() ? "yes" : "no") +
                     "; expected a unit quaternion and a finite translation");
  }
  for (int k = 0; k < 3; ++k) {
    const std::string why = PositionViolation(t[k]);
    if (!why.empty()) {
      throw InputError(table.source + ": row " + std::to_string(row) + ": " + (k == 0 ? "tx_m" : k == 1 ? "ty_m" : "tz_m") +
                       ": " + why);
    }
  }
  return {0, q.normalized(), t};
}

// T_city_ego rows sorted by time. A repeated stamp keeps its first row and is
// counted in *duplicates.
std::vector<StampedPose> ReadEgoPoses(const fs::path& file, std::size_t* duplicates) {
  const ArrowTable table = ReadFeather(file);
  const std::vector<std::int64_t>& stamps = table.Int64Column("timestamp_ns");
  std::vector<StampedPose> poses;
  poses.reserve(table.num_rows);
  for (std::size_t i = 0; i < table.num_rows; ++i) {
    poses.push_back(PoseRow(table, i));
    poses.back().t_ns = stamps[i];
  }
  std::stable_sort(poses.begin(), poses.end(),
                   [](const StampedPose& a, const StampedPose& b) { return a.t_ns < b.t_ns; });
  const auto last = std::unique(poses.begin(), poses.end(),
                                [](const StampedPose& a, const StampedPose& b) { return a.t_ns == b.t_ns; });
  *duplicates = static_cast<std::size_t>(poses.end() - last);
  poses.erase(last, poses.end());
  return poses;
}

std::size_t SensorRow(const ArrowTable& table, const std::string& sensor) {
  const std::vector<std::string>& names = table.StringColumn("sensor_name");
  const auto it = std::find(names.begin(), names.end(), sensor);
  if (it == names.end()) {
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    throw InputError(table.source + ": no row with sensor_name '" + sensor + "'; rows: " + known);
  }
  if (std::find(it + 1, names.end(), sensor) != names.end()) {
    throw InputError(table.source + ": sensor_name '" + sensor + "' appears twice; expected one row per sensor");
  }
  return static_cast<std::size_t>(it - names.begin());
}

Camera ReadIntrinsics(const fs::path& file, const std::string& camera) {
  const ArrowTable table = ReadFeather(file);
  const std::size_t row = SensorRow(table, camera);
  Camera cam;
  cam.fx = table.DoubleColumn("fx_px")[row];
  cam.fy = table.DoubleColumn("fy_px")[row];
  cam.cx = table.DoubleColumn("cx_px")[row];
  cam.cy = table.DoubleColumn("cy_px")[row];
  const std::int64_t width = table.Int64Column("width_px")[row];
  const std::int64_t height = table.Int64Column("height_px")[row];
  const bool finite = std::isfinite(cam.fx) && std::isfinite(cam.fy) && std::isfinite(cam.cx) && std::isfinite(cam.cy);
  if (!finite || cam.fx <= 0 || cam.fy <= 0 || width <= 0 || height <= 0 || width > 1 << 16 || height > 1 << 16) {
    throw InputError(table.source + ": row " + std::to_string(row) + " (" + camera + "): fx_px " +
                     std::to_string(cam.fx) + ", fy_px " + std::to_string(cam.fy) + ", width_px " +
                     std::to_string(width) + ", height_px " + std::to_string(height) +
                     "; expected positive focal lengths and an image size of 1..65536 pixels");
  }
  cam.width = static_cast<int>(width);
  cam.height = static_cast<int>(height);
  cam.provenance = CameraProvenance::kCalibrated;
  return cam;
}

struct Image {
  std::int64_t t_ns = 0;
  std::string stem;
  fs::path path;
};

std::optional<std::int64_t> ParseStamp(const std::string& text) {
  if (text.empty() || text.size() > 19 || !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  std::int64_t value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

// The .jpg files of a camera folder, resolved inside the root, in time order.
std::vector<Image> ListImages(const fs::path& root, const std::string& rel_dir, const fs::path& dir) {
  std::vector<Image> images;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot list (" + ec.message() + ")");
  for (const fs::directory_entry& entry : it) {
    const fs::path name = entry.path().filename();
    if (name.extension() != ".jpg") continue;
    const std::string stem = name.stem().string();
    const std::optional<std::int64_t> t_ns = ParseStamp(stem);
    if (!t_ns) {
      throw InputError(entry.path().string() + ": image file name is not <timestamp_ns>.jpg with a 64-bit integer");
    }
    const std::string rel = rel_dir + "/" + name.string();
    images.push_back({*t_ns, stem, ResolveInsideRoot(root, rel, dir.string() + " (image " + name.string() + ")")});
  }
  std::sort(images.begin(), images.end(), [](const Image& a, const Image& b) { return a.t_ns < b.t_ns; });
  return images;
}

std::size_t CountImages(const fs::path& dir) {
  std::size_t count = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() == ".jpg") ++count;
  }
  return count;
}

struct EgoPoseAt {
  std::optional<Rigid3d> pose;
  bool interpolated = false;
  std::int64_t gap_ns = 0;  // spacing of the two rows interpolated between
};

// Exact row, else slerp + linear between the neighbours; nothing outside the
// rows' time span.
EgoPoseAt LookUpEgoPose(const std::vector<StampedPose>& poses, std::int64_t t_ns) {
  const auto next = std::lower_bound(poses.begin(), poses.end(), t_ns,
                                     [](const StampedPose& p, std::int64_t t) { return p.t_ns < t; });
  EgoPoseAt result;
  if (next != poses.end() && next->t_ns == t_ns) {
    result.pose = Rigid3d::FromQuaternion(next->rotation, next->translation);
    return result;
  }
  if (next == poses.begin() || next == poses.end()) return result;
  const StampedPose& prev = *(next - 1);
  // Differences in unsigned arithmetic: stamps near 3e17 lose nanoseconds as
  // doubles, and t_next > t > t_prev so both differences fit.
  const std::uint64_t span = static_cast<std::uint64_t>(next->t_ns) - static_cast<std::uint64_t>(prev.t_ns);
  const std::uint64_t offset = static_cast<std::uint64_t>(t_ns) - static_cast<std::uint64_t>(prev.t_ns);
  const double alpha = static_cast<double>(offset) / static_cast<double>(span);
  const Eigen::Quaterniond q = prev.rotation.slerp(alpha, next->rotation);
  const Eigen::Vector3d t = (1.0 - alpha) * prev.translation + alpha * next->translation;
  result.pose = Rigid3d::FromQuaternion(q, t);
  result.interpolated = true;
  result.gap_ns = span > static_cast<std::uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<std::int64_t>(span);
  return result;
}

const std::map<std::string, std::string>& CityNames() {
  // av2 geometry/utm.py city codes.
  static const std::map<std::string, std::string> names = {{"ATX", "Austin"},   {"DTW", "Detroit"},
                                                           {"MIA", "Miami"},    {"PAO", "Palo Alto"},
                                                           {"PIT", "Pittsburgh"}, {"WDC", "Washington DC"}};
  return names;
}

// City code and map file name of a log, from map/log_map_archive_*.json.
std::pair<std::string, std::string> FindCity(const fs::path& map_dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(map_dir, ec), end; !ec && it != end; it.increment(ec)) {
    names.push_back(it->path().filename().string());
  }
  std::sort(names.begin(), names.end());
  for (const std::string& name : names) {
    const std::string city = Argoverse2CityFromMapFileName(name);
    if (!city.empty()) return {city, name};
  }
  return {};
}

std::vector<ConditionTag> LocationTags(const std::string& city, const std::string& map_file) {
  if (city.empty()) return {};
  return {{"location", city, TagSource::kDatasetField, "map/" + map_file}};
}

// T_ego_cam of `camera` from calibration/egovehicle_SE3_sensor.feather.
Rigid3d CameraExtrinsics(const fs::path& file, const std::string& camera) {
  const ArrowTable extrinsics = ReadFeather(file);
  const StampedPose row = PoseRow(extrinsics, SensorRow(extrinsics, camera));
  return Rigid3d::FromQuaternion(row.rotation, row.translation);
}

// The camera's height above the road from its extrinsics: tz_m in the
// egovehicle frame plus the egovehicle origin's height above the ground.
CameraHeight CameraHeightAboveGround(const Rigid3d& T_ego_cam, const std::string& camera) {
  return CameraHeight{
      T_ego_cam.translation.z() + kEgoOriginAboveGroundM,
      "Argoverse 2 egovehicle_SE3_sensor tz_m of " + camera + " + 0.33 m: the egovehicle origin is the rear "
      "axle centre, which the Argoverse maintainers put ~0.33 m above the ground (argoverse-api issue #286, "
      "Argoverse 1 fleet; the AV2 documentation gives no figure)"};
}

}  // namespace

const std::vector<std::string>& Argoverse2CameraNames() {
  static const std::vector<std::string> names = {
      "ring_front_center", "ring_front_left",  "ring_front_right",  "ring_side_left",    "ring_side_right",
      "ring_rear_left",    "ring_rear_right",  "stereo_front_left", "stereo_front_right"};
  return names;
}

std::string Argoverse2CityFromMapFileName(const std::string& file_name) {
  static const std::string kPrefix = "log_map_archive_";
  static const std::string kSuffix = ".json";
  if (file_name.size() <= kPrefix.size() + kSuffix.size() || file_name.rfind(kPrefix, 0) != 0 ||
      file_name.compare(file_name.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
    return "";
  }
  const std::size_t city_marker = file_name.rfind("_city_");
  if (city_marker == std::string::npos || city_marker <= kPrefix.size()) return "";
  const std::size_t start = file_name.rfind('_', city_marker - 1);
  if (start == std::string::npos || start + 1 >= city_marker) return "";
  const std::string city = file_name.substr(start + 1, city_marker - start - 1);
  const bool upper = std::all_of(city.begin(), city.end(), [](char c) { return c >= 'A' && c <= 'Z'; });
  return upper && city.size() <= 8 ? city : "";
}

Argoverse2Loader::Argoverse2Loader(const fs::path& root, const LoaderOptions& options) : root_(root) {
  for (const auto& [key, value] : options) {
    if (key != "camera") {
      throw InputError("argoverse2 loader: unknown option '" + key + "'; expected camera=<camera name>|all");
    }
    const std::vector<std::string>& names = Argoverse2CameraNames();
    if (value != "all" && std::find(names.begin(), names.end(), value) == names.end()) {
      std::string known;
      for (const std::string& n : names) known += n + "|";
      throw InputError("argoverse2 loader: unknown camera '" + value + "'; expected camera=" + known + "all");
    }
    camera_ = value;
  }
}

std::vector<Argoverse2Loader::LogRef> Argoverse2Loader::Logs() const {
  std::vector<LogRef> logs;
  for (const char* split : kSplits) {
    const fs::path split_dir = root_ / split;
    if (!IsDirectory(split_dir)) continue;
    ResolveInsideRoot(root_, split, "argoverse2 split folder " + split_dir.string());
    std::vector<std::string> ids;
    std::error_code ec;
    for (fs::directory_iterator it(split_dir, ec), end; !ec && it != end; it.increment(ec)) {
      const std::string id = it->path().filename().string();
      // A log folder has its pose table or its calibration; anything else is not a log.
      if (IsDirectory(it->path()) && (Exists(it->path() / kPoseFile) || Exists(it->path() / "calibration"))) {
        ids.push_back(id);
      }
    }
    if (ec) throw InputError(split_dir.string() + ": cannot list (" + ec.message() + ")");
    std::sort(ids.begin(), ids.end());
    for (const std::string& id : ids) {
      ResolveInsideRoot(root_, Rel(split, id), "argoverse2 log folder " + (split_dir / id).string());
      if (camera_ != "all") {
        logs.push_back({split, id, camera_});
        continue;
      }
      for (const std::string& camera : Argoverse2CameraNames()) {
        if (IsDirectory(split_dir / id / "sensors/cameras" / camera)) logs.push_back({split, id, camera});
      }
    }
  }
  return logs;
}

std::vector<SequenceInfo> Argoverse2Loader::ListSequences() const {
  std::vector<SequenceInfo> infos;
  for (const LogRef& log : Logs()) {
    SequenceInfo info;
    info.id = camera_ == "all" ? log.log_id + "/" + log.camera : log.log_id;
    info.split = log.split;
    const std::string rel_dir = Rel(log.split, log.log_id, "sensors/cameras/" + log.camera);
    const fs::path dir = ResolveInsideRoot(root_, rel_dir, "argoverse2 camera folder " + (root_ / rel_dir).string());
    info.frames = IsDirectory(dir) ? CountImages(dir) : 0;
    info.has_gt = info.frames > 0 && Exists(root_ / log.split / log.log_id / kPoseFile);
    const std::string rel_map = Rel(log.split, log.log_id, "map");
    const auto [city, map_file] =
        FindCity(ResolveInsideRoot(root_, rel_map, "argoverse2 map folder " + (root_ / rel_map).string()));
    info.tags = LocationTags(city, map_file);
    infos.push_back(std::move(info));
  }
  return infos;
}

Argoverse2Loader::LogRef Argoverse2Loader::FindSequence(const std::string& id) const {
  std::string log_id = id;
  std::string camera = camera_;
  if (camera_ == "all") {
    const std::size_t slash = id.find('/');
    if (slash == std::string::npos) {
      throw InputError("argoverse2: sequence id '" + id + "' has no camera; with camera=all ids are <log_id>/<camera>");
    }
    log_id = id.substr(0, slash);
    camera = id.substr(slash + 1);
    const std::vector<std::string>& names = Argoverse2CameraNames();
    if (std::find(names.begin(), names.end(), camera) == names.end()) {
      throw InputError("argoverse2: sequence id '" + id + "' names an unknown camera '" + camera + "'");
    }
  }
  if (log_id.empty() || log_id == "." || log_id == ".." || log_id.find('/') != std::string::npos ||
      log_id.find('\\') != std::string::npos) {
    throw InputError("argoverse2: sequence id '" + id + "' is not a log id");
  }
  for (const char* split : kSplits) {
    const fs::path dir = root_ / split / log_id;
    if (IsDirectory(dir)) return {split, log_id, camera};
  }
  throw InputError("argoverse2: unknown sequence '" + id + "'; expected a log folder under " + root_.string() +
                   "/{train,val,test}");
}

Sequence Argoverse2Loader::LoadSequence(const std::string& id) const {
  const LogRef log = FindSequence(id);
  const auto resolve = [&](const std::string& tail, const std::string& what) {
    const std::string rel = Rel(log.split, log.log_id, tail);
    return ResolveInsideRoot(root_, rel, "argoverse2 " + what + " " + (root_ / rel).string());
  };
  ResolveInsideRoot(root_, Rel(log.split, log.log_id), "argoverse2 log folder");

  Sequence seq;
  seq.dataset = "argoverse2";
  seq.id = id;
  seq.split = log.split;
  seq.metadata["log"] = log.log_id;
  seq.metadata["camera"] = log.camera;
  const auto [city, map_file] = FindCity(resolve("map", "map folder"));
  seq.tags = LocationTags(city, map_file);
  if (!city.empty()) {
    seq.metadata["city"] = city;
    const auto name = CityNames().find(city);
    if (name != CityNames().end()) seq.metadata["city_name"] = name->second;
    seq.metadata["map_file"] = map_file;
  }

  const std::string rel_images = Rel(log.split, log.log_id, "sensors/cameras/" + log.camera);
  const fs::path image_dir = resolve("sensors/cameras/" + log.camera, "camera folder");
  const fs::path pose_file = resolve(kPoseFile, "ego poses");
  if (!IsDirectory(image_dir)) {
    seq.metadata["missing_camera"] = "no image folder " + rel_images;
    std::string reason = "no image folder " + rel_images;
    if (Exists(pose_file)) {
      std::size_t duplicates = 0;
      try {
        reason += "; its " + std::to_string(ReadEgoPoses(pose_file, &duplicates).size()) +
                  " ego poses export as the camera's trajectory with `vo-bench convert --poses-only`";
      } catch (const InputError& e) {
        reason += "; its ego poses cannot be read either (" + std::string(e.what()) + ")";
      }
    }
    seq.metadata[kNoFramesKey] = reason;
    return seq;
  }
  seq.camera = ReadIntrinsics(resolve(kIntrinsicsFile, "intrinsics"), log.camera);
  const std::vector<Image> images = ListImages(root_, rel_images, image_dir);
  if (images.empty()) seq.metadata[kNoFramesKey] = "no .jpg image in " + rel_images;

  if (!Exists(pose_file)) {
    seq.metadata["poses"] = "absent: no " + std::string(kPoseFile);
    for (const Image& image : images) {
      Frame frame;
      frame.index = static_cast<std::int64_t>(seq.frames.size());
      frame.t_ns = image.t_ns;
      frame.source_time = image.stem;
      frame.image_path = image.path.string();
      seq.frames.push_back(std::move(frame));
    }
    return seq;
  }
  std::size_t duplicates = 0;
  const std::vector<StampedPose> ego = ReadEgoPoses(pose_file, &duplicates);
  const Rigid3d T_ego_cam = CameraExtrinsics(resolve(kExtrinsicsFile, "extrinsics"), log.camera);
  seq.camera_height = CameraHeightAboveGround(T_ego_cam, log.camera);

  std::size_t exact = 0, interpolated = 0, dropped = 0;
  std::int64_t max_gap = 0;
  for (const Image& image : images) {
    const EgoPoseAt at = LookUpEgoPose(ego, image.t_ns);
    if (!at.pose) {
      ++dropped;
      continue;
    }
    Frame frame;
    frame.index = static_cast<std::int64_t>(seq.frames.size());
    frame.t_ns = image.t_ns;
    frame.source_time = image.stem;
    frame.image_path = image.path.string();
    frame.T_world_cam = *at.pose * T_ego_cam;
    frame.pose_interpolated = at.interpolated;
    (at.interpolated ? interpolated : exact) += 1;
    max_gap = std::max(max_gap, at.gap_ns);
    seq.frames.push_back(std::move(frame));
  }
  seq.has_gt = !seq.frames.empty();
  if (!images.empty() && seq.frames.empty()) {
    seq.metadata[kNoFramesKey] = "all " + std::to_string(images.size()) + " images of " + rel_images +
                                 " lie outside the time span of the ego poses";
  }
  seq.metadata["ego_pose_rows"] = ego.size();
  seq.metadata["frames_exact_pose"] = exact;
  seq.metadata["frames_interpolated_pose"] = interpolated;
  seq.metadata["frames_dropped_outside_poses"] = dropped;
  seq.metadata["max_interpolation_gap_ns"] = max_gap;
  if (duplicates > 0) seq.metadata["duplicate_pose_stamps_ignored"] = duplicates;
  if (!ego.empty()) {
    seq.metadata["pose_time_span_ns"] = {ego.front().t_ns, ego.back().t_ns};
  }
  return seq;
}

Sequence Argoverse2Loader::LoadPoses(const std::string& id) const {
  Sequence seq = LoadSequence(id);
  if (!seq.frames.empty()) {
    for (Frame& frame : seq.frames) frame.image_path.clear();
    return seq;
  }
  const LogRef log = FindSequence(id);
  const auto resolve = [&](const std::string& tail, const std::string& what) {
    const std::string rel = Rel(log.split, log.log_id, tail);
    return ResolveInsideRoot(root_, rel, "argoverse2 " + what + " " + (root_ / rel).string());
  };
  const fs::path pose_file = resolve(kPoseFile, "ego poses");
  if (!Exists(pose_file)) return seq;  // no poses either: the reason stays
  // No image to stamp frames: one frame per ego pose row, the camera's pose
  // through its extrinsics.
  std::size_t duplicates = 0;
  const std::vector<StampedPose> ego = ReadEgoPoses(pose_file, &duplicates);
  const Rigid3d T_ego_cam = CameraExtrinsics(resolve(kExtrinsicsFile, "extrinsics"), log.camera);
  seq.camera_height = CameraHeightAboveGround(T_ego_cam, log.camera);
  const fs::path intrinsics = resolve(kIntrinsicsFile, "intrinsics");
  if (Exists(intrinsics)) seq.camera = ReadIntrinsics(intrinsics, log.camera);
  for (const StampedPose& p : ego) {
    Frame frame;
    frame.index = static_cast<std::int64_t>(seq.frames.size());
    frame.t_ns = p.t_ns;
    frame.source_time = std::to_string(p.t_ns);
    frame.T_world_cam = Rigid3d::FromQuaternion(p.rotation, p.translation) * T_ego_cam;
    seq.frames.push_back(std::move(frame));
  }
  seq.has_gt = !seq.frames.empty();
  seq.metadata.erase(kNoFramesKey);
  seq.metadata["poses_only"] = "the " + log.camera + " pose at each of the " + std::to_string(ego.size()) +
                               " ego poses of " + std::string(kPoseFile) +
                               " (T_city_ego * T_ego_cam); the log has no images of that camera";
  seq.metadata["ego_pose_rows"] = ego.size();
  if (duplicates > 0) seq.metadata["duplicate_pose_stamps_ignored"] = duplicates;
  return seq;
}

bool DetectArgoverse2(const fs::path& root) {
  for (const char* split : kSplits) {
    std::error_code ec;
    int looked = 0;
    for (fs::directory_iterator it(root / split, ec), end; !ec && it != end && looked < 16; it.increment(ec), ++looked) {
      if (Exists(it->path() / kPoseFile) || Exists(it->path() / kExtrinsicsFile)) return true;
    }
  }
  return false;
}

std::unique_ptr<DatasetLoader> OpenArgoverse2(const fs::path& root, const LoaderOptions& options) {
  return std::make_unique<Argoverse2Loader>(root, options);
}

}  // namespace vo
