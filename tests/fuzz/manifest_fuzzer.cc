// libFuzzer target for method manifests (methods/*.json and the user's own):
// any bytes must give a manifest or an InputError naming the file.
#include <cstdint>
#include <string>

#include "benchmark/method_manifest.h"
#include "tests/fuzz/scratch_file.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = vo::fuzz::ScratchDir() / "method.json";
  if (!vo::fuzz::WriteScratch(file, vo::fuzz::AsText(data, size))) return 0;
  try {
    const vo::MethodManifest manifest = vo::ReadMethodManifest(file);
    if (!(manifest.frame_timeout_s > 0) || !(manifest.sequence_timeout_s > 0)) __builtin_trap();
  } catch (const vo::InputError&) {
  }
  return 0;
}
