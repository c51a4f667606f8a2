// libFuzzer target for the GTA capture format: the first input byte picks
// dataset.json, clip.json or frames.csv of a minimal valid dataset, the rest
// replaces that file; then the dataset manifest, the clip and the validator
// run over it. Any input must give a clip (whose positions keep the
// physical bound), validation issues, or an InputError.
#include <cstdint>
#include <string>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/validator.h"
#include "tests/fuzz/scratch_file.h"
#include "util/finite_number.h"
#include "util/input_error.h"

namespace {

const char* const kDataset = R"({"format": "vo-gta-capture", "version": 1, "name": "fuzz", "clips": ["c0"]})";
const char* const kClip =
    R"({"format": "vo-gta-capture", "version": 1, "clip_id": "c0", "split": "test", "rate_hz": 10.0,)"
    R"( "duration_s": 0.2, "num_frames": 2, "width": 16, "height": 16, "rotation_order": 2,)"
    R"( "game_weather": "CLEAR", "game_clock_start": "12:00:00", "capture_tool": "fuzz", "tags": {"weather": "clear"}})";
const char* const kFrames =
    "frame_idx,t_ns,game_time,image,cam_x_m,cam_y_m,cam_z_m,cam_pitch_deg,cam_roll_deg,cam_yaw_deg,fov_v_deg,"
    "veh_speed_mps,veh_state\n"
    "0,0,12:00:00,images/000000.jpg,0,0,1.5,0,0,0,50,0,driving\n"
    "1,100000000,12:00:00,images/000001.jpg,1,0,1.5,0,0,0,50,10,driving\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  namespace fs = std::filesystem;
  static const fs::path root = vo::fuzz::ScratchDir() / "gta";
  static const fs::path clip = root / "clips" / "c0";
  fs::create_directories(clip / "images");
  const std::string_view input = vo::fuzz::AsText(data + 1, size - 1);
  const int chosen = data[0] % 3;
  if (!vo::fuzz::WriteScratch(root / "dataset.json", chosen == 0 ? input : kDataset) ||
      !vo::fuzz::WriteScratch(clip / "clip.json", chosen == 1 ? input : kClip) ||
      !vo::fuzz::WriteScratch(clip / "frames.csv", chosen == 2 ? input : kFrames)) {
    return 0;
  }
  try {
    vo::ReadGtaDatasetManifest(root);
  } catch (const vo::InputError&) {
  }
  try {
    const vo::GtaClip read = vo::ReadGtaClip(clip);
    for (const vo::GtaFrame& frame : read.frames) {
      for (int k = 0; k < 3; ++k) {
        if (!vo::IsFiniteWithin(frame.position_m[k], vo::kMaxAbsPositionM)) __builtin_trap();
      }
    }
  } catch (const vo::InputError&) {
  }
  vo::ValidateGtaDataset(root);  // never throws for bad data
  return 0;
}
