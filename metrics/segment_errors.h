#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "metrics/trajectory.h"

namespace vo {

// The KITTI devkit's segments: every `step`-th frame is a start; for each
// length L the end is the first frame j >= start with d_j > d_start + L
// (d = GT path length, strictly greater); no such frame, no segment.
struct SegmentOptions {
  std::vector<double> lengths_m = {100, 200, 300, 400, 500, 600, 700, 800};
  std::size_t step = 10;
  // Seconds per frame for the devkit's segment speed, len / (dt (last - first + 1)).
  double frame_period_s = 0.1;
};

struct SegmentError {
  std::size_t first = 0;  // index into the (associated) trajectories
  std::size_t last = 0;
  double length_m = 0;    // nominal length L
  double t_err = 0;       // |t(X)| / L, m/m
  double r_err = 0;       // angle(X) / L, rad/m
  double speed_mps = 0;
};

// Segment start frames: indices i with i % step == 0, or, when frame ids are
// given (13-column KITTI files), indices whose frame id is a multiple of
// step, as kitti-odom-eval does for estimates that start late.
std::vector<std::size_t> SegmentStarts(std::size_t num_poses, std::size_t step,
                                       const std::vector<std::int64_t>& frame_ids = {});

// For one length, the end index of every start (or -1), found by one monotone
// sweep over `distances`: O(N + starts).
std::vector<std::ptrdiff_t> SegmentEnds(const std::vector<double>& distances, const std::vector<std::size_t>& starts,
                                        double length_m);

// The devkit's search: a forward scan from each start, O(starts * F) for F
// frames per segment. The reference SegmentEnds is tested against.
std::vector<std::ptrdiff_t> SegmentEndsByScan(const std::vector<double>& distances,
                                              const std::vector<std::size_t>& starts, double length_m);

// All segment errors in devkit order (start-major, then length).
// X = (E_f^-1 E_j)^-1 (G_f^-1 G_j). gt and est are associated (same size).
std::vector<SegmentError> ComputeSegmentErrors(const Trajectory& gt, const Trajectory& est,
                                               const SegmentOptions& options = {});
// The same with the GT path distances already computed (PathDistances(gt)).
std::vector<SegmentError> ComputeSegmentErrors(const Trajectory& gt, const Trajectory& est,
                                               const std::vector<double>& gt_distances, const SegmentOptions& options);

// The devkit's own search, a forward scan from every start: O(N * F). Kept
// as the reference the fast path is tested and benchmarked against.
std::vector<SegmentError> ComputeSegmentErrorsBruteForce(const Trajectory& gt, const Trajectory& est,
                                                         const SegmentOptions& options = {});

// Mean t_err and r_err per nominal length (the devkit's error-vs-length plot).
struct LengthErrors {
  double length_m = 0;
  std::size_t segments = 0;
  double t_err = 0;  // m/m
  double r_err = 0;  // rad/m
};
std::vector<LengthErrors> ErrorsPerLength(const std::vector<SegmentError>& segments, const SegmentOptions& options);

}  // namespace vo
