#include "loaders/plain.h"

#include <cstdint>
#include <limits>

#include "metrics/trajectory_io.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

std::optional<CameraProvenance> ParseProvenance(const std::string& text) {
  for (CameraProvenance p : {CameraProvenance::kCalibrated, CameraProvenance::kEstimated, CameraProvenance::kUnknown}) {
    if (ToString(p) == text) return p;
  }
  return std::nullopt;
}

std::optional<TagSource> ParseTagSource(const std::string& text) {
  for (TagSource s : {TagSource::kDatasetField, TagSource::kParsedDescription, TagSource::kCaptureMetadata,
                      TagSource::kUserLabelFile, TagSource::kInferred}) {
    if (ToString(s) == text) return s;
  }
  return std::nullopt;
}

// A key of a manifest object, of the expected JSON type.
const nlohmann::json& Field(const nlohmann::json& object, const char* key, nlohmann::json::value_t type,
                            const std::string& where) {
  const auto it = object.find(key);
  const bool number = type == nlohmann::json::value_t::number_float;
  if (it == object.end() || (number ? !it->is_number() : it->type() != type)) {
    throw InputError(where + ": no " + key + " of the expected type; expected the manifest `vo-bench convert` writes");
  }
  return *it;
}

// A count (frames, pixels): a whole number 0..max, never a float cast.
std::size_t Count(const nlohmann::json& object, const char* key, std::uint64_t max, const std::string& where) {
  const nlohmann::json& value = Field(object, key, nlohmann::json::value_t::number_unsigned, where);
  const std::uint64_t n = value.get<std::uint64_t>();
  if (n > max) {
    throw InputError(where + "." + key + ": " + std::to_string(n) + "; expected at most " + std::to_string(max));
  }
  return static_cast<std::size_t>(n);
}

// An intrinsic (fx, fy, cx, cy; 0 when absent) by the finite-number rule.
double Intrinsic(const nlohmann::json& camera, const char* key, const std::string& where) {
  if (!camera.contains(key)) return 0.0;
  const double value = Field(camera, key, nlohmann::json::value_t::number_float, where).get<double>();
  const std::string why = FiniteRuleViolation(value, kMaxAbsPositionM, "px, the bound on calibration numbers");
  if (!why.empty()) throw InputError(where + "." + key + ": " + why);
  return value;
}

// The manifest is bounded by the frames it lists (a stamp and an image name
// each); 1 GiB is ~10 million frames.
constexpr std::uint64_t kMaxManifestBytes = std::uint64_t{1} << 30;
constexpr std::uint64_t kMaxFrames = std::uint64_t{1} << 32;
constexpr std::uint64_t kMaxImageSide = std::numeric_limits<std::int32_t>::max();

// Parses the manifest's JSON type errors (a string where a number belongs)
// into InputErrors naming the manifest: nlohmann's own exceptions would
// reach the user as an internal error.
template <typename Read>
auto NamingManifest(const fs::path& manifest, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest.string() + ": " + e.what() + "; expected the manifest `vo-bench convert` writes");
  }
}

std::vector<ConditionTag> ParseTags(const nlohmann::json& entry, const std::string& where) {
  std::vector<ConditionTag> tags;
  for (const nlohmann::json& t : Field(entry, "tags", nlohmann::json::value_t::array, where)) {
    if (!t.is_object()) throw InputError(where + ".tags: an entry is not an object");
    ConditionTag tag;
    tag.key = Field(t, "key", nlohmann::json::value_t::string, where + ".tags").get<std::string>();
    tag.value = Field(t, "value", nlohmann::json::value_t::string, where + ".tags").get<std::string>();
    const std::string source = t.value("source", "dataset_field");
    const std::optional<TagSource> parsed = ParseTagSource(source);
    if (!parsed) throw InputError(where + ".tags: source '" + source + "' is not a tag source");
    tag.source = *parsed;
    tag.evidence = t.value("evidence", "");
    tags.push_back(std::move(tag));
  }
  return tags;
}

}  // namespace

