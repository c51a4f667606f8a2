#pragma once

#include <cstdint>

#include "metrics/trajectory.h"

namespace vo {

// Procedural trajectories for tests, benchmarks and the built-in demo: no
// dataset needs downloading to exercise the metrics.

// Camera moving along its optical axis (+z) at `step_m` per frame.
Trajectory StraightDrive(std::size_t frames, double step_m);

// A drive with smooth turns, speed changes, stops (zero-length steps) and
// short reversals, at ~0.9 m/frame like KITTI at 10 Hz; OpenCV camera axes (y down, so yaw is about y).
// Deterministic for a seed.
Trajectory RandomDrive(std::size_t frames, std::uint32_t seed);

// How an estimate deviates from the truth, per relative pose.
struct EstimateNoise {
  double translation_sigma_m = 0.02;
  double rotation_sigma_rad = 0.002;
  double scale = 1.0;             // constant factor on every step length
  double yaw_drift_rad = 0.0;     // extra yaw added to every step
};

// `truth` with every relative pose perturbed, re-chained from truth's first pose.
Trajectory NoisyEstimate(const Trajectory& truth, std::uint32_t seed, const EstimateNoise& noise = {});

}  // namespace vo
