#include "metrics/trajectory_pairing.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

#include <Eigen/Geometry>

#include "metrics/association.h"
#include "util/input_error.h"

namespace vo {

TrajectoryPair PairWithoutCrop(Trajectory gt, Trajectory est, const PairingOptions& options,
                               const std::string& gt_name, const std::string& est_name);

std::string ToString(PairingMethod method) {
  switch (method) {
    case PairingMethod::kRows: return "rows";
    case PairingMethod::kFrameIds: return "frame_ids";
    case PairingMethod::kTimestamps: return "timestamps";
    case PairingMethod::kInterpolated: return "interpolated";
  }
  return "rows";
}

Rigid3d InterpolatePose(const Rigid3d& a, std::int64_t t_a_ns, const Rigid3d& b, std::int64_t t_b_ns,
                        std::int64_t t_ns) {
  if (t_ns == t_a_ns || t_b_ns == t_a_ns) return a;
  if (t_ns == t_b_ns) return b;
  const double s = static_cast<double>(t_ns - t_a_ns) / static_cast<double>(t_b_ns - t_a_ns);
  const Eigen::Quaterniond qa = QuaternionFromMatrix(a.rotation);
  const Eigen::Quaterniond qb = QuaternionFromMatrix(b.rotation);
  return Rigid3d(qa.slerp(s, qb).toRotationMatrix(), (1.0 - s) * a.translation + s * b.translation);
}

namespace {

std::string Seconds(std::int64_t t_ns) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.6f", static_cast<double>(t_ns) * 1e-9);
  return buffer;
}

// Estimate stamps against GT's bracketing interval, one monotone sweep.
void Interpolate(const Trajectory& gt, const Trajectory& est, const PairingOptions& options, TrajectoryPair& pair) {
  pair.method = PairingMethod::kInterpolated;
  std::int64_t max_gap = options.max_interpolation_gap_ns;
  if (max_gap <= 0 && gt.size() >= 2) {
    std::vector<std::int64_t> steps(gt.size() - 1);
    for (std::size_t k = 1; k < gt.size(); ++k) steps[k - 1] = gt.t_ns[k] - gt.t_ns[k - 1];
    const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
    std::nth_element(steps.begin(), mid, steps.end());
    max_gap = 2 * *mid;
  }
  pair.max_interpolation_gap_ns = max_gap;
  std::size_t k = 0;  // GT interval [k, k + 1]
  for (std::size_t e = 0; e < est.size(); ++e) {
    const std::int64_t t = est.t_ns[e] + options.estimate_time_offset_ns;
    if (gt.empty() || t < gt.t_ns.front() || t > gt.t_ns.back()) {
      ++pair.not_interpolated;
      continue;
    }
    while (k + 1 < gt.size() && gt.t_ns[k + 1] <= t) ++k;
    Rigid3d pose;
    if (gt.t_ns[k] == t) {
      pose = gt.poses[k];
    } else {
      const std::int64_t gap = gt.t_ns[k + 1] - gt.t_ns[k];
      if (gap > max_gap) {
        ++pair.not_interpolated;
        continue;
      }
      pair.largest_interpolation_gap_ns = std::max(pair.largest_interpolation_gap_ns, gap);
      pose = InterpolatePose(gt.poses[k], gt.t_ns[k], gt.poses[k + 1], gt.t_ns[k + 1], t);
    }
    pair.gt.poses.push_back(pose);
    pair.gt.t_ns.push_back(t);
    pair.est.poses.push_back(est.poses[e]);
    pair.est.t_ns.push_back(est.t_ns[e]);
  }
}

std::string CropOption(const PairingOptions& o) {
  if (o.t_start_ns && o.t_end_ns) return "--t-start/--t-end";
  return o.t_start_ns ? "--t-start" : "--t-end";
}

std::string CropValue(const PairingOptions& o) {
  if (o.t_start_ns && o.t_end_ns) return Seconds(*o.t_start_ns) + "/" + Seconds(*o.t_end_ns);
  return Seconds(o.t_start_ns ? *o.t_start_ns : *o.t_end_ns);
}

void Crop(const PairingOptions& o, TrajectoryPair& pair, const std::string& est_name) {
  if (!o.t_start_ns && !o.t_end_ns) return;
  const std::vector<std::int64_t>& stamps = pair.gt.has_stamps() ? pair.gt.t_ns : pair.est.t_ns;
  if (stamps.size() != pair.gt.size()) {
    throw OptionError(CropOption(o), CropValue(o),
                      est_name + " and its GT have no timestamps; expected stamped files (TUM, EuRoC, or KITTI GT "
                                 "with --gt-times)");
  }
  std::vector<std::size_t> keep;
  keep.reserve(stamps.size());
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    if (o.t_start_ns && stamps[i] < *o.t_start_ns) continue;
    if (o.t_end_ns && stamps[i] > *o.t_end_ns) continue;
    keep.push_back(i);
  }
  if (keep.size() < 2) {
    throw OptionError(CropOption(o), CropValue(o),
                      "keeps " + std::to_string(keep.size()) + " of " + std::to_string(stamps.size()) + " pairs of " +
                          est_name + "; expected at least 2 (the pairs span " + Seconds(stamps.front()) + " .. " +
                          Seconds(stamps.back()) + " s)");
  }
  pair.cropped = stamps.size() - keep.size();
  if (pair.cropped == 0) return;
  pair.gt = SelectPoses(pair.gt, keep);
  pair.est = SelectPoses(pair.est, keep);
}

}  // namespace

