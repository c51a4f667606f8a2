#pragma once

// The plain layout `vo-bench convert` writes (registry name "plain"), read
// back so that a converted dataset is a dataset every command reads:
//   <root>/manifest.json                  {"format": "vo-bench-plain", "format_version": 1,
//                                           "dataset": source loader, "poses_only": bool,
//                                           "sequences": [{id, name, split, frames, has_gt,
//                                           poses_form, camera, tags, metadata, files,
//                                           image_files, t_ns}]}
//   <root>/poses/<name>.txt               KITTI 3x4 T_world_cam, OpenCV camera axes, re-based on
//                                         frame 0: 12 columns (every frame has a pose) or 13 with
//                                         the frame's position first (some lack one)
//   <root>/times/<name>.txt               seconds since the first frame (t_ns in the manifest is exact)
//   <root>/intrinsics/<name>.txt          fx fy cx cy width height
//   <root>/images/<name>/<NNNNNN>.<ext>   links to the source images (absent with --poses-only)
// The manifest is the index: frames, stamps, camera, tags (with their
// sources) and metadata come from it; poses from the poses file; image
// paths are images/<name>/<image_files[i]> (null: the frame has none).
// The image links point into the converted dataset (`source_root` in the
// manifest, used only when it is a dataset of the kind "dataset" names); a
// link that resolves anywhere else, outside the layout too, is refused as
// every path outside a dataset root is (util/input_file.h).
// Sequence::dataset and DatasetLoader::dataset() are the source dataset
// (a run on a converted KITTI copy is a KITTI run); name() is "plain".

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders/loader.h"

namespace vo {

inline constexpr const char* kPlainFormat = "vo-bench-plain";
inline constexpr int kPlainFormatVersion = 1;
inline constexpr const char* kPlainManifest = "manifest.json";

class PlainLoader : public DatasetLoader {
 public:
  // Reads and checks the manifest; throws InputError naming the file and key.
  PlainLoader(const std::filesystem::path& root, const LoaderOptions& options);

  std::string name() const override { return "plain"; }
  std::string dataset() const override { return dataset_; }
  const std::filesystem::path& root() const override { return root_; }
  // The dataset the image links lead into (empty when there is none).
  const std::filesystem::path& source_root() const { return source_root_; }
  const std::filesystem::path& image_root() const override { return source_root_.empty() ? root_ : source_root_; }
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

 private:
  const nlohmann::json& Entry(const std::string& id) const;
  std::vector<SequenceInfo> ListSequencesUnchecked() const;
  Sequence LoadSequenceUnchecked(const std::string& id) const;
  // The resolved target of images/<dir>/<name>: inside the source dataset
  // (the manifest's source_root) or the layout, else InputError.
  std::filesystem::path ImageLink(const std::string& image_dir, const nlohmann::json& name,
                                  const std::string& where) const;

  std::filesystem::path root_;
  std::filesystem::path manifest_path_;
  std::filesystem::path source_root_;  // empty: the manifest names no usable source dataset
  std::string source_note_;            // why, for the messages
  std::string dataset_;
  nlohmann::json sequences_;
};

bool DetectPlain(const std::filesystem::path& root);
LoaderRegistration PlainRegistration();

}  // namespace vo
