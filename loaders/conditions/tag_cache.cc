#include "loaders/conditions/tag_cache.h"

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "loaders/dataset_paths.h"
#include "loaders/youtube.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/output_file.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "vo-bench-condition-tags";
constexpr int kFormatVersion = 1;

std::string Hex(std::uint64_t v) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

// [A-Za-z0-9_.-] kept, anything else '_', at most 48 characters: readable
// names; the hash beside them keeps distinct ids distinct.
std::string FileStem(const std::string& text) {
  std::string out;
  for (char c : text.substr(0, 48)) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                      c == '-' || c == '.';
    out += keep ? c : '_';
  }
  if (out.empty() || out[0] == '.') out.insert(out.begin(), '_');
  return out;
}

struct FileStamp {
  std::int64_t bytes = -1;
  std::int64_t mtime_ns = 0;
};

// A video sample ("<video>#frame=<n>") is stamped by its video file.
FileStamp Stamp(const std::string& image) {
  const std::optional<VideoFrameRef> video = ParseVideoFrameImagePath(image);
  const std::string path = video ? video->video_path : image;
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return {};
  return {static_cast<std::int64_t>(st.st_size),
          static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double ReadNumber(const nlohmann::json& object, const char* name, const std::string& where) {
  const auto it = object.find(name);
  if (it == object.end()) throw InputError(where + ": measure '" + name + "' missing; expected a cache entry of " + kTaggerVersion);
  if (it->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!it->is_number()) throw InputError(where + ": measure '" + name + "' is not a number");
  return it->get<double>();
}

nlohmann::json MeasuresJson(const FrameMeasures& m) {
  return {{"upper_luminance_stops", Number(m.upper_luminance_stops)},
          {"black_fraction", Number(m.black_fraction)},
          {"clipped_area", Number(m.clipped_area)},
          {"glare_area", Number(m.glare_area)},
          {"glare_blobs", m.glare_blobs},
          {"contrast", Number(m.contrast)},
          {"dark_channel", Number(m.dark_channel)},
          {"transmission", Number(m.transmission)},
          {"edge_blur_x_px", Number(m.edge_blur_x_px)},
          {"edge_blur_y_px", Number(m.edge_blur_y_px)},
          {"edge_blur_px", Number(m.edge_blur_px)}};
}

FrameMeasures ReadMeasures(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": 'measures' is not an object");
  FrameMeasures m;
  m.upper_luminance_stops = ReadNumber(j, "upper_luminance_stops", where);
  m.black_fraction = ReadNumber(j, "black_fraction", where);
  m.clipped_area = ReadNumber(j, "clipped_area", where);
  m.glare_area = ReadNumber(j, "glare_area", where);
  m.glare_blobs = static_cast<int>(ReadNumber(j, "glare_blobs", where));
  m.contrast = ReadNumber(j, "contrast", where);
  m.dark_channel = ReadNumber(j, "dark_channel", where);
  m.transmission = ReadNumber(j, "transmission", where);
  m.edge_blur_x_px = ReadNumber(j, "edge_blur_x_px", where);
  m.edge_blur_y_px = ReadNumber(j, "edge_blur_y_px", where);
  m.edge_blur_px = ReadNumber(j, "edge_blur_px", where);
  return m;
}

nlohmann::json LensJson(const LensMeasures& m) {
  return {{"decided", m.decided},
          {"moving_ratio", Number(m.moving_ratio)},
          {"contaminated_area", Number(m.contaminated_area)},
          {"structures", m.structures},
          {"interior_brightness", Number(m.interior_brightness)}};
}

LensMeasures ReadLens(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("decided") || !j["decided"].is_boolean()) {
    throw InputError(where + ": 'lens' is not an object with a boolean 'decided'");
  }
  LensMeasures m;
  m.decided = j["decided"].get<bool>();
  m.moving_ratio = ReadNumber(j, "moving_ratio", where);
  m.contaminated_area = ReadNumber(j, "contaminated_area", where);
  m.structures = static_cast<int>(ReadNumber(j, "structures", where));
  m.interior_brightness = ReadNumber(j, "interior_brightness", where);
  return m;
}

}  // namespace

fs::path TagCacheDir(const fs::path& cache_root, const std::string& loader_name, const fs::path& dataset_root,
                     const LoaderOptions& options) {
  const fs::path root = cache_root.empty() ? UserCacheDir() : cache_root;
  if (root.empty()) return {};
  std::error_code ec;
  const fs::path absolute = fs::weakly_canonical(fs::absolute(dataset_root, ec), ec);
  std::string key = loader_name + "\n" + absolute.string();
  for (const auto& [name, value] : options) key += "\n" + name + "=" + value;
  return root / "condition-tags" /
         (FileStem(loader_name) + "-" + FileStem(absolute.filename().string()) + "-" + Hex(Fnv1a64(key)));
}

