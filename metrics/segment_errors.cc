#include "metrics/segment_errors.h"

#include <map>

#include "util/input_error.h"

namespace vo {
namespace {

// [R|t]^-1 with the general matrix inverse of R, as the devkit (Matrix::inv)
// and kitti-odom-eval (np.linalg.inv) invert poses, in every protocol: the
// segment errors are the devkit's definition. Rotations read from files are
// orthonormal only to their printed digits (6 in many result files); with R^T
// instead, the error rotation of two identical poses would not be I and r_err
// would rise by ~0.3 % on KITTI 00.
Rigid3d MatrixInverse(const Rigid3d& pose) { return Inverse(pose, PoseInverse::kMatrix); }

// gt_first_inverse / est_first_inverse: MatrixInverse of the start poses,
// computed once per start and shared by its lengths.
SegmentError MakeSegmentError(const Rigid3d& gt_first_inverse, const Rigid3d& est_first_inverse, const Trajectory& gt,
                              const Trajectory& est, std::size_t first, std::size_t last, double length_m,
                              double frame_period_s) {
  const Rigid3d gt_motion = gt_first_inverse * gt.poses[last];
  const Rigid3d est_motion = est_first_inverse * est.poses[last];
  const Rigid3d error = MatrixInverse(est_motion) * gt_motion;
  SegmentError segment;
  segment.first = first;
  segment.last = last;
  segment.length_m = length_m;
  segment.t_err = error.translation.norm() / length_m;
  segment.r_err = RotationAngle(error.rotation) / length_m;
  segment.speed_mps = length_m / (frame_period_s * static_cast<double>(last - first + 1));
  return segment;
}

void CheckSameSize(const Trajectory& gt, const Trajectory& est) {
  if (gt.size() != est.size()) {
    throw InputError("segment errors: GT has " + std::to_string(gt.size()) + " poses, the estimate " +
                     std::to_string(est.size()) + "; expected associated trajectories of equal length");
  }
}

}  // namespace

std::vector<std::size_t> SegmentStarts(std::size_t num_poses, std::size_t step,
                                       const std::vector<std::int64_t>& frame_ids) {
  std::vector<std::size_t> starts;
  if (step == 0) return starts;
  if (frame_ids.empty()) {
    for (std::size_t i = 0; i < num_poses; i += step) starts.push_back(i);
    return starts;
  }
  const auto step_id = static_cast<std::int64_t>(step);
  for (std::size_t i = 0; i < num_poses && i < frame_ids.size(); ++i) {
    if (frame_ids[i] % step_id == 0) starts.push_back(i);
  }
  return starts;
}

std::vector<std::ptrdiff_t> SegmentEnds(const std::vector<double>& distances, const std::vector<std::size_t>& starts,
                                        double length_m) {
  std::vector<std::ptrdiff_t> ends(starts.size(), -1);
  const std::size_t n = distances.size();
  const double* d = distances.data();
  constexpr std::size_t kWindow = 16;
  std::size_t j = 0;
  // Starts are increasing and d is non-decreasing, so the end index never
  // moves backwards: one sweep serves every start. Because d is sorted, the
  // frames not beyond the target form a prefix of any window, so counting
  // them (a branch-free, vectorisable loop) advances j to the first frame
  // beyond; this avoids a mispredicted exit per start.
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::size_t first = starts[k];
    if (j < first) j = first;
    const double target = d[first] + length_m;
    while (j + kWindow <= n) {
      std::size_t not_beyond = 0;
      for (std::size_t i = 0; i < kWindow; ++i) not_beyond += d[j + i] > target ? 0 : 1;
      j += not_beyond;
      if (not_beyond < kWindow) break;
    }
    if (j + kWindow > n) {
      while (j < n && !(d[j] > target)) ++j;
    }
    if (j == n) break;  // later starts have targets at least as far
    ends[k] = static_cast<std::ptrdiff_t>(j);
  }
  return ends;
}

