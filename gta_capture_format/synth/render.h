#pragma once

// The CPU ray caster of `vo-bench synth`: one ray per pixel through the
// pixel centre (u + 0.5, v + 0.5) of the pinhole camera (docs/gta-capture-format.md's
// pixel-edge convention, cx = W/2), intersected with the analytic scene in
// double precision and shaded with procedural materials (textures filtered
// by the pixel footprint), sun + sky light, the night lights and fog of the
// condition. Output: linear BGR radiance, white = 1.

#include <optional>

#include <opencv2/core.hpp>

#include "gta_capture_format/conventions.h"
#include "gta_capture_format/synth/conditions.h"
#include "gta_capture_format/synth/scene.h"
#include "metrics/pose.h"

namespace vo::synth {

struct RenderedFrame {
  cv::Mat linear_bgr;                 // CV_32FC3
  std::optional<cv::Point2d> sun_px;  // where the sun is in the image, when it is in front of the camera
  cv::Mat depth;                      // CV_32F: ray length to the surface, m; 0 for the sky
};

// `sun_dir`: unit vector towards the sun, GTA world. Rows are independent,
// the result does not depend on how the caller schedules frames.
RenderedFrame RenderFrame(const Scene& scene, const Condition& condition, const Eigen::Vector3d& sun_dir,
                          const Rigid3d& T_world_cam, const GtaIntrinsics& K, int width, int height);

// Exposure motion blur of a static scene: each pixel averages the image along
// the path its scene point (from `depth`) takes between the camera pose when
// the shutter opened and `T_world_cam` (when it closed).
cv::Mat MotionBlur(const RenderedFrame& frame, const Rigid3d& T_world_cam, const Rigid3d& T_world_cam_open,
                   const GtaIntrinsics& K);

}  // namespace vo::synth
