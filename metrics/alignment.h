#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "metrics/pose.h"
#include "metrics/trajectory.h"

namespace vo {

// How the estimate is brought onto the ground truth before scoring. The
// alignment is always applied to the estimate, never to GT. Every mode but
// kNone uses GT and so makes a result privileged.
enum class Alignment { kNone, kScale, kPerFrameScale, kSe3, kSim3 };

std::string ToString(Alignment alignment);                  // none, scale, per-frame-scale, se3, sim3
std::optional<Alignment> ParseAlignment(const std::string& name);
bool IsPrivileged(Alignment alignment);

// Umeyama (1991): the similarity (or rigid transform when !with_scale) that
// minimises sum |dst_i - T src_i|^2. Points are columns. Throws InputError
// when fewer than 3 points or the source points are degenerate (collinear
// for rotation, a single point for scale).
Sim3d UmeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale);

// s = sum(p_E . p_G) / sum(p_E . p_E): the least-squares scale of the
// estimate positions onto GT positions (both re-based on frame 0).
double LeastSquaresScale(const Trajectory& gt, const Trajectory& est);

// Every relative translation of the estimate rescaled to the GT step length
// |t(G_(i-1)^-1 G_i)|, rotations kept; the result is re-chained from the
// estimate's first pose. A zero-length estimate step stays zero.
Trajectory PerFrameScaleAligned(const Trajectory& gt, const Trajectory& est);

struct AlignmentResult {
  Alignment mode = Alignment::kNone;
  Sim3d transform;  // for scale/se3/sim3: the similarity applied
  bool privileged = false;
};

// Aligns `est` onto `gt` in place (a million-pose estimate is not copied).
// gt and est must be the same length and already re-based on frame 0.
AlignmentResult AlignEstimate(const Trajectory& gt, Trajectory& est, Alignment mode);

Eigen::Matrix3Xd Positions(const Trajectory& trajectory);

}  // namespace vo
