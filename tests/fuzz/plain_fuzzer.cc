// libFuzzer target for the plain layout `vo-bench convert` writes: the input
// replaces manifest.json of a small layout (one sequence, a poses file, an
// image link into a source folder beside it, one to /etc/passwd); then the loader lists and loads
// every sequence. Any input must give sequences whose stamps are int64, whose
// intrinsics keep the finite-number rule and whose image paths resolve inside
// the layout or the source dataset the loader accepted, or an InputError.
#include <cstdint>
#include <string>

#include "loaders/plain.h"
#include "tests/fuzz/scratch_file.h"
#include "util/finite_number.h"
#include "util/input_error.h"
#include "util/input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fs = std::filesystem;
  static const fs::path source = vo::fuzz::ScratchDir() / "source";
  static const fs::path root = vo::fuzz::ScratchDir() / "plain";
  static const bool ready = [] {
    fs::create_directories(source);
    fs::create_directories(root / "poses");
    fs::create_directories(root / "images" / "s0");
    std::error_code ec;
    fs::create_symlink(source / "0.png", root / "images" / "s0" / "000000.png", ec);
    fs::create_symlink("/etc/passwd", root / "images" / "s0" / "000001.png", ec);
    return vo::fuzz::WriteScratch(source / "0.png", "png") &&
           vo::fuzz::WriteScratch(root / "poses" / "s0.txt",
                                  "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 1\n");
  }();
  if (!ready || !vo::fuzz::WriteScratch(root / vo::kPlainManifest, vo::fuzz::AsText(data, size))) return 0;
  try {
    const vo::PlainLoader loader(root, {});
    for (const vo::SequenceInfo& info : loader.ListSequences()) {
      const vo::Sequence s = loader.LoadSequence(info.id);
      for (const double v : {s.camera.fx, s.camera.fy, s.camera.cx, s.camera.cy}) {
        if (!vo::IsFiniteWithin(v, vo::kMaxAbsPositionM)) __builtin_trap();
      }
      if (s.camera.width < 0 || s.camera.height < 0) __builtin_trap();
      for (const vo::Frame& f : s.frames) {
        if (f.image_path.empty()) continue;
        const bool in_source = !loader.source_root().empty() && vo::ResolvedInside(loader.source_root(), f.image_path);
        if (!in_source && !vo::ResolvedInside(root, f.image_path)) __builtin_trap();
      }
    }
  } catch (const vo::InputError&) {
  }
  return 0;
}
