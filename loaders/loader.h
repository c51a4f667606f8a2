#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "loaders/sequence.h"

namespace vo {

// Loader options, by name (camera=CAM_FRONT, keyframes_only=true, cache_dir=...).
// Each loader documents the keys it reads and rejects keys it does not know.
using LoaderOptions = std::map<std::string, std::string>;

// What listing a dataset gives without loading frames: cheap enough to run
// over every sequence of a dataset before choosing some.
struct SequenceInfo {
  std::string id;
  std::string split;
  std::size_t frames = 0;  // 0 when unknown without a full load
  bool has_gt = false;
  std::vector<ConditionTag> tags;
};

class DatasetLoader {
 public:
  virtual ~DatasetLoader() = default;
  virtual std::string name() const = 0;
  virtual const std::filesystem::path& root() const = 0;
  virtual std::vector<SequenceInfo> ListSequences() const = 0;
  // Throws InputError naming the file and field when the data is unusable.
  virtual Sequence LoadSequence(const std::string& id) const = 0;
  // The method wants colour images (manifest "colour": true). A loader whose
  // dataset has a grey and a colour camera serves the colour one from now on,
  // unless its options name a camera; where a sequence has no colour images
  // it serves grey and says why in metadata[kColourFallbackKey]. The default
  // ignores the wish (loaders of one camera; so far only KITTI odometry acts).
  virtual void PreferColour() {}
};

// Sequence::metadata key of the one-line reason a sequence is served in grey
// although colour was preferred; the runner prints it.
inline constexpr const char* kColourFallbackKey = "colour_fallback";

struct LoaderRegistration {
  std::string name;
  std::string description;
  // True when `root` has this dataset's layout (cheap: a few stat calls).
  std::function<bool(const std::filesystem::path& root)> detect;
  std::function<std::unique_ptr<DatasetLoader>(const std::filesystem::path& root, const LoaderOptions& options)> open;
};

// Every loader, in detection order. The one list lives in registry.cc.
const std::vector<LoaderRegistration>& LoaderRegistry();
const LoaderRegistration* FindLoader(const std::string& name);

// Opens `root` with the loader `name`, or the first whose detect() accepts
// the root when name is "auto". Throws InputError when none fits.
std::unique_ptr<DatasetLoader> OpenDataset(const std::filesystem::path& root, const std::string& name,
                                           const LoaderOptions& options);

// Where `vo-bench run --dataset X` and `vobench.open(X)` find a dataset: X
// itself when it is a folder (kind "auto"); for a registry name, the folder
// in the environment variable VO_BENCH_<NAME>_ROOT (kind = the name). `root`
// is empty when that variable is unset or empty, so that a caller with a
// default (the CLI's built-in GTA sample) can use it. Throws InputError
// "X: not a directory and not a dataset name ..." and "VAR=VALUE: not a
// directory".
struct DatasetLocation {
  std::filesystem::path root;
  std::string kind = "auto";
  std::string variable;  // VO_BENCH_<NAME>_ROOT for a name, else empty
};
DatasetLocation LocateDataset(const std::string& path_or_name);

// Sequence selection by split, id and condition tags (key=value). Empty
// fields select everything.
struct SequenceSelection {
  std::vector<std::string> splits;
  std::vector<std::string> ids;
  std::vector<std::pair<std::string, std::string>> tags;  // all must match
  bool Matches(const SequenceInfo& info) const;
};
std::vector<SequenceInfo> SelectSequences(const std::vector<SequenceInfo>& all, const SequenceSelection& selection);

}  // namespace vo
