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
// and estimate are re-based before any metric (ZeroVO, kitti-odom-eval
// practice). With the matrix inverse (the default, as kitti-odom-eval's
// np.linalg.inv) the first pose becomes I to rounding even when P_0 was
// printed in single precision; R_0^T would leave R_0^T R_0 - I (~1e-7) in it.
Trajectory RebasedOnFirstFrame(const Trajectory& trajectory, PoseInverse inverse = PoseInverse::kMatrix);
void RebaseOnFirstFrameInPlace(Trajectory& trajectory, PoseInverse inverse = PoseInverse::kMatrix);

// T_i = P_(i-1)^-1 P_i for i = 1..N-1 (N-1 relative poses).
std::vector<Rigid3d> RelativePoses(const Trajectory& trajectory);

// P_0 = I, P_i = P_(i-1) T_i: the trajectory a backend's relative poses make.
// Each T_i's rotation is first replaced by its nearest rotation
// (NearestRotation): a backend that answers in single precision gives
// rotations orthonormal to ~1e-7 only, and a product of thousands of them
// drifts away from SO(3) (on KITTI 00's 4541 ORB-SLAM2 steps the 1-frame RPE
// rotation would read 2.3 deg instead of 0.12).
Trajectory ChainRelativePoses(const std::vector<Rigid3d>& relative_poses);

// d_0 = 0, d_i = d_(i-1) + |p_i - p_(i-1)|: cumulative path length in metres.
std::vector<double> PathDistances(const Trajectory& trajectory);

// Keeps the poses (and their stamps / ids) at the given indices, in order.
Trajectory SelectPoses(const Trajectory& trajectory, const std::vector<std::size_t>& indices);

}  // namespace vo
