#include "metrics/synthetic_drive.h"

#include <algorithm>
#include <random>

namespace vo {

Trajectory StraightDrive(std::size_t frames, double step_m) {
  Trajectory t;
  t.poses.reserve(frames);
  for (std::size_t i = 0; i < frames; ++i) {
    t.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, step_m * static_cast<double>(i)));
  }
  return t;
}

Trajectory RandomDrive(std::size_t frames, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  Trajectory t;
  t.poses.reserve(frames);
  Rigid3d pose;
  double speed = 0.9;
  double yaw_rate = 0.0;
  for (std::size_t i = 0; i < frames; ++i) {
    t.poses.push_back(pose);
    const double u = unit(rng);
    double step = speed;
    if (u < 0.05) {
      step = 0.0;  // standing still
    } else if (u < 0.08) {
      step = -speed;  // reversing
    }
    // Mean-reverting around 0.9 m/frame, KITTI's average at 10 Hz.
    speed = std::clamp(speed + 0.05 * (0.9 - speed) + 0.1 * gauss(rng), 0.0, 3.0);
    yaw_rate = std::clamp(0.95 * yaw_rate + 0.01 * gauss(rng), -0.08, 0.08);
    const Eigen::Matrix3d turn =
        Eigen::AngleAxisd(yaw_rate, Eigen::Vector3d::UnitY()).toRotationMatrix() *
        Eigen::AngleAxisd(0.005 * gauss(rng), Eigen::Vector3d::UnitX()).toRotationMatrix();
    pose = pose * Rigid3d(turn, Eigen::Vector3d(0.02 * gauss(rng), 0.01 * gauss(rng), step));
  }
  return t;
}

Trajectory NoisyEstimate(const Trajectory& truth, std::uint32_t seed, const EstimateNoise& noise) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Rigid3d> steps = RelativePoses(truth);
  for (Rigid3d& step : steps) {
    const Eigen::Vector3d axis(gauss(rng), gauss(rng), gauss(rng));
    step.rotation = step.rotation *
                    Eigen::AngleAxisd(noise.rotation_sigma_rad * axis.norm(), axis.normalized()).toRotationMatrix() *
                    Eigen::AngleAxisd(noise.yaw_drift_rad, Eigen::Vector3d::UnitY()).toRotationMatrix();
    step.translation = noise.scale * step.translation +
                       noise.translation_sigma_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
  }
  Trajectory est = ChainRelativePoses(steps);
  for (Rigid3d& pose : est.poses) pose = truth.poses.front() * pose;
  est.t_ns = truth.t_ns;
  est.frame_ids = truth.frame_ids;
  return est;
}

}  // namespace vo
