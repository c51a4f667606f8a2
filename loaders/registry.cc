#include "loaders/loader.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "loaders/argoverse2.h"
#include "loaders/gta.h"
#include "loaders/kitti_odometry.h"
#include "loaders/kitti_raw.h"
#include "loaders/nuscenes.h"
#include "loaders/youtube.h"
#include "util/input_error.h"

namespace vo {

const std::vector<LoaderRegistration>& LoaderRegistry() {
  // One line per loader, in detection order (most specific layout first).
  static const std::vector<LoaderRegistration> registry = {
      KittiOdometryRegistration(),
      KittiRawRegistration(),
      {"nuscenes", "nuScenes / Lyft L5 JSON tables (v1.0-trainval, v1.0-test, v1.0-mini)", DetectNuScenes, OpenNuScenes},
      {"argoverse2", "Argoverse 2 sensor logs: <split>/<log>/*.feather, sensors/", DetectArgoverse2, OpenArgoverse2},
      {"gta", "GTA V captures (vo-gta-capture): dataset.json, clips/<id>/clip.json, frames.csv", DetectGta, OpenGta},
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
      std::string known;
      for (const LoaderRegistration& r : LoaderRegistry()) known += (known.empty() ? "" : ", ") + r.name;
      throw InputError("unknown dataset kind '" + name + "'; expected one of: " + known);
    }
    return registration->open(root, options);
  }
  for (const LoaderRegistration& registration : LoaderRegistry()) {
    if (registration.detect(root)) return registration.open(root, options);
  }
  throw InputError(root.string() + ": no known dataset layout found (tried every loader in `vo-bench datasets`)");
}

DatasetLocation LocateDataset(const std::string& path_or_name) {
  DatasetLocation location;
  std::error_code ec;
  if (std::filesystem::is_directory(path_or_name, ec)) {
    location.root = path_or_name;
    return location;
  }
  if (FindLoader(path_or_name) == nullptr) {
    throw InputError(path_or_name + ": not a directory and not a dataset name (`vo-bench datasets list`)");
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

}  // namespace vo
