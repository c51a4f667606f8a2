// libFuzzer target for the KITTI calibration parsers (odometry calib.txt and
// raw calib_*.txt): any bytes must give a parse or an InputError, never a
// crash, a hang or a sanitizer report.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "loaders/calib_parsers.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The parsers read files: one scratch file per fuzzing process.
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("vo_bench_calib_fuzz_" + std::to_string(getpid()) + ".txt");
  {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (f == nullptr) return 0;
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    vo::ReadKittiOdometryCalib(file);
  } catch (const vo::InputError&) {
  }
  try {
    vo::ReadKittiRawCamToCam(file);
  } catch (const vo::InputError&) {
  }
  try {
    vo::ReadKittiRawRigid(file);
  } catch (const vo::InputError&) {
  }
  return 0;
}
