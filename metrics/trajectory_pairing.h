#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "metrics/trajectory.h"

namespace vo {

struct PairingOptions {
  // Timestamp association tolerance. evo defaults to 0.01 s, the TUM tools to
  // 0.02 s; the value used is always reported.
  std::int64_t max_time_difference_ns = 10'000'000;
  std::int64_t estimate_time_offset_ns = 0;
  // Both stamped: pair every estimate pose with GT interpolated at its stamp
  // (slerp of the rotations, linear positions) between the two GT poses
  // around it, instead of with the nearest GT stamp. For an estimate at
  // another rate than GT. Estimate stamps outside GT's time span, or inside a
  // GT interval longer than max_interpolation_gap_ns, are not paired.
  bool interpolate_gt = false;
  // 0: twice the median GT step (the bound TUM's evaluate_rpe puts on nearest
  // GT stamps). The largest interval actually used is always reported.
  std::int64_t max_interpolation_gap_ns = 0;
  // Keep only the pairs whose stamp (GT's; the estimate's when only it has
  // stamps) lies in [t_start, t_end], in the files' own clock (as evo
  // --t_start/--t_end; evo crops GT before associating, vo-bench crops the
  // pairs, which differs only at the two ends).
  std::optional<std::int64_t> t_start_ns;
  std::optional<std::int64_t> t_end_ns;
};

enum class PairingMethod { kRows, kFrameIds, kTimestamps, kInterpolated };
std::string ToString(PairingMethod method);  // rows, frame_ids, timestamps, interpolated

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
  // kInterpolated: the longest GT interval an estimate stamp was interpolated
  // in, and the estimate poses left unpaired (outside GT or in a longer gap).
  std::int64_t largest_interpolation_gap_ns = 0;
  std::int64_t max_interpolation_gap_ns = 0;
  std::size_t not_interpolated = 0;
  std::size_t cropped = 0;  // pairs removed by t_start/t_end
  std::size_t matched() const { return gt.size(); }
};

// GT at `t_ns` (which lies in [t_a, t_b]): rotation slerp(q_a, q_b, s), position
// (1 - s) p_a + s p_b, s = (t - t_a) / (t_b - t_a).
Rigid3d InterpolatePose(const Rigid3d& a, std::int64_t t_a_ns, const Rigid3d& b, std::int64_t t_b_ns,
                        std::int64_t t_ns);

// Stamps on both sides: one-to-one nearest timestamps within the tolerance.
// Frame ids on either side (13-column KITTI): equal frame ids, a file
// without ids counting its rows. Neither: rows, and the lengths must agree.
// Throws InputError naming both files when nothing or too little matches,
// OptionError for a crop that keeps fewer than 2 pairs or needs stamps that
// the files lack, and for --interpolate-gt without stamps.
// By value: pairing by rows moves the trajectories instead of copying them.
TrajectoryPair PairTrajectories(Trajectory gt, Trajectory est, const PairingOptions& options,
                                const std::string& gt_name, const std::string& est_name);

}  // namespace vo