PlainLoader::PlainLoader(const fs::path& root, const LoaderOptions& options)
    : root_(root), manifest_path_(root / kPlainManifest) {
  if (!options.empty()) throw InputError("plain loader: unknown option '" + options.begin()->first + "'; it takes none");
  const std::string text = ReadWithinMemory(manifest_path_.string(), [&] {
    return ReadWholeFile(manifest_path_, kMaxManifestBytes, "the manifest `vo-bench convert` writes");
  });
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(WithoutUtf8Bom(text));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(manifest_path_.string() + ": not valid JSON (" + e.what() + ")");
  }
  const std::string where = manifest_path_.string();
  NamingManifest(manifest_path_, [&] {
    if (!manifest.is_object() || manifest.value("format", "") != kPlainFormat) {
      throw InputError(where + ": \"format\" is not \"" + kPlainFormat + "\"; expected a `vo-bench convert` output folder");
    }
    const int version = manifest.value("format_version", 0);
    if (version < 1 || version > kPlainFormatVersion) {
      throw InputError(where + ": format_version " + std::to_string(version) + "; this vo-bench reads up to " +
                       std::to_string(kPlainFormatVersion));
    }
    dataset_ = Field(manifest, "dataset", nlohmann::json::value_t::string, where).get<std::string>();
    sequences_ = Field(manifest, "sequences", nlohmann::json::value_t::array, where);
    // The images are links into the dataset it was converted from; that
    // folder is the second root their targets must resolve into, when it is
    // a dataset of the kind the manifest names (so a hostile manifest cannot
    // make "/" or /etc a root).
    if (manifest.contains("source_root") && manifest["source_root"].is_string()) {
      const fs::path source = manifest["source_root"].get<std::string>();
      const LoaderRegistration* source_loader = FindLoader(dataset_);
      if (source.is_absolute() && source_loader != nullptr && source_loader->name != name() &&
          source_loader->detect(source)) {
        source_root_ = source;
      } else {
        source_note_ = "; the manifest's source_root '" + source.string() + "' is not a " + dataset_ +
                       " dataset, so no image link may lead out of the layout";
      }
    }
  });
}

const nlohmann::json& PlainLoader::Entry(const std::string& id) const {
  for (const nlohmann::json& entry : sequences_) {
    if (entry.is_object() && entry.contains("id") && entry["id"].is_string() && entry["id"].get<std::string>() == id) {
      return entry;
    }
  }
  throw InputError(manifest_path_.string() + ": no sequence '" + id + "'");
}

std::vector<SequenceInfo> PlainLoader::ListSequences() const {
  return NamingManifest(manifest_path_, [&] { return ListSequencesUnchecked(); });
}

std::vector<SequenceInfo> PlainLoader::ListSequencesUnchecked() const {
  std::vector<SequenceInfo> infos;
  for (std::size_t i = 0; i < sequences_.size(); ++i) {
    const nlohmann::json& entry = sequences_[i];
    const std::string where = manifest_path_.string() + ": sequences[" + std::to_string(i) + "]";
    if (!entry.is_object()) throw InputError(where + ": not an object");
    SequenceInfo info;
    info.id = Field(entry, "id", nlohmann::json::value_t::string, where).get<std::string>();
    info.split = entry.value("split", "");
    info.frames = Count(entry, "frames", kMaxFrames, where);
    info.has_gt = entry.value("has_gt", false);
    info.tags = ParseTags(entry, where);
    infos.push_back(std::move(info));
  }
  return infos;
}

Sequence PlainLoader::LoadSequence(const std::string& id) const {
  return NamingManifest(manifest_path_, [&] { return LoadSequenceUnchecked(id); });
}

fs::path PlainLoader::ImageLink(const std::string& image_dir, const nlohmann::json& name, const std::string& where) const {
  const std::string file = name.get<std::string>();
  if (file.empty() || file == "." || file == ".." || file.find('/') != std::string::npos ||
      file.find('\0') != std::string::npos) {
    throw InputError(where + ": image file '" + file + "'; expected a file name inside " + image_dir);
  }
  const fs::path link = root_ / image_dir / file;
  // A link of the layout resolves into the source dataset (or the layout);
  // anywhere else is refused like any path outside a dataset root.
  if (!source_root_.empty()) {
    if (const std::optional<fs::path> target = ResolvedInside(source_root_, link)) return *target;
  }
  try {
    return RequireInsideRoot(root_, link);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what() +
                     (source_root_.empty() ? source_note_ : " or the converted dataset " + source_root_.string()));
  }
}