fs::path TagCacheFile(const fs::path& dir, const std::string& sequence_id) {
  return dir / (FileStem(sequence_id) + "-" + Hex(Fnv1a64(sequence_id)) + ".json");
}

std::optional<SequenceConditions> ReadTagCache(const fs::path& dir, const std::string& sequence_id, std::string* why) {
  auto stale = [&](const std::string& reason) -> std::optional<SequenceConditions> {
    if (why != nullptr) *why = reason;
    return std::nullopt;
  };
  const fs::path file = TagCacheFile(dir, sequence_id);
  std::error_code ec;
  if (!fs::exists(file, ec)) return stale("no cache entry " + file.string());
  // A few hundred bytes a frame; 1 GiB is a million-frame sequence.
  const std::string text = ReadWholeFile(file, std::uint64_t{1} << 30, "a vo-bench tag cache entry");
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  const std::string name = file.string();
  if (j.is_discarded() || !j.is_object()) throw InputError(name + ": not valid JSON; expected a vo-bench tag cache entry");
  if (j.value("format", "") != kFormat || j.value("version", 0) != kFormatVersion) {
    throw InputError(name + ": format is not " + kFormat + " version " + std::to_string(kFormatVersion));
  }
  if (j.value("tagger", "") != kTaggerVersion) {
    return stale(name + ": written by " + j.value("tagger", "?") + ", not " + kTaggerVersion);
  }
  if (j.value("sequence", "") != sequence_id) {
    throw InputError(name + ": holds sequence '" + j.value("sequence", "") + "', expected '" + sequence_id + "'");
  }
  if (!j.contains("frames") || !j["frames"].is_array()) throw InputError(name + ": 'frames' missing or not an array");
  SequenceConditions c;
  c.sequence = sequence_id;
  for (const nlohmann::json& w : j.value("warnings", nlohmann::json::array())) {
    if (w.is_string()) c.warnings.push_back(w.get<std::string>());
  }
  for (const nlohmann::json& f : j["frames"]) {
    const std::string where = name + ": frame " + std::to_string(c.frames.size());
    if (!f.is_object() || !f.contains("image") || !f["image"].is_string() || !f.contains("frame") ||
        !f["frame"].is_number_integer()) {
      throw InputError(where + ": expected an object with 'frame' (integer) and 'image' (string)");
    }
    FrameConditions frame;
    frame.frame = f["frame"].get<std::int64_t>();
    frame.image = f["image"].get<std::string>();
    const FileStamp now = Stamp(frame.image);
    if (now.bytes != f.value("bytes", std::int64_t{-2}) || now.mtime_ns != f.value("mtime_ns", std::int64_t{0})) {
      return stale(name + ": frame " + std::to_string(frame.frame) + ": " + frame.image +
                   (now.bytes < 0 ? " is gone" : " changed since it was tagged"));
    }
    frame.measures = ReadMeasures(f.value("measures", nlohmann::json()), where);
    if (f.contains("lens") && !f["lens"].is_null()) frame.lens = ReadLens(f["lens"], where);
    c.frames.push_back(std::move(frame));
  }
  return c;
}

void WriteTagCache(const fs::path& dir, const SequenceConditions& c) {
  if (c.failed_frames() > 0) return;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot create the tag cache folder (" + ec.message() + ")");
  nlohmann::json frames = nlohmann::json::array();
  for (const FrameConditions& f : c.frames) {
    const FileStamp stamp = Stamp(f.image);
    frames.push_back({{"frame", f.frame},
                      {"image", f.image},
                      {"bytes", stamp.bytes},
                      {"mtime_ns", stamp.mtime_ns},
                      {"measures", MeasuresJson(f.measures)},
                      {"lens", f.lens ? LensJson(*f.lens) : nlohmann::json(nullptr)}});
  }
  const nlohmann::json j = {{"format", kFormat},    {"version", kFormatVersion}, {"tagger", c.tagger},
                            {"sequence", c.sequence}, {"warnings", c.warnings},  {"frames", frames}};
  const fs::path file = TagCacheFile(dir, c.sequence);
  WriteFileAtomically(file, j.dump() + "\n");  // whole or not at all, with the system's reason
}

bool SameFrames(const SequenceConditions& conditions, const Sequence& sequence) {
  if (conditions.frames.size() != sequence.frames.size()) return false;
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    if (conditions.frames[i].image != sequence.frames[i].image_path ||
        conditions.frames[i].frame != sequence.frames[i].index) {
      return false;
    }
  }
  return true;
}

}  // namespace vo::conditions
