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
  // The dataset the sequences belong to, for runs and reports: name(), but
  // the source dataset for a converted copy (the plain layout).
  virtual std::string dataset() const { return name(); }
  virtual const std::filesystem::path& root() const = 0;
  // The folder the frames' image files resolve into: root(), but the source
  // dataset for a converted copy, whose images are links into it (`convert`
  // names it in a new layout, so that a copy of a copy links into the source).
  virtual const std::filesystem::path& image_root() const { return root(); }
  virtual std::vector<SequenceInfo> ListSequences() const = 0;
  // Throws InputError naming the file and field when the data is unusable.
  // A sequence loaded without frames says why in metadata[kNoFramesKey].
  virtual Sequence LoadSequence(const std::string& id) const = 0;
  // The sequence as poses only (`convert --poses-only`): frames with t_ns and
  // T_world_cam and no image. A loader whose dataset keeps poses where the
  // images are absent overrides it (Argoverse 2: the camera's pose at every
  // ego pose of a log without the camera's images). Default: LoadSequence
  // with the image paths cleared.
  virtual Sequence LoadPoses(const std::string& id) const;
  // The method wants colour images (manifest "colour": true). A loader whose
  // dataset has a grey and a colour camera serves the colour one from now on,
  // unless its options name a camera; where a sequence has no colour images
  // it serves grey and says why in metadata[kColourFallbackKey]. The default
  // ignores the wish (loaders of one camera; so far only KITTI odometry acts).
  virtual void PreferColour() {}
};

// Sequence::metadata key of the one-line reason a sequence has no frames (no
// image folder for the camera, every image outside the poses' time span):
// `datasets info`, `convert`, `validate` and `run` print it.
inline constexpr const char* kNoFramesKey = "no_frames";
// That reason, or a generic one when the loader gave none; "" when the
// sequence has frames.
std::string NoFramesReason(const Sequence& sequence);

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
// the root when name is "auto". Throws InputError when none fits, with
// LayoutHint(root).
std::unique_ptr<DatasetLoader> OpenDataset(const std::filesystem::path& root, const std::string& name,
                                           const LoaderOptions& options);

// For a folder no loader detects: "; it is inside the argoverse2 dataset
// /data/av2/sensor: pass that folder ..." when a parent up to 3 levels up is
// a dataset (a split or log folder was given), "; its subfolder sensor holds
// a dataset ..." when a direct subfolder is one; "" otherwise.
std::string LayoutHint(const std::filesystem::path& path);

// Where `vo-bench run --dataset X` and `vobench.open(X)` find a dataset: X
// itself when it is a folder (kind "auto"); for a registry name, the folder
// in the environment variable VO_BENCH_<NAME>_ROOT (kind = the name). `root`
// is empty when that variable is unset or empty, so that a caller with a
// default (the CLI's built-in GTA sample) can use it. For an X that is
// neither, "OPTION X: not a directory and not a dataset name (kitti, ...)":
// an InputError (bad input, exit 1) when X looks like a path (has a '/'),
// else an OptionError with a did-you-mean (a usage error, exit 2). Throws
// InputError "VAR=VALUE: not a directory" for a variable naming no folder.
struct DatasetLocation {
  std::filesystem::path root;
  std::string kind = "auto";
  std::string variable;  // VO_BENCH_<NAME>_ROOT for a name, else empty
};
DatasetLocation LocateDataset(const std::string& path_or_name, const std::string& option);

// Sequence selection by split, id and condition tags (key=value). Empty
// fields select everything.
struct SequenceSelection {
  std::vector<std::string> splits;
  std::vector<std::string> ids;
  std::vector<std::pair<std::string, std::string>> tags;  // all must match
  bool Matches(const SequenceInfo& info) const;
};
std::vector<SequenceInfo> SelectSequences(const std::vector<SequenceInfo>& all, const SequenceSelection& selection);

// SelectSequences for a command the user typed a selection into: a
// selection that names something the dataset does not have, or selects
// nothing, is a usage error (OptionError, exit 2) before any work, never an
// empty run. The message names the option and the value and lists what
// exists: the closest sequence ids ("did you mean"), the splits, the values
// the tag key takes (or the tag keys). `dataset` names the dataset in it.
std::vector<SequenceInfo> SelectRequiredSequences(const std::vector<SequenceInfo>& all,
                                                  const SequenceSelection& selection, const std::string& dataset);

}  // namespace vo
