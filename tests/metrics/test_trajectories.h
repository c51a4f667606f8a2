#pragma once

#include <cmath>
#include <random>

#include "metrics/trajectory.h"

namespace vo::testing {

// Camera moving along its optical axis (+z) at `step_m` per frame.
inline Trajectory StraightDrive(std::size_t frames, double step_m) {
  Trajectory t;
  for (std::size_t i = 0; i < frames; ++i) {
    t.poses.emplace_back(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, step_m * static_cast<double>(i)));
  }
  return t;
}

// A random planar-ish drive with turns, speed changes, stops (zero-length
// steps) and reversals (driving backwards), for cross-checking the segment
// search against the brute-force scan.
inline Trajectory RandomDrive(std::size_t frames, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  Trajectory t;
  Rigid3d pose;
  double speed = 1.0;
  for (std::size_t i = 0; i < frames; ++i) {
    t.poses.push_back(pose);
    const double u = unit(rng);
    double step = speed;
    if (u < 0.05) step = 0.0;          // standing still
    else if (u < 0.08) step = -speed;  // reversing
    speed = std::clamp(speed + 0.1 * noise(rng), 0.0, 3.0);
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.05 * noise(rng), Eigen::Vector3d::UnitY()).toRotationMatrix() *
                                 Eigen::AngleAxisd(0.005 * noise(rng), Eigen::Vector3d::UnitX()).toRotationMatrix();
    pose = pose * Rigid3d(turn, Eigen::Vector3d(0.02 * noise(rng), 0.01 * noise(rng), step));
  }
  return t;
}

// `truth` with every relative pose perturbed by small random noise.
inline Trajectory NoisyEstimate(const Trajectory& truth, std::uint32_t seed, double sigma_t = 0.02,
                                double sigma_r = 0.002) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Rigid3d> steps = RelativePoses(truth);
  for (Rigid3d& step : steps) {
    const Eigen::Vector3d axis(noise(rng), noise(rng), noise(rng));
    step.rotation = step.rotation * Eigen::AngleAxisd(sigma_r * axis.norm(), axis.normalized()).toRotationMatrix();
    step.translation += sigma_t * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  }
  Trajectory est = ChainRelativePoses(steps);
  for (Rigid3d& pose : est.poses) pose = truth.poses.front() * pose;
  return est;
}

}  // namespace vo::testing
