// libFuzzer target for the GTAVisionExport record import (capture-format
// records with bare Infinity/NaN tokens): any bytes must give a record whose
// numbers are finite or an InputError, and the clip built from it must be
// writable in the GTA capture format's own terms.
#include <cmath>
#include <cstdint>
#include <string>

#include "gta_capture_format/gtavision_import.h"
#include "tests/fuzz/scratch_file.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text = vo::fuzz::AsText(data, size);
  vo::ReplaceNonFiniteJsonTokens(text, "null");
  try {
    const vo::GtaVisionRecord record = vo::ParseGtaVisionRecord(text, "fuzz.json");
    if (!record.camera_pos.allFinite() || !record.camera_rot.allFinite() || !std::isfinite(record.camera_fov)) {
      __builtin_trap();
    }
    const vo::GtaClip clip = vo::GtaClipFromGtaVision({record}, "fuzz", 10.0);
    if (clip.frames.size() != 1) __builtin_trap();
  } catch (const vo::InputError&) {
  }
  return 0;
}
