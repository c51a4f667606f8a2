#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/pose.h"
#include "metrics/trajectory.h"

namespace vo {

// Editing and describing one trajectory, what evo_traj does besides plotting
// (`vo-bench traj`). Format conversion is trajectory_io's, axis conventions
// axes.h's, association trajectory_pairing's; this file holds the rest.

// P_i := L P_i R for every pose (evo_traj --transform_left / --transform_right):
// L re-expresses the world frame (e.g. a GT world given in another frame), R
// the body frame (e.g. IMU poses to camera poses with R = T_imu_cam).
// Stamps and frame ids are kept.
Trajectory TransformPoses(Trajectory trajectory, const Rigid3d& left, const Rigid3d& right);

// A rigid transform written as 12 numbers (the row-major 3x4 [R|t]) or 16
// (a 4x4 whose last row is 0 0 0 1), separated by spaces, tabs, commas or
// newlines; '#' starts a comment to the end of the line. The rotation must
// pass IsRotation at kRotationTolerance. nullopt with `error` saying what was
// found otherwise.
std::optional<Rigid3d> ParseRigidTransform(std::string_view text, std::string* error);

// Indices of the stamps in [t_start, t_end] (either bound optional), in order.
std::vector<std::size_t> IndicesInTimeRange(const std::vector<std::int64_t>& t_ns,
                                            const std::optional<std::int64_t>& t_start_ns,
                                            const std::optional<std::int64_t>& t_end_ns);

// A step between consecutive stamps longer than the summary's gap threshold.
struct TimeGap {
  std::size_t after = 0;       // index of the pose before the gap
  std::int64_t t_ns = 0;       // its stamp
  std::int64_t length_ns = 0;  // t_(after+1) - t_after
};

// What evo_traj -v prints, and what a user checks before scoring a file.
struct TrajectorySummary {
  std::size_t poses = 0;
  double path_length_m = 0;  // sum of position steps
  bool stamped = false;
  // With stamps (all 0 otherwise):
  std::int64_t first_ns = 0, last_ns = 0;
  double duration_s = 0;
  double median_step_s = 0;
  double rate_hz = 0;  // 1 / median step: the nominal rate, robust to dropouts
  std::int64_t shortest_step_ns = 0, longest_step_ns = 0;
  double gap_threshold_s = 0;  // gap_factor x the median step
  std::vector<TimeGap> gaps;   // every step above the threshold, in time order
  // With frame ids: the first and last id and how many ids are skipped.
  std::optional<std::int64_t> first_frame_id, last_frame_id;
  std::size_t skipped_frame_ids = 0;
};

// `gap_factor` > 1: a step counts as a gap when longer than gap_factor times
// the median step (TUM's evaluate_rpe bounds nearest-stamp pairs by twice
// the median step; vo-bench's --interpolate-gt does the same).
TrajectorySummary SummarizeTrajectory(const Trajectory& trajectory, double gap_factor = 2.0);

}  // namespace vo