std::vector<std::ptrdiff_t> SegmentEndsByScan(const std::vector<double>& distances,
                                              const std::vector<std::size_t>& starts, double length_m) {
  std::vector<std::ptrdiff_t> ends(starts.size(), -1);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    for (std::size_t i = starts[k]; i < distances.size(); ++i) {
      if (distances[i] > distances[starts[k]] + length_m) {
        ends[k] = static_cast<std::ptrdiff_t>(i);
        break;
      }
    }
  }
  return ends;
}

std::vector<SegmentError> ComputeSegmentErrors(const Trajectory& gt, const Trajectory& est,
                                               const SegmentOptions& options) {
  return ComputeSegmentErrors(gt, est, PathDistances(gt), options);
}

std::vector<SegmentError> ComputeSegmentErrors(const Trajectory& gt, const Trajectory& est,
                                               const std::vector<double>& distances, const SegmentOptions& options) {
  CheckSameSize(gt, est);
  if (distances.size() != gt.size()) throw InputError("segment errors: one GT distance per pose expected");
  const std::vector<std::size_t> starts = SegmentStarts(gt.size(), options.step, gt.frame_ids);
  std::vector<std::vector<std::ptrdiff_t>> ends_per_length;
  ends_per_length.reserve(options.lengths_m.size());
  for (double length : options.lengths_m) ends_per_length.push_back(SegmentEnds(distances, starts, length));

  std::size_t count = 0;
  for (const auto& ends : ends_per_length) {
    for (std::ptrdiff_t e : ends) count += e >= 0 ? 1 : 0;
  }
  std::vector<SegmentError> segments;
  segments.reserve(count);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const Rigid3d gt_first_inverse = MatrixInverse(gt.poses[starts[k]]);
    const Rigid3d est_first_inverse = MatrixInverse(est.poses[starts[k]]);
    for (std::size_t l = 0; l < options.lengths_m.size(); ++l) {
      const std::ptrdiff_t last = ends_per_length[l][k];
      if (last < 0) continue;
      segments.push_back(MakeSegmentError(gt_first_inverse, est_first_inverse, gt, est, starts[k],
                                          static_cast<std::size_t>(last), options.lengths_m[l],
                                          options.frame_period_s));
    }
  }
  return segments;
}

std::vector<SegmentError> ComputeSegmentErrorsBruteForce(const Trajectory& gt, const Trajectory& est,
                                                         const SegmentOptions& options) {
  CheckSameSize(gt, est);
  const std::vector<double> distances = PathDistances(gt);
  const std::vector<std::size_t> starts = SegmentStarts(gt.size(), options.step, gt.frame_ids);
  std::vector<SegmentError> segments;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    for (double length : options.lengths_m) {
      // One start at a time, as the devkit's lastFrameFromSegmentLength does.
      std::ptrdiff_t last = -1;
      for (std::size_t i = starts[k]; i < distances.size(); ++i) {
        if (distances[i] > distances[starts[k]] + length) {
          last = static_cast<std::ptrdiff_t>(i);
          break;
        }
      }
      if (last < 0) continue;
      segments.push_back(MakeSegmentError(MatrixInverse(gt.poses[starts[k]]), MatrixInverse(est.poses[starts[k]]), gt,
                                          est, starts[k], static_cast<std::size_t>(last), length,
                                          options.frame_period_s));
    }
  }
  return segments;
}

std::vector<LengthErrors> ErrorsPerLength(const std::vector<SegmentError>& segments, const SegmentOptions& options) {
  std::vector<LengthErrors> out;
  out.reserve(options.lengths_m.size());
  for (double length : options.lengths_m) {
    LengthErrors bucket;
    bucket.length_m = length;
    for (const SegmentError& s : segments) {
      if (s.length_m != length) continue;
      ++bucket.segments;
      bucket.t_err += s.t_err;
      bucket.r_err += s.r_err;
    }
    if (bucket.segments > 0) {
      bucket.t_err /= static_cast<double>(bucket.segments);
      bucket.r_err /= static_cast<double>(bucket.segments);
    }
    out.push_back(bucket);
  }
  return out;
}

}  // namespace vo
