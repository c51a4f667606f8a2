#pragma once

#include <cstdint>
#include <vector>

#include "metrics/pose.h"

namespace vo {

// A sequence of camera-to-world poses. `t_ns` (int64 nanoseconds) and
// `frame_ids` are optional: either empty or one entry per pose. Files in the
// 13-column KITTI form carry frame ids; TUM and EuRoC files carry stamps.
struct Trajectory {
  std::vector<Rigid3d> poses;
  std::vector<std::int64_t> t_ns;
  std::vector<std::int64_t> frame_ids;

  std::size_t size() const { return poses.size(); }
  bool empty() const { return poses.empty(); }
  bool has_stamps() const { return !t_ns.empty(); }
  bool has_frame_ids() const { return !frame_ids.empty(); }
};

// P_i := P_0^-1 P_i for every pose, so the first pose is the identity. Both GT
// and estimate are re-based before any metric (ZeroVO, KITTI devkit practice).
Trajectory RebasedOnFirstFrame(const Trajectory& trajectory);

// T_i = P_(i-1)^-1 P_i for i = 1..N-1 (N-1 relative poses).
std::vector<Rigid3d> RelativePoses(const Trajectory& trajectory);

// P_0 = I, P_i = P_(i-1) T_i: the trajectory a backend's relative poses make.
Trajectory ChainRelativePoses(const std::vector<Rigid3d>& relative_poses);

// d_0 = 0, d_i = d_(i-1) + |p_i - p_(i-1)|: cumulative path length in metres.
std::vector<double> PathDistances(const Trajectory& trajectory);

// Keeps the poses (and their stamps / ids) at the given indices, in order.
Trajectory SelectPoses(const Trajectory& trajectory, const std::vector<std::size_t>& indices);

}  // namespace vo
