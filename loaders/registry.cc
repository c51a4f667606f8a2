#include "loaders/loader.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <set>

#include "loaders/argoverse2.h"
#include "loaders/gta.h"
#include "loaders/kitti_odometry.h"
#include "loaders/kitti_raw.h"
#include "loaders/nuscenes.h"
#include "loaders/plain.h"
#include "loaders/youtube.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo {

Sequence DatasetLoader::LoadPoses(const std::string& id) const {
  Sequence sequence = LoadSequence(id);
  for (Frame& frame : sequence.frames) frame.image_path.clear();
  return sequence;
}

std::string NoFramesReason(const Sequence& sequence) {
  if (!sequence.frames.empty()) return "";
  const auto it = sequence.metadata.find(kNoFramesKey);
  if (it != sequence.metadata.end() && it->is_string()) return it->get<std::string>();
  return "the " + (sequence.dataset.empty() ? std::string("dataset's") : sequence.dataset) + " loader found no frame for it";
}

const std::vector<LoaderRegistration>& LoaderRegistry() {
  // One line per loader, in detection order (most specific layout first).
  static const std::vector<LoaderRegistration> registry = {
      KittiOdometryRegistration(),
      KittiRawRegistration(),
      {"nuscenes", "nuScenes / Lyft L5 JSON tables (v1.0-trainval, v1.0-test, v1.0-mini)", DetectNuScenes, OpenNuScenes},
      {"argoverse2", "Argoverse 2 sensor logs: <split>/<log>/*.feather, sensors/", DetectArgoverse2, OpenArgoverse2},
      {"gta", "GTA V captures (vo-gta-capture): dataset.json, clips/<id>/clip.json, frames.csv", DetectGta, OpenGta},
      PlainRegistration(),
      YouTubeRegistration(),  // last: its layout is only a list file
  };
  return registry;
}

const LoaderRegistration* FindLoader(const std::string& name) {
  for (const LoaderRegistration& registration : LoaderRegistry()) {
    if (registration.name == name) return &registration;
  }
  return nullptr;
}

std::unique_ptr<DatasetLoader> OpenDataset(const std::filesystem::path& root, const std::string& name,
                                           const LoaderOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_directory(root, ec)) {
    throw InputError(root.string() + ": not a directory; expected a dataset root");
  }
  if (name != "auto") {
    const LoaderRegistration* registration = FindLoader(name);
    if (registration == nullptr) {
      std::vector<std::string> known;
      for (const LoaderRegistration& r : LoaderRegistry()) known.push_back(r.name);
      throw OptionError("--kind", name, "unknown dataset kind; " + ExpectedNames(name, known));
    }
    return registration->open(root, options);
  }
  for (const LoaderRegistration& registration : LoaderRegistry()) {
    if (registration.detect(root)) return registration.open(root, options);
  }
  throw InputError(root.string() + ": no known dataset layout found (tried every loader in `vo-bench datasets list`)" +
                   LayoutHint(root));
}

std::string LayoutHint(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto detected = [](const fs::path& dir) -> const LoaderRegistration* {
    for (const LoaderRegistration& registration : LoaderRegistry()) {
      if (registration.detect(dir)) return &registration;
    }
    return nullptr;
  };
  // Inside a dataset (a split, log or sequence folder): the nearest parent.
  fs::path dir = fs::absolute(path, ec).lexically_normal();
  if (!dir.has_filename()) dir = dir.parent_path();  // a trailing separator
  fs::path parent = dir;
  for (int up = 1; up <= 3 && parent.has_parent_path() && parent.parent_path() != parent; ++up) {
    parent = parent.parent_path();
    if (const LoaderRegistration* r = detected(parent)) {
      return "; it is inside the " + r->name + " dataset " + parent.string() + ": pass that folder (`vo-bench datasets info " +
             parent.string() + "` lists its sequences; --sequence selects one)";
    }
  }
  // Above a dataset (the download folder holding it): a subfolder.
  std::size_t looked = 0;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end && looked < 64; it.increment(ec), ++looked) {
    if (!it->is_directory(ec)) continue;
    if (const LoaderRegistration* r = detected(it->path())) {
      return "; its subfolder " + it->path().filename().string() + " holds a dataset (" + r->name + "): pass " +
             it->path().string();
    }
  }
  return "";
}

DatasetLocation LocateDataset(const std::string& path_or_name, const std::string& option) {
  DatasetLocation location;
  std::error_code ec;
  if (std::filesystem::is_directory(path_or_name, ec)) {
    location.root = path_or_name;
    return location;
  }
  if (FindLoader(path_or_name) == nullptr) {
    std::vector<std::string> names;
    for (const LoaderRegistration& r : LoaderRegistry()) names.push_back(r.name);
    const std::string message = "not a directory and not a dataset name (" + JoinAlternatives(names) + ")";
    // A path that is not there is bad input; a name that is not one, a usage error.
    if (path_or_name.find('/') != std::string::npos) throw InputError(option + " " + path_or_name + ": " + message);
    const std::string hint = DidYouMean(path_or_name, names);
    throw OptionError(option, path_or_name, message + (hint.empty() ? "" : "; " + hint));
  }
  location.kind = path_or_name;
  location.variable = "VO_BENCH_" + path_or_name + "_ROOT";
  for (char& c : location.variable) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  const char* root = std::getenv(location.variable.c_str());
  if (root == nullptr || *root == '\0') return location;
  if (!std::filesystem::is_directory(root, ec)) throw InputError(location.variable + "=" + root + ": not a directory");
  location.root = root;
  return location;
}

