#pragma once

// Camera trajectories of `vo-bench synth`: exact ground truth sampled at the
// frame times.
//
//   city:     a drive in the right-hand lane (kLaneOffset right of the centre
//             line) of the street grid: straight runs joined by circular
//             turns at intersections (left radius 9 m, right 4 m), at least
//             one turn per clip; speed 5..15 m/s (a random cruise speed with
//             a slow oscillation, braking to ~5 m/s for the turns); body
//             pitch from longitudinal acceleration and roll from lateral
//             acceleration (fractions of a degree).
//   off-road: along the scene's dirt track y = TrackY(x) at 5..9 m/s; pitch,
//             roll and height from the terrain under four wheels (2.6 m
//             wheelbase, 1.6 m track), low-pass filtered like a suspension.
//
// The camera is 1.6 m above the road (along the body's up axis), looking
// along the body's forward axis. Motion is integrated at 1 kHz.

#include <cstdint>
#include <vector>

#include "gta_capture_format/synth/scene.h"
#include "metrics/pose.h"

namespace vo::synth {

inline constexpr double kCameraHeight = 1.6;

struct CameraPath {
  std::vector<Rigid3d> T_world_cam;  // OpenCV camera axes (x right, y down, z forward), GTA world
  std::vector<double> speed_mps;     // vehicle speed at the frame
};

// The xy region a path of `duration_s` starting near the origin can reach
// (for building the scene before planning on it).
void PathBounds(SceneKind kind, double duration_s, Eigen::Vector2d* lo, Eigen::Vector2d* hi);

// `frames` poses at t = i / rate_hz. Deterministic for (scene, seed).
CameraPath PlanCameraPath(const Scene& scene, std::uint64_t seed, int frames, double rate_hz);

}  // namespace vo::synth
