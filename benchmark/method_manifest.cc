#include "benchmark/method_manifest.h"

#include <algorithm>
#include <cstdlib>
#include <set>

#include "util/finite_number.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/input_file.h"

#ifndef VO_BENCH_METHODS_DIR
#define VO_BENCH_METHODS_DIR "methods"
#endif

namespace vo {
namespace {

namespace fs = std::filesystem;

std::string RequireString(const nlohmann::json& j, const char* key, const fs::path& file) {
  if (!j.contains(key) || !j[key].is_string() || j[key].get<std::string>().empty()) {
    throw InputError(file.string() + ": field '" + key + "' missing or not a non-empty string");
  }
  return j[key].get<std::string>();
}

std::string OptionalString(const nlohmann::json& j, const char* key, const fs::path& file, const std::string& fallback) {
  if (!j.contains(key)) return fallback;
  if (!j[key].is_string()) throw InputError(file.string() + ": field '" + key + "' must be a string");
  return j[key].get<std::string>();
}

// A manifest field's value as its enum; an error naming the field, the value
// and the accepted values otherwise.
template <typename Enum>
Enum ParseEnum(std::optional<Enum> (*parse)(std::string_view), const std::string& value, const char* field,
               const char* expected, const fs::path& file) {
  if (const std::optional<Enum> parsed = parse(value)) return *parsed;
  throw InputError(file.string() + ": field '" + field + "' is '" + value + "'; expected " + expected);
}

}  // namespace

std::string ToString(MethodKind kind) {
  switch (kind) {
    case MethodKind::kBuiltin: return "builtin";
    case MethodKind::kSharedLibrary: return "shared_library";
    case MethodKind::kProcess: return "process";
    case MethodKind::kPredictions: return "predictions";
  }
  return "builtin";
}

std::optional<MethodKind> ParseMethodKind(std::string_view text) {
  for (MethodKind k : {MethodKind::kBuiltin, MethodKind::kSharedLibrary, MethodKind::kProcess, MethodKind::kPredictions}) {
    if (text == ToString(k)) return k;
  }
  return std::nullopt;
}

std::string ToString(IntrinsicsNeed need) {
  switch (need) {
    case IntrinsicsNeed::kGroundTruth: return "gt";
    case IntrinsicsNeed::kEstimated: return "estimated";
    case IntrinsicsNeed::kNone: return "none";
  }
  return "gt";
}

std::optional<IntrinsicsNeed> ParseIntrinsicsNeed(std::string_view text) {
  for (IntrinsicsNeed n : {IntrinsicsNeed::kGroundTruth, IntrinsicsNeed::kEstimated, IntrinsicsNeed::kNone}) {
    if (text == ToString(n)) return n;
  }
  return std::nullopt;
}

std::string ToString(ImageDelivery delivery) { return delivery == ImageDelivery::kDecoded ? "decoded" : "paths"; }

std::optional<ImageDelivery> ParseImageDelivery(std::string_view text) {
  if (text == "decoded") return ImageDelivery::kDecoded;
  if (text == "paths") return ImageDelivery::kPaths;
  return std::nullopt;
}

std::string ToString(PredictionStamps stamps) {
  return stamps == PredictionStamps::kFrameIndex ? "frame_index" : "seconds";
}

std::optional<PredictionStamps> ParsePredictionStamps(std::string_view text) {
  if (text == "seconds") return PredictionStamps::kSeconds;
  if (text == "frame_index") return PredictionStamps::kFrameIndex;
  return std::nullopt;
}

MethodManifest ReadMethodManifest(const fs::path& file) {
  // Manifests are a few hundred bytes; 1 MiB is generous.
  const std::string text = ReadWholeFile(file, std::uint64_t{1} << 20, "a method manifest (JSON)");
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(file.string() + ": not a JSON object; expected a method manifest");
  static const std::set<std::string> known = {"name",       "kind",       "builtin",    "library",     "command",
                                              "predictions", "translation", "intrinsics", "options",    "timeouts",
                                              "requires",   "description", "images",     "colour",      "axes",
                                              "stamps"};
  for (const auto& [key, value] : j.items()) {
    if (known.count(key) == 0) throw InputError(file.string() + ": unknown field '" + key + "'");
  }
  MethodManifest m;
  m.file = fs::absolute(file);
  m.name = RequireString(j, "name", file);
  const std::string kind = RequireString(j, "kind", file);
  m.kind = ParseEnum(ParseMethodKind, kind, "kind", "builtin, shared_library, process or predictions", file);
  m.description = OptionalString(j, "description", file, "");
  m.translation = ParseEnum(ParseTranslationScale, OptionalString(j, "translation", file, "metric"), "translation",
                            "metric or up-to-scale", file);
  m.intrinsics = ParseEnum(ParseIntrinsicsNeed, OptionalString(j, "intrinsics", file, "gt"), "intrinsics",
                           "gt, estimated or none", file);
  m.images = ParseEnum(ParseImageDelivery,
                       OptionalString(j, "images", file, m.kind == MethodKind::kProcess ? "paths" : "decoded"),
                       "images", "decoded or paths", file);
  if (j.contains("colour")) {
    if (!j["colour"].is_boolean()) throw InputError(file.string() + ": field 'colour' must be true or false");
    m.colour = j["colour"].get<bool>();
  }
  m.prediction_axes = ParseEnum(ParseAxes, OptionalString(j, "axes", file, "rdf"), "axes",
                                "rdf, ned, flu or enu (the axes of the method's trajectory files)", file);
  m.prediction_stamps =
      ParseEnum(ParsePredictionStamps, OptionalString(j, "stamps", file, "seconds"), "stamps",
                "seconds or frame_index (what the first column of stamped trajectory files counts)", file);
  switch (m.kind) {
    case MethodKind::kBuiltin:
      m.builtin = RequireString(j, "builtin", file);
      break;
    case MethodKind::kSharedLibrary:
      m.library = RequireString(j, "library", file);
      break;
    case MethodKind::kProcess:
      if (!j.contains("command") || !j["command"].is_array() || j["command"].empty()) {
        throw InputError(file.string() + ": field 'command' must be a non-empty list of arguments (no shell)");
      }
      for (const auto& arg : j["command"]) {
        if (!arg.is_string()) throw InputError(file.string() + ": field 'command' must hold only strings");
        m.command.push_back(arg.get<std::string>());
      }
      break;
    case MethodKind::kPredictions:
      m.predictions = OptionalString(j, "predictions", file, "");
      break;
  }
  if (j.contains("options")) {
    if (!j["options"].is_object()) throw InputError(file.string() + ": field 'options' must be an object");
    m.options = j["options"];
  }
  if (j.contains("timeouts")) {
    const nlohmann::json& t = j["timeouts"];
    if (!t.is_object()) throw InputError(file.string() + ": field 'timeouts' must be an object");
    for (const auto& [key, value] : t.items()) {
      if (key != "frame_s" && key != "sequence_s") {
        throw InputError(file.string() + ": unknown field 'timeouts." + key + "'; expected frame_s or sequence_s");
      }
      if (!value.is_number()) throw InputError(file.string() + ": field 'timeouts." + key + "' must be a number of seconds");
    }
    if (t.contains("frame_s")) m.frame_timeout_s = t["frame_s"].get<double>();
    if (t.contains("sequence_s")) m.sequence_timeout_s = t["sequence_s"].get<double>();
    // At most a year: the backends turn timeouts into int64 milliseconds,
    // which a 1e308 would overflow.
    constexpr double kMaxTimeoutS = 365.0 * 24 * 3600;
    if (!(m.frame_timeout_s > 0) || !(m.sequence_timeout_s > 0) || !(m.frame_timeout_s <= kMaxTimeoutS) ||
        !(m.sequence_timeout_s <= kMaxTimeoutS)) {
      throw InputError(file.string() + ": timeouts " + NumberText(m.frame_timeout_s) + " s (frame_s), " +
                       NumberText(m.sequence_timeout_s) + " s (sequence_s); expected positive seconds, at most " +
                       NumberText(kMaxTimeoutS) + " (a year)");
    }
  }
  if (j.contains("requires")) {
    if (!j["requires"].is_object()) {
      throw InputError(file.string() + ": field 'requires' must map environment variables to descriptions");
    }
    for (const auto& [var, what] : j["requires"].items()) {
      if (!what.is_string()) throw InputError(file.string() + ": field 'requires." + var + "' must be a description string");
      m.requires_env.emplace_back(var, what.get<std::string>());
    }
  }
  return m;
}

std::vector<fs::path> MethodSearchPath() {
  std::vector<fs::path> dirs;
  if (const char* env = std::getenv("VO_BENCH_METHODS_PATH"); env != nullptr) {
    std::string s(env);
    std::size_t start = 0;
    while (start <= s.size()) {
      const std::size_t end = s.find(':', start);
      const std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
      if (!part.empty()) dirs.emplace_back(part);
      if (end == std::string::npos) break;
      start = end + 1;
    }
  }
  dirs.emplace_back(VO_BENCH_METHODS_DIR);
  return dirs;
}

MethodManifest FindMethodManifest(const std::string& name) {
  if (name.find('/') != std::string::npos && fs::is_regular_file(name)) return ReadMethodManifest(name);
  std::string searched;
  std::vector<std::string> known;  // manifest names (file stems), for the suggestion
  for (const fs::path& dir : MethodSearchPath()) {
    const fs::path file = dir / (name + ".json");
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) return ReadMethodManifest(file);
    searched += (searched.empty() ? "" : ", ") + dir.string();
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (entry.path().extension() == ".json") known.push_back(entry.path().stem().string());
    }
  }
  std::sort(known.begin(), known.end());
  const std::string hint = DidYouMean(name, known);
  throw OptionError("--method", name, "no manifest " + name + ".json in " + searched +
                                          (hint.empty() ? "" : "; " + hint) +
                                          " (add a folder with VO_BENCH_METHODS_PATH; `vo-bench methods` lists what is there)");
}

