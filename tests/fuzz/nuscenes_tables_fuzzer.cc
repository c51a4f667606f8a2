// libFuzzer target for the nuScenes JSON tables: the first input byte picks
// one of the seven tables of a minimal valid set, the rest replaces it; the
// loader then builds its index from the tables and loads every scene. Any
// input must give sequences or an InputError naming a file; anything else
// (a crash, a sanitizer report, another exception) is a finding.
#include <cstdint>
#include <string>

#include "loaders/nuscenes.h"
#include "tests/support/minimal_nuscenes.h"
#include "tests/fuzz/scratch_file.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace fs = std::filesystem;
  static const fs::path root = vo::fuzz::ScratchDir() / "nuscenes";
  static const fs::path tables = root / "v1.0-mini";
  static const fs::path cache = vo::fuzz::ScratchDir() / "nuscenes_cache";
  static const auto minimal = vo::testing::MinimalNuScenesTables();
  fs::create_directories(tables);
  fs::create_directories(cache);
  const std::size_t chosen = data[0] % minimal.size();
  for (std::size_t i = 0; i < minimal.size(); ++i) {
    const std::string_view content = i == chosen ? vo::fuzz::AsText(data + 1, size - 1) : minimal[i].second;
    if (!vo::fuzz::WriteScratch(tables / minimal[i].first, content)) return 0;
  }
  try {
    const vo::NuScenesLoader loader(root, {{"cache_dir", cache.string()}, {"rebuild_index", "true"}});
    for (const vo::SequenceInfo& info : loader.ListSequences()) {
      const vo::Sequence sequence = loader.LoadSequence(info.id);
      for (const vo::Frame& frame : sequence.frames) {
        if (!frame.T_world_cam || !frame.T_world_cam->translation.allFinite()) __builtin_trap();
      }
    }
  } catch (const vo::InputError&) {
  }
  return 0;
}