bool SequenceSelection::Matches(const SequenceInfo& info) const {
  if (!splits.empty() && std::find(splits.begin(), splits.end(), info.split) == splits.end()) return false;
  if (!ids.empty() && std::find(ids.begin(), ids.end(), info.id) == ids.end()) return false;
  for (const auto& wanted : tags) {
    const bool found = std::any_of(info.tags.begin(), info.tags.end(), [&](const ConditionTag& t) {
      return t.key == wanted.first && t.value == wanted.second;
    });
    if (!found) return false;
  }
  return true;
}

std::vector<SequenceInfo> SelectSequences(const std::vector<SequenceInfo>& all, const SequenceSelection& selection) {
  std::vector<SequenceInfo> selected;
  for (const SequenceInfo& info : all) {
    if (selection.Matches(info)) selected.push_back(info);
  }
  return selected;
}

namespace {

template <typename Container>
std::vector<std::string> Listed(const Container& values, std::size_t max) {
  std::vector<std::string> out;
  for (const std::string& v : values) {
    if (out.size() == max) {
      out.push_back("... (" + std::to_string(values.size()) + " in all)");
      break;
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace

std::vector<SequenceInfo> SelectRequiredSequences(const std::vector<SequenceInfo>& all,
                                                  const SequenceSelection& selection, const std::string& dataset) {
  if (all.empty()) throw InputError(dataset + ": the dataset lists no sequence; expected at least one to work on");
  std::vector<std::string> ids;
  std::set<std::string> splits;
  std::map<std::string, std::set<std::string>> tag_values;
  for (const SequenceInfo& info : all) {
    ids.push_back(info.id);
    splits.insert(info.split);
    for (const ConditionTag& t : info.tags) tag_values[t.key].insert(t.value);
  }
  for (const std::string& id : selection.ids) {
    if (std::find(ids.begin(), ids.end(), id) != ids.end()) continue;
    const std::vector<std::string> close = ClosestNames(id, ids);
    std::string message = "no such sequence in " + dataset + " (" + std::to_string(ids.size()) + " sequences";
    message += close.empty() ? ": " + JoinAlternatives(Listed(ids, 8)) + ")" : "); " + DidYouMean(id, ids);
    throw OptionError("--sequence", id, message);
  }
  for (const std::string& split : selection.splits) {
    if (splits.count(split) > 0) continue;
    const std::vector<std::string> known(splits.begin(), splits.end());
    std::string message = "no sequence of that split in " + dataset + "; splits: " + JoinAlternatives(known, "and");
    if (const std::string hint = DidYouMean(split, known); !hint.empty()) message += "; " + hint;
    throw OptionError("--split", split, message);
  }
  for (const auto& [key, value] : selection.tags) {
    const auto it = tag_values.find(key);
    if (it == tag_values.end()) {
      std::vector<std::string> keys;
      for (const auto& [k, values] : tag_values) keys.push_back(k);
      std::string message = "no sequence of " + dataset + " has the tag " + key + "; " +
                            (keys.empty() ? std::string("its sequences carry no tags")
                                          : "tags: " + JoinAlternatives(keys, "and"));
      if (const std::string hint = DidYouMean(key, keys); !hint.empty()) message += "; " + hint;
      throw OptionError("--tag", key + "=" + value, message);
    }
    if (it->second.count(value) > 0) continue;
    const std::vector<std::string> known(it->second.begin(), it->second.end());
    std::string message = "no sequence of " + dataset + " has " + key + "=" + value + "; " + key + " takes " +
                          JoinAlternatives(Listed(known, 12));
    if (const std::string hint = DidYouMean(value, known); !hint.empty()) message += "; " + hint;
    throw OptionError("--tag", key + "=" + value, message);
  }
  std::vector<SequenceInfo> selected = SelectSequences(all, selection);
  if (selected.empty()) {
    // Each part exists, but no sequence has all of them.
    std::string parts;
    for (const std::string& s : selection.splits) parts += (parts.empty() ? "" : " ") + std::string("--split ") + s;
    for (const std::string& s : selection.ids) parts += (parts.empty() ? "" : " ") + std::string("--sequence ") + s;
    for (const auto& [k, v] : selection.tags) parts += (parts.empty() ? "" : " ") + std::string("--tag ") + k + "=" + v;
    throw OptionError(parts, "", "no sequence of " + dataset + " matches all of these; each matches some alone");
  }
  return selected;
}

}  // namespace vo
