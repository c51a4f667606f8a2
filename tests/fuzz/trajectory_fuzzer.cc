// libFuzzer target for the trajectory readers (KITTI 12/13 columns, TUM,
// EuRoC, each forced and auto-detected) and KITTI times.txt: any bytes must
// give a trajectory that keeps the readers' promises (finite poses within the
// physical bound, one stamp or frame id per pose, strictly increasing) or an
// InputError; anything else is a finding.
#include <cmath>
#include <cstdint>
#include <string>

#include "metrics/trajectory_io.h"
#include "tests/fuzz/scratch_file.h"
#include "util/finite_number.h"
#include "util/input_error.h"

namespace {

void CheckPromises(const vo::Trajectory& t) {
  for (std::size_t i = 0; i < t.size(); ++i) {
    const vo::Rigid3d& pose = t.poses[i];
    if (!pose.rotation.allFinite()) __builtin_trap();
    for (int k = 0; k < 3; ++k) {
      if (!vo::IsFiniteWithin(pose.translation[k], vo::kMaxAbsPositionM)) __builtin_trap();
    }
  }
  if (t.has_stamps() && t.t_ns.size() != t.size()) __builtin_trap();
  for (std::size_t i = 1; i < t.t_ns.size(); ++i) {
    if (t.t_ns[i] <= t.t_ns[i - 1]) __builtin_trap();
  }
  if (t.has_frame_ids() && t.frame_ids.size() != t.size()) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The extension decides EuRoC on auto: both are tried.
  static const std::filesystem::path txt = vo::fuzz::ScratchDir() / "trajectory.txt";
  static const std::filesystem::path csv = vo::fuzz::ScratchDir() / "trajectory.csv";
  const std::string_view bytes = vo::fuzz::AsText(data, size);
  if (!vo::fuzz::WriteScratch(txt, bytes) || !vo::fuzz::WriteScratch(csv, bytes)) return 0;
  for (const vo::TrajectoryFormat format : {vo::TrajectoryFormat::kAuto, vo::TrajectoryFormat::kKitti,
                                            vo::TrajectoryFormat::kTum, vo::TrajectoryFormat::kEuroc}) {
    for (const vo::DuplicateStamps duplicates : {vo::DuplicateStamps::kError, vo::DuplicateStamps::kKeepFirst}) {
      vo::TrajectoryReadOptions options;
      options.format = format;
      options.duplicate_stamps = duplicates;
      for (const auto* path : {&txt, &csv}) {
        try {
          CheckPromises(vo::ReadTrajectory(*path, options));
        } catch (const vo::InputError&) {
        }
      }
    }
  }
  try {
    const std::vector<std::int64_t> times = vo::ReadKittiTimes(txt);
    for (std::size_t i = 1; i < times.size(); ++i) {
      if (times[i] <= times[i - 1]) __builtin_trap();
    }
  } catch (const vo::InputError&) {
  }
  vo::ParseSecondsToNanoseconds(bytes.substr(0, 64));
  return 0;
}
