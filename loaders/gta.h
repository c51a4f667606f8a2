#pragma once

// GTA V captures in the vo-bench GTA capture format (registry name "gta";
// docs/gta-capture-format.md): <root>/dataset.json lists the clips, one
// sequence per clip folder <root>/clips/<clip_id>/.
//
// Sequence: id = clip_id, split from clip.json (default "test"), t_ns = the
// clip time column (source_time keeps it as written), image = the frame's
// image resolved inside the root, T_world_cam from GtaCameraToWorld (GTA
// world frame, OpenCV camera axes; not re-based), camera from the vertical
// FOV with provenance calibrated (the game FOV is exact; a frame whose FOV
// differs from the first frame's carries its own camera). Tags weather,
// time_of_day, road, terrain, lens, lighting, location from clip.json with
// source kCaptureMetadata (evidence "clip.json tags.<key>"). Metadata: game
// weather, game clock, capture tool, rotation order, rate.
//
// No options; unknown option keys are rejected.

#include <filesystem>
#include <string>
#include <vector>

#include "loaders/loader.h"

namespace vo {

class GtaLoader : public DatasetLoader {
 public:
  GtaLoader(const std::filesystem::path& root, const LoaderOptions& options);
  std::string name() const override { return "gta"; }
  const std::filesystem::path& root() const override { return root_; }
  // Reads every clip.json (not the frame tables).
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

 private:
  std::filesystem::path root_;
  std::vector<std::string> clip_ids_;
};

// True when <root>/dataset.json exists and names the format "vo-gta-capture".
bool DetectGta(const std::filesystem::path& root);
std::unique_ptr<DatasetLoader> OpenGta(const std::filesystem::path& root, const LoaderOptions& options);

}  // namespace vo