TrajectoryPair PairTrajectories(Trajectory gt, Trajectory est, const PairingOptions& options,
                                const std::string& gt_name, const std::string& est_name) {
  TrajectoryPair pair = PairWithoutCrop(std::move(gt), std::move(est), options, gt_name, est_name);
  Crop(options, pair, est_name);
  return pair;
}

TrajectoryPair PairWithoutCrop(Trajectory gt, Trajectory est, const PairingOptions& options,
                               const std::string& gt_name, const std::string& est_name) {
  TrajectoryPair pair;
  pair.gt_poses = gt.size();
  pair.est_poses = est.size();
  if (options.interpolate_gt) {
    if (!gt.has_stamps() || !est.has_stamps()) {
      throw OptionError("--interpolate-gt", "", est_name + " or " + gt_name +
                                                   " has no timestamps; expected both stamped (KITTI GT: --gt-times)");
    }
    Interpolate(gt, est, options, pair);
    if (pair.matched() < 2) {
      throw InputError(est_name + ": " + std::to_string(pair.matched()) + " of " + std::to_string(est.size()) +
                       " stamps fall inside " + gt_name + "'s time span with GT poses at most " +
                       Seconds(pair.max_interpolation_gap_ns) +
                       " s apart around them; expected stamps in the same clock and unit");
    }
    return pair;
  }
  if (gt.has_stamps() && est.has_stamps()) {
    pair.method = PairingMethod::kTimestamps;
    const Association a = AssociateByTimestamp(gt.t_ns, est.t_ns, options.max_time_difference_ns,
                                               options.estimate_time_offset_ns);
    pair.gt = SelectPoses(gt, a.reference_indices);
    pair.est = SelectPoses(est, a.estimate_indices);
    pair.largest_gap_ns = a.largest_gap_ns;
    if (a.matched() < 2) {
      throw InputError(est_name + ": " + std::to_string(a.matched()) + " of " + std::to_string(est.size()) +
                       " stamps match " + gt_name + " within " +
                       std::to_string(static_cast<double>(options.max_time_difference_ns) * 1e-9) +
                       " s; expected stamps in the same clock and unit (seconds in TUM files, ns in EuRoC CSV)");
    }
  } else if (gt.has_frame_ids() || est.has_frame_ids()) {
    pair.method = PairingMethod::kFrameIds;
    const std::vector<std::int64_t> gt_ids = FrameIdsOrRowIndices(gt);
    const std::vector<std::int64_t> est_ids = FrameIdsOrRowIndices(est);
    const Association a = AssociateByFrameId(gt_ids, est_ids);
    pair.gt = SelectPoses(gt, a.reference_indices);
    pair.est = SelectPoses(est, a.estimate_indices);
    pair.gt.frame_ids.clear();
    for (std::size_t i : a.reference_indices) pair.gt.frame_ids.push_back(gt_ids[i]);
    if (a.matched() < 2) {
      throw InputError(est_name + ": " + std::to_string(a.matched()) + " frame ids in common with " + gt_name +
                       "; expected the estimate's frame indices to be frames of the GT");
    }
  } else if (est.has_stamps() != gt.has_stamps()) {
    throw InputError(est_name + ": " + (gt.has_stamps() ? gt_name + " has timestamps but this file has none"
                                                         : "has timestamps but " + gt_name + " has none") +
                     "; expected both stamped (give KITTI GT its times.txt with --gt-times) or neither");
  } else {
    pair.method = PairingMethod::kRows;
    if (gt.size() != est.size()) {
      throw InputError(est_name + ": " + std::to_string(est.size()) + " poses, " + gt_name + " has " +
                       std::to_string(gt.size()) +
                       "; expected one pose per GT pose (files without stamps or frame ids pair by row)");
    }
    pair.gt = std::move(gt);
    pair.est = std::move(est);
  }
  return pair;
}

}  // namespace vo