Sequence PlainLoader::LoadSequenceUnchecked(const std::string& id) const {
  const nlohmann::json& entry = Entry(id);
  const std::string where = manifest_path_.string() + ": sequence " + id;
  Sequence seq;
  seq.dataset = dataset_;
  seq.id = id;
  seq.split = entry.value("split", "");
  seq.tags = ParseTags(entry, where);
  if (entry.contains("metadata") && entry["metadata"].is_object()) seq.metadata = entry["metadata"];
  seq.metadata["plain_layout"] = root_.string();

  const nlohmann::json& camera = Field(entry, "camera", nlohmann::json::value_t::object, where);
  seq.camera.width = camera.contains("width") ? static_cast<int>(Count(camera, "width", kMaxImageSide, where + ".camera")) : 0;
  seq.camera.height = camera.contains("height") ? static_cast<int>(Count(camera, "height", kMaxImageSide, where + ".camera")) : 0;
  seq.camera.fx = Intrinsic(camera, "fx", where + ".camera");
  seq.camera.fy = Intrinsic(camera, "fy", where + ".camera");
  seq.camera.cx = Intrinsic(camera, "cx", where + ".camera");
  seq.camera.cy = Intrinsic(camera, "cy", where + ".camera");
  const std::optional<CameraProvenance> provenance = ParseProvenance(camera.value("provenance", "unknown"));
  if (!provenance) throw InputError(where + ".camera.provenance: not calibrated, estimated or unknown");
  seq.camera.provenance = *provenance;

  const nlohmann::json& t_ns = Field(entry, "t_ns", nlohmann::json::value_t::array, where);
  const std::size_t frames = Count(entry, "frames", kMaxFrames, where);
  if (t_ns.size() != frames) {
    throw InputError(where + ": " + std::to_string(t_ns.size()) + " t_ns values for " + std::to_string(frames) +
                     " frames; expected one per frame");
  }
  const nlohmann::json images = entry.value("image_files", nlohmann::json::array());
  const nlohmann::json& files = Field(entry, "files", nlohmann::json::value_t::object, where);
  const std::string image_dir = files.contains("images") && files["images"].is_string() ? files["images"].get<std::string>() : "";
  if (!image_dir.empty()) ResolveInsideRoot(root_, image_dir, where + " (files.images)");
  for (std::size_t i = 0; i < frames; ++i) {
    Frame frame;
    frame.index = static_cast<std::int64_t>(i);
    const bool in_range = t_ns[i].is_number_integer() &&
                          (!t_ns[i].is_number_unsigned() ||
                           t_ns[i].get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()));
    if (!in_range) throw InputError(where + ": t_ns[" + std::to_string(i) + "] is not an integer of int64 nanoseconds");
    frame.t_ns = t_ns[i].get<std::int64_t>();
    frame.source_time = std::to_string(frame.t_ns);
    if (!image_dir.empty() && i < images.size() && images[i].is_string()) {
      frame.image_path = ImageLink(image_dir, images[i], where + ": image_files[" + std::to_string(i) + "]").string();
    }
    seq.frames.push_back(std::move(frame));
  }

  if (files.contains("poses") && files["poses"].is_string()) {
    const fs::path poses_file = ResolveInsideRoot(root_, files["poses"].get<std::string>(), where + " (files.poses)");
    const Trajectory poses = ReadTrajectory(poses_file, TrajectoryFormat::kKitti);
    if (poses.has_frame_ids()) {
      for (std::size_t k = 0; k < poses.size(); ++k) {
        const std::int64_t f = poses.frame_ids[k];
        if (f < 0 || static_cast<std::size_t>(f) >= seq.frames.size()) {
          throw InputError(poses_file.string() + ":" + std::to_string(k + 1) + ": frame " + std::to_string(f) +
                           " is not one of the sequence's " + std::to_string(seq.frames.size()) + " frames");
        }
        seq.frames[static_cast<std::size_t>(f)].T_world_cam = poses.poses[k];
      }
    } else {
      if (poses.size() != seq.frames.size()) {
        throw InputError(poses_file.string() + ": " + std::to_string(poses.size()) + " poses for " +
                         std::to_string(seq.frames.size()) + " frames; expected one per frame (12 columns) or a "
                         "frame index first (13)");
      }
      for (std::size_t k = 0; k < poses.size(); ++k) seq.frames[k].T_world_cam = poses.poses[k];
    }
    seq.has_gt = poses.size() > 0;
  }
  if (seq.frames.empty()) {
    seq.metadata[kNoFramesKey] = "the conversion wrote no frames for it" +
                                 (seq.metadata.contains(kNoFramesKey) && seq.metadata[kNoFramesKey].is_string()
                                      ? " (source: " + seq.metadata[kNoFramesKey].get<std::string>() + ")"
                                      : std::string());
  }
  return seq;
}

bool DetectPlain(const fs::path& root) {
  // The format key is written near the start; read a little, not the whole manifest.
  return FileHeadOrEmpty(root / kPlainManifest, 4096).find(std::string("\"") + kPlainFormat + "\"") !=
         std::string::npos;
}

LoaderRegistration PlainRegistration() {
  return {"plain", "the plain layout `vo-bench convert` writes: manifest.json, poses/, times/, intrinsics/, images/",
          DetectPlain,
          [](const fs::path& root, const LoaderOptions& options) -> std::unique_ptr<DatasetLoader> {
            return std::make_unique<PlainLoader>(root, options);
          }};
}

}  // namespace vo
