#include "metrics/trajectory.h"

namespace vo {

Trajectory RebasedOnFirstFrame(const Trajectory& trajectory, PoseInverse inverse) {
  Trajectory out = trajectory;
  RebaseOnFirstFrameInPlace(out, inverse);
  return out;
}

void RebaseOnFirstFrameInPlace(Trajectory& trajectory, PoseInverse inverse) {
  if (trajectory.empty()) return;
  const Rigid3d first_inverse = Inverse(trajectory.poses.front(), inverse);
  for (Rigid3d& pose : trajectory.poses) pose = first_inverse * pose;
}

std::vector<Rigid3d> RelativePoses(const Trajectory& trajectory) {
  std::vector<Rigid3d> relative;
  if (trajectory.size() < 2) return relative;
  relative.reserve(trajectory.size() - 1);
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    relative.push_back(RelativePose(trajectory.poses[i - 1], trajectory.poses[i]));
  }
  return relative;
}

Trajectory ChainRelativePoses(const std::vector<Rigid3d>& relative_poses) {
  Trajectory out;
  out.poses.reserve(relative_poses.size() + 1);
  out.poses.emplace_back();
  for (const Rigid3d& step : relative_poses) {
    out.poses.push_back(out.poses.back() * Rigid3d(NearestRotation(step.rotation), step.translation));
  }
  return out;
}

std::vector<double> PathDistances(const Trajectory& trajectory) {
  std::vector<double> distances;
  distances.reserve(trajectory.size());
  if (trajectory.empty()) return distances;
  distances.push_back(0.0);
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    const double step = (trajectory.poses[i].translation - trajectory.poses[i - 1].translation).norm();
    distances.push_back(distances.back() + step);
  }
  return distances;
}

Trajectory SelectPoses(const Trajectory& trajectory, const std::vector<std::size_t>& indices) {
  Trajectory out;
  out.poses.reserve(indices.size());
  for (std::size_t i : indices) {
    out.poses.push_back(trajectory.poses[i]);
    if (trajectory.has_stamps()) out.t_ns.push_back(trajectory.t_ns[i]);
    if (trajectory.has_frame_ids()) out.frame_ids.push_back(trajectory.frame_ids[i]);
  }
  return out;
}

}  // namespace vo
