#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "metrics/pose.h"
#include "metrics/trajectory.h"

namespace vo {

// The axis conventions trajectory files come in. Each names what the x, y and
// z axes of a camera (body) frame point at, for a camera looking ahead; a
// file's world frame is its first body frame or a frame with the same kind of
// axes (a local level frame), so one convention describes both.
//   kRdf: x right, y down, z forward: the OpenCV camera frame, vo-bench's own
//         (KITTI poses files, the process protocol, DPVO, DROID-SLAM, XVO).
//   kNed: x forward (north), y right (east), z down: TartanAir and TartanVO.
//   kFlu: x forward, y left, z up: ROS REP 103 body frames (base_link).
//   kEnu: x right (east), y forward (north), z up: ROS REP 103 local world frames.
enum class Axes { kRdf, kNed, kFlu, kEnu };

std::string ToString(Axes axes);  // "rdf", "ned", "flu", "enu"
// Case-insensitive inverse of ToString; std::nullopt for any other name.
std::optional<Axes> ParseAxes(std::string_view name);
// "rdf, ned, flu or enu", for error messages.
std::string AxesNames();
// ParseAxes of a value the user gave for `option`: OptionError "OPTION NAME:
// unknown axes; expected rdf, ned, flu or enu; did you mean ...".
Axes AxesOption(const std::string& name, const std::string& option);

// C with v_to = C v_from for the coordinates of one vector in the two
// conventions. A signed permutation with det +1 (every pair of conventions
// differs by a proper rotation), so C^-1 = C^T and applying it is exact.
Eigen::Matrix3d AxesChange(Axes from, Axes to);

// The same motion written in `to` axes: P' = C P C^T, i.e. both the body frame
// and the world frame change axes (R' = C R C^T, t' = C t). Changing only one
// side would leave positions up to a fixed rotation, which an SE(3) alignment
// hides, but relative motions (t_err, r_err, RPE) would still be expressed in
// the wrong body axes.
Rigid3d ChangeAxes(const Rigid3d& pose, Axes from, Axes to);
// Every pose; stamps and frame ids are kept.
Trajectory ChangeAxes(const Trajectory& trajectory, Axes from, Axes to);

// The body axis a trajectory mostly moves along (0 x, 1 y, 2 z): the axis
// holding at least half of the summed |components| of its relative
// translations, each in the body frame it starts from (a car's camera moves
// along its forward axis whatever the scale). nullopt when no axis holds half,
// or the trajectory hardly moves (summed steps below 1e-9).
std::optional<int> DominantMotionAxis(const Trajectory& trajectory);

// A one-line warning when the estimate moves mostly along another body axis
// than the ground truth (both in camera axes, after the conversion of their
// files; `estimate_axes` is the convention the estimate's file was read in):
// what a file in other axes looks like (TartanVO's NED files read as camera
// axes move along x, KITTI's ground truth along z). Names the axes and the
// conventions under which they would agree; "" when they agree or either has
// no dominant axis.
std::string AxesMismatchWarning(const Trajectory& gt, const Trajectory& estimate, Axes estimate_axes);

}  // namespace vo