std::vector<MethodManifest> ListMethodManifests() {
  std::vector<MethodManifest> out;
  std::set<std::string> seen;
  for (const fs::path& dir : MethodSearchPath()) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      MethodManifest m = ReadMethodManifest(f);
      if (seen.insert(m.name).second) out.push_back(std::move(m));
    }
  }
  return out;
}

std::string ExpandEnvironment(const std::string& text, const MethodManifest& manifest) {
  std::string out;
  std::size_t i = 0;
  while (i < text.size()) {
    const std::size_t open = text.find("${", i);
    if (open == std::string::npos) {
      out += text.substr(i);
      break;
    }
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) throw InputError(manifest.file.string() + ": unclosed ${ in '" + text + "'");
    out += text.substr(i, open - i);
    const std::string var = text.substr(open + 2, close - open - 2);
    const char* value = std::getenv(var.c_str());
    if (value == nullptr || *value == '\0') {
      std::string what = "a value";
      for (const auto& [name, description] : manifest.requires_env) {
        if (name == var) what = description;
      }
      throw InputError("method " + manifest.name + " needs " + var + " (" + what + "): set it, e.g. export " + var +
                       "=/path, or edit " + manifest.file.string());
    }
    out += value;
    i = close + 1;
  }
  return out;
}

}  // namespace vo
