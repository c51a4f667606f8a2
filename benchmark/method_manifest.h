#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "benchmark/backend.h"
#include "metrics/axes.h"

namespace vo {

// One small JSON file per method (`methods/<name>.json`), found by
// `--method NAME` in the repository's methods folder and in user folders
// (VO_BENCH_METHODS_PATH, colon-separated, searched first).
//
//   {"name": "classical", "kind": "builtin", "builtin": "classical",
//    "translation": "up-to-scale", "intrinsics": "gt", "images": "decoded",
//    "options": {...}, "timeouts": {"frame_s": 30, "sequence_s": 3600}}
//
// kind: builtin | shared_library ("library": path) | process ("command":
// [argv...]) | predictions ("predictions": folder of trajectory files).
// Relative paths are relative to the manifest's folder. `requires` lists
// environment variables that must name existing paths before any work starts.
// How a method is run (`kind`).
enum class MethodKind {
  kBuiltin,        // compiled in ("builtin": oracle, classical, classical-metric)
  kSharedLibrary,  // a C ABI plugin ("library": path)
  kProcess,        // an external process speaking line-delimited JSON ("command": [argv...])
  kPredictions,    // trajectory files produced elsewhere ("predictions": folder)
};
std::string ToString(MethodKind kind);  // builtin, shared_library, process, predictions
std::optional<MethodKind> ParseMethodKind(std::string_view text);

// What the method needs to be told about the camera (`intrinsics`).
enum class IntrinsicsNeed {
  kGroundTruth,  // gt: the dataset's calibration
  kEstimated,    // estimated: the method estimates its own
  kNone,         // none: the method does without
};
std::string ToString(IntrinsicsNeed need);  // gt, estimated, none
std::optional<IntrinsicsNeed> ParseIntrinsicsNeed(std::string_view text);

// How frames reach the method (`images`). decoded: the runner decodes each
// image (off the critical path, in a prefetch thread) and hands the pixels
// over; paths: the method reads the files itself or needs no pixels (the
// oracle), so nothing is decoded.
enum class ImageDelivery { kDecoded, kPaths };
std::string ToString(ImageDelivery delivery);  // decoded, paths
std::optional<ImageDelivery> ParseImageDelivery(std::string_view text);

// What a method's own trajectory files (kind predictions, or --predictions)
// hold beyond what the file format says: "axes" (rdf, ned, flu, enu; the
// poses are converted to rdf when read) and "stamps" (seconds: the dataset's
// clock; frame_index: the first column counts frames, as DPVO's KITTI script
// writes it).
enum class PredictionStamps { kSeconds, kFrameIndex };
std::string ToString(PredictionStamps stamps);  // seconds, frame_index
std::optional<PredictionStamps> ParsePredictionStamps(std::string_view text);

struct MethodManifest {
  std::filesystem::path file;
  std::string name;
  MethodKind kind = MethodKind::kBuiltin;
  std::string builtin;
  std::string library;
  std::vector<std::string> command;
  std::string predictions;
  TranslationScale translation = TranslationScale::kMetric;
  IntrinsicsNeed intrinsics = IntrinsicsNeed::kGroundTruth;
  // Default: paths for process backends, decoded otherwise.
  ImageDelivery images = ImageDelivery::kDecoded;
  // "colour": true: the method was trained on colour images (XVO/ZeroVO on
  // KITTI image_2), so a loader with colour and grey cameras serves colour
  // unless --loader-option names a camera (DatasetLoader::PreferColour).
  bool colour = false;
  Axes prediction_axes = Axes::kRdf;
  PredictionStamps prediction_stamps = PredictionStamps::kSeconds;
  nlohmann::json options = nlohmann::json::object();
  double frame_timeout_s = 60;
  double sequence_timeout_s = 6 * 3600;
  std::vector<std::pair<std::string, std::string>> requires_env;  // variable, what it must point to
  std::string description;
};

// Parses and checks a manifest; throws InputError naming the file and field.
MethodManifest ReadMethodManifest(const std::filesystem::path& file);

// Folders searched for manifests, in order.
std::vector<std::filesystem::path> MethodSearchPath();
// Throws InputError listing the searched folders when no manifest has the name.
MethodManifest FindMethodManifest(const std::string& name);
std::vector<MethodManifest> ListMethodManifests();

// Replaces ${VAR} in manifest strings by the environment's value; throws
// InputError saying exactly which variable is missing and what it is for.
std::string ExpandEnvironment(const std::string& text, const MethodManifest& manifest);

}  // namespace vo
