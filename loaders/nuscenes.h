#pragma once

// nuScenes (and the Lyft L5 tables, which share its schema): one Sequence per
// scene for one camera channel.
//
// Layout: <root>/<version>/{scene,sample,sample_data,ego_pose,calibrated_sensor,
// sensor,log}.json, version v1.0-trainval, v1.0-test or v1.0-mini (first found,
// in that order; option version=NAME picks a subfolder), or the tables
// directly in <root>. Image paths (sample_data.filename) are relative to
// <root> and must stay inside it. map.json and the annotation tables are
// never opened.
//
// Options:
//   camera=CAM_FRONT        channel of the sequences (any camera channel of sensor.json)
//   keyframes_only=false    true: only the 2 Hz keyframes (samples/), else keyframes + sweeps (~12 Hz)
//   version=NAME            tables subfolder of <root>
//   cache_dir=DIR           where the binary index goes (default: the user's cache folder)
//   index_beside_data=false true: write the index into <tables>/ (a shared dataset, built once
//                           for every user); the user's cache folder when that is not writable
//   rebuild_index=false     true: ignore an existing index and rebuild it
//
// Frames of a scene are its camera's sample_data rows sorted by timestamp
// (ties keep file order) rather than the prev/next chain: the two agree on
// complete tables, and sorting also works on subsets whose chains point at
// rows that are not there (the Lyft sample tables). A sample_data row belongs
// to the scene of its sample (sample_data.sample_token -> sample.scene_token).
//
// Pose: T_world_cam = ego_pose(ego_pose_token) * calibrated_sensor(calibrated_sensor_token),
// quaternions w,x,y,z. t_ns = timestamp (µs) * 1000, exact on the decimal text,
// which is kept in Frame::source_time. Camera: calibrated_sensor.camera_intrinsic
// and sample_data width/height, provenance calibrated.
//
// Tags: location (log.location, dataset field); time_of_day (night/day) and
// weather (rain / wet_after_rain / clear) from
// scene.description by the rules of loaders/condition_phrases.h.
// Split: the ZeroVO paper's (train on singapore-onenorth, test on the other
// three): "zerovo_train", "zerovo_test", or "other" for any other location.
//
// The first open builds a binary index (loaders/nuscenes_index.h) and writes
// it to cache_dir, else $XDG_CACHE_HOME/vo-bench (or ~/.cache/vo-bench),
// under a name derived from the tables' absolute path: opening a dataset
// never writes into its folder (with index_beside_data=true it goes to
// <tables>/.vo_bench_index.bin first). Without cache_dir an index found at
// <tables>/.vo_bench_index.bin is read too. Later opens read only the
// index's directory, and LoadSequence reads one block. The index records
// each table's size and mtime; a changed table, or an index that fails any
// check, is rebuilt (into the cache folder). Nowhere writable: in memory.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "loaders/loader.h"
#include "loaders/nuscenes_index.h"

namespace vo {

class NuScenesLoader : public DatasetLoader {
 public:
  // Where the index of this open came from.
  enum class IndexOrigin { kBuilt, kCache };

  NuScenesLoader(const std::filesystem::path& root, const LoaderOptions& options);

  std::string name() const override { return "nuscenes"; }
  const std::filesystem::path& root() const override { return root_; }
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

  IndexOrigin index_origin() const { return index_origin_; }
  // The index file in use; empty when it could not be written anywhere (the
  // index is then held in memory).
  const std::filesystem::path& index_path() const { return index_path_; }
  // Why a cache file was not used (rebuilt or not written), for logs.
  const std::string& index_note() const { return index_note_; }
  const std::filesystem::path& tables_dir() const { return tables_dir_; }
  const std::vector<std::string>& channels() const { return directory_.channels; }

 private:
  void BuildIndex();
  const nuscenes_index::Block* FindBlock(std::size_t scene) const;
  std::vector<ConditionTag> SceneTags(const nuscenes_index::Scene& scene) const;

  std::filesystem::path root_;
  std::filesystem::path tables_dir_;
  std::string camera_ = "CAM_FRONT";
  std::uint32_t channel_ = 0;
  bool keyframes_only_ = false;
  std::filesystem::path cache_dir_;
  bool index_beside_data_ = false;
  bool rebuild_index_ = false;

  nuscenes_index::Directory directory_;
  std::vector<std::string> memory_blocks_;  // only when no index file could be written
  std::filesystem::path index_path_;
  IndexOrigin index_origin_ = IndexOrigin::kBuilt;
  std::string index_note_;
  std::vector<std::string> ids_;                       // per scene: its name, or name_token when names repeat
  std::vector<const nuscenes_index::Block*> blocks_;  // per scene: its block for channel_, or null
};

// The tables folder for `root` and `options` (see the layout above), or an
// empty path when there is none.
std::filesystem::path NuScenesTablesDir(const std::filesystem::path& root, const LoaderOptions& options);

// "zerovo_train" for singapore-onenorth, "zerovo_test" for boston-seaport,
// singapore-queenstown and singapore-hollandvillage, else "other".
std::string ZeroVoSplit(const std::string& location);

// Exact microseconds-to-nanoseconds conversion of a JSON number's text
// ("1532402927612460", "1556675185903083.2"); throws InputError naming
// `origin` for anything else.
std::int64_t MicrosecondsTextToNanoseconds(std::string_view text, const std::string& origin);

bool DetectNuScenes(const std::filesystem::path& root);
std::unique_ptr<DatasetLoader> OpenNuScenes(const std::filesystem::path& root, const LoaderOptions& options);

}  // namespace vo
