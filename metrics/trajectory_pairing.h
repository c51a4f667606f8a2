#pragma once

#include <cstdint>
#include <string>

#include "metrics/trajectory.h"

namespace vo {

struct PairingOptions {
  // Timestamp association tolerance. evo defaults to 0.01 s, the TUM tools to
  // 0.02 s; the value used is always reported.
  std::int64_t max_time_difference_ns = 10'000'000;
  std::int64_t estimate_time_offset_ns = 0;
};

enum class PairingMethod { kRows, kFrameIds, kTimestamps };
std::string ToString(PairingMethod method);  // rows, frame_ids, timestamps

// GT and estimate reduced to their matched poses, row i of one being row i of
// the other. The GT keeps the frame ids of the pairs (if any) so that
// segment starts fall on frame ids that are multiples of the step.
struct TrajectoryPair {
  Trajectory gt;
  Trajectory est;
  PairingMethod method = PairingMethod::kRows;
  std::size_t gt_poses = 0;
  std::size_t est_poses = 0;
  std::int64_t largest_gap_ns = 0;
  std::size_t matched() const { return gt.size(); }
};

// Stamps on both sides: one-to-one nearest timestamps within the tolerance.
// Frame ids on either side (13-column KITTI): equal frame ids, a file
// without ids counting its rows. Neither: rows, and the lengths must agree.
// Throws InputError naming both files when nothing or too little matches.
TrajectoryPair PairTrajectories(const Trajectory& gt, const Trajectory& est, const PairingOptions& options,
                                const std::string& gt_name, const std::string& est_name);
// The same; row-paired trajectories are moved into the pair instead of copied
// (a million poses are 96 MB each).
TrajectoryPair PairTrajectories(Trajectory&& gt, Trajectory&& est, const PairingOptions& options,
                                const std::string& gt_name, const std::string& est_name);

}  // namespace vo
