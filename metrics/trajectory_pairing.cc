#include "metrics/trajectory_pairing.h"

#include <utility>

#include "metrics/association.h"
#include "util/input_error.h"

namespace vo {

std::string ToString(PairingMethod method) {
  switch (method) {
    case PairingMethod::kRows: return "rows";
    case PairingMethod::kFrameIds: return "frame_ids";
    case PairingMethod::kTimestamps: return "timestamps";
  }
  return "rows";
}

namespace {

// One body for both overloads: `Input` is const Trajectory& or Trajectory, so
// that the row-paired case copies an lvalue and moves an rvalue.
template <typename Input>
TrajectoryPair Pair(Input&& gt, Input&& est, const PairingOptions& options, const std::string& gt_name,
                    const std::string& est_name) {
  TrajectoryPair pair;
  pair.gt_poses = gt.size();
  pair.est_poses = est.size();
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
    pair.gt = std::forward<Input>(gt);
    pair.est = std::forward<Input>(est);
  }
  return pair;
}

}  // namespace

TrajectoryPair PairTrajectories(const Trajectory& gt, const Trajectory& est, const PairingOptions& options,
                                const std::string& gt_name, const std::string& est_name) {
  return Pair<const Trajectory&>(gt, est, options, gt_name, est_name);
}

TrajectoryPair PairTrajectories(Trajectory&& gt, Trajectory&& est, const PairingOptions& options,
                                const std::string& gt_name, const std::string& est_name) {
  return Pair<Trajectory>(std::move(gt), std::move(est), options, gt_name, est_name);
}

}  // namespace vo
