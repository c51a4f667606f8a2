#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "metrics/pose.h"
#include "metrics/trajectory.h"

namespace vo {

// How the estimate is brought onto the ground truth before scoring. The
// alignment is always applied to the estimate, never to GT, and estimated
// from positions only (as every peer does). Every mode but kNone uses GT and
// so makes a result privileged. Peer names (docs/metrics.md has the table):
//  kScale        s = sum(p_E . p_G) / sum(p_E . p_E) on positions (kitti-odom-eval
//                "scale"); rotations kept.
//  kScale7Dof    the scale of the Umeyama similarity, applied alone
//                (kitti-odom-eval "scale_7dof", evo -s without -a).
//  kPerFrameScale every relative translation rescaled to the GT step length,
//                rotations kept (how the ZeroVO paper scores up-to-scale methods).
//  kSe3 / kSim3  Umeyama without / with scale (kitti-odom-eval 6dof / 7dof,
//                evo -a / -as, rpg se3 / sim3).
//  kPosYaw       4 DoF: a rotation about the vertical axis and a translation
//                (rpg and ov_eval "posyaw", for visual-inertial estimates whose
//                roll and pitch are observable).
enum class Alignment { kNone, kScale, kScale7Dof, kPerFrameScale, kSe3, kSim3, kPosYaw };

// none, scale, scale-7dof, per-frame-scale, se3, sim3, posyaw
std::string ToString(Alignment alignment);
// Those names in any case, '_' for '-', and the peers' aliases 6dof / se(3)
// (= se3) and 7dof / sim(3) (= sim3, kitti-odom-eval's names).
std::optional<Alignment> ParseAlignment(const std::string& name);
// The names of AllAlignments(), for messages and suggestions.
std::vector<std::string> AlignmentNames();
const std::vector<Alignment>& AllAlignments();
bool IsPrivileged(Alignment alignment);

struct AlignmentOptions {
  Alignment mode = Alignment::kNone;
  // Estimate the alignment on the first `frames` poses only (0: all), then
  // apply it to the whole estimate (evo --n_to_align, rpg align_num_frames).
  // With 1, se3 and posyaw use the closed-form single-pose solutions of rpg
  // and ov_eval (se3single, posyawsingle): the first estimated pose is
  // rotated (about the vertical axis only, for posyaw) and moved onto GT's.
  std::size_t frames = 0;
  // After the alignment, move the estimate so that its first pose equals GT's
  // (evo --align_origin: T = G_0 inverse(E_0) applied on the left). evo
  // refuses it together with -a; so does vo-bench (with se3, sim3, posyaw).
  bool origin = false;
  // posyaw: the vertical axis, 0 x, 1 y, 2 z. rpg and ov_eval use z (z-up
  // world frames); KITTI camera-frame poses have y pointing down: use 1.
  int yaw_axis = 2;
  // The inverse of E_0 in the origin alignment.
  PoseInverse inverse = PoseInverse::kMatrix;
};
// The mode's privilege, or the origin alignment's (it uses GT's first pose).
bool IsPrivileged(const AlignmentOptions& options);

// Umeyama (1991): the similarity (or rigid transform when !with_scale) that
// minimises sum |dst_i - T src_i|^2. Points are columns. Throws InputError
// when fewer than 3 points or the source points are degenerate (collinear
// for rotation, a single point for scale).
Sim3d UmeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale);

// The rotation about `axis` (unit vector) by the angle maximising
// trace(R C), i.e. sum dst_i . R src_i for C = sum src_i dst_i^T (centred
// points), and the translation that matches the means: the 4-DoF
// least-squares alignment. Throws InputError when the yaw is undetermined
// (every centred point on the axis).
Sim3d PositionYawAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, const Eigen::Vector3d& axis);

// s = sum(p_E . p_G) / sum(p_E . p_E): the least-squares scale of the
// estimate positions onto GT positions (both re-based on frame 0).
double LeastSquaresScale(const Trajectory& gt, const Trajectory& est);

// Every relative translation of the estimate rescaled to the GT step length
// |t(G_(i-1)^-1 G_i)|, composed along the estimate's own rotations: position
// p'_i = p'_(i-1) + (|g_i - g_(i-1)| / |p_i - p_(i-1)|) (p_i - p_(i-1)); the
// rotations are left exactly as the estimate gave them (re-chaining the
// rescaled relative poses instead multiplies rotations printed in single
// precision and drifts r_err: 0.2533 -> 0.1326 deg/100m on KITTI 00 ORB-SLAM2).
// A zero-length estimate step stays zero.
Trajectory PerFrameScaleAligned(const Trajectory& gt, const Trajectory& est);

struct AlignmentResult {
  Alignment mode = Alignment::kNone;
  Sim3d transform;  // the similarity applied (identity for none and per-frame-scale)
  bool privileged = false;
  std::size_t frames_used = 0;  // poses the alignment was estimated on
  bool origin = false;          // the origin alignment was applied (included in transform)
};

// Aligns `est` onto `gt` in place (a million-pose estimate is not copied).
// gt and est must be the same length. Throws OptionError (naming --align,
// --align-frames or --align-origin and the value) when the mode cannot be
// estimated from the poses given: too few, degenerate, incompatible options.
AlignmentResult AlignEstimate(const Trajectory& gt, Trajectory& est, const AlignmentOptions& options);
AlignmentResult AlignEstimate(const Trajectory& gt, Trajectory& est, Alignment mode);

Eigen::Matrix3Xd Positions(const Trajectory& trajectory);

}  // namespace vo
