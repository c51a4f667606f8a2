// libFuzzer target for the nuScenes loader's binary index: any bytes given as
// the index must be refused with an InputError, or read (directory, then
// every block and its frames) within the bounds the header states.
#include <cstdint>
#include <string>

#include "loaders/nuscenes_index.h"
#include "tests/fuzz/scratch_file.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ni = vo::nuscenes_index;
  static const std::filesystem::path file = vo::fuzz::ScratchDir() / "index.bin";
  if (!vo::fuzz::WriteScratch(file, vo::fuzz::AsText(data, size))) return 0;
  try {
    const ni::Directory directory = ni::ReadDirectory(file);
    for (const ni::Block& block : directory.blocks) {
      try {
        const ni::DecodedBlock decoded =
            ni::DecodeFrames(ni::ReadBlock(file, block), block.frames, directory.calibs.size(), file.string());
        if (decoded.frames.size() != block.frames) __builtin_trap();
        for (const ni::Frame& frame : decoded.frames) {
          if (frame.calib >= directory.calibs.size()) __builtin_trap();
        }
      } catch (const vo::InputError&) {
      }
    }
  } catch (const vo::InputError&) {
  }
  return 0;
}
