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
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

 private:
  const nlohmann::json& Entry(const std::string& id) const;

  std::filesystem::path root_;
  std::filesystem::path manifest_path_;
  std::string dataset_;
  nlohmann::json sequences_;
};

bool DetectPlain(const std::filesystem::path& root);
LoaderRegistration PlainRegistration();

}  // namespace vo
