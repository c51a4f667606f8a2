// libFuzzer target for the KITTI calibration and raw-drive parsers (odometry
// calib.txt, raw calib_*.txt, OXTS packets, raw timestamps): any bytes must
// give a parse or an InputError, never a crash, a hang or a sanitizer report.
#include <cstdint>
#include <string>

#include "loaders/calib_parsers.h"
#include "loaders/kitti_raw.h"
#include "tests/fuzz/scratch_file.h"
#include "util/input_error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path file = vo::fuzz::ScratchDir() / "calib.txt";
  if (!vo::fuzz::WriteScratch(file, vo::fuzz::AsText(data, size))) return 0;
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
  try {
    vo::ReadOxtsPacket(file);
  } catch (const vo::InputError&) {
  }
  vo::ParseKittiRawTimestamp(vo::fuzz::AsText(data, size));
  return 0;
}
