#pragma once

// The rendered conditions of `vo-bench synth`: lighting, weather and lens
// parameters that the renderer (render.h) and the sensor stage below apply,
// and the GTA tags written with each clip.
//
//   day             clear noon sun (baseline)                 EXTRASUNNY 12:00
//   night           no sun, headlights (cone, 1/d^2), sodium street-light
//                   pools, lit windows, auto-exposure gain, sensor noise and
//                   40 ms exposure motion blur
//                                                             CLEAR 23:00
//   rain            overcast, wet dark road with a sky reflection, haze,
//                   rain streaks per frame, blur               RAIN 14:00
//   fog             depth attenuation exp(-t / 16 m) to a grey fog colour,
//                   forward-scattering blur
//                                                             FOGGY 10:00
//   snow            white ground (lane markings covered, slush tyre tracks),
//                   white haze, flakes per frame               SNOW 13:00
//   low_sun         sun 5 deg above the horizon ahead of the car: sun disc,
//                   bloom, veiling glare, lens-flare ghosts    EXTRASUNNY 07:20
//   lens_raindrops  static drops on the lens (refracting, blurred discs)
//                                                             CLEAR 12:00
//   lens_dirt       static dirt blobs on the lens (soft, brownish, opaque)
//                                                             EXTRASUNNY 12:00
//   off_road        rough-terrain dirt track with trees and rocks; pitch and
//                   roll from the terrain                      EXTRASUNNY 15:00
//
// Every random effect draws from std::mt19937_64 seeded from (seed, clip,
// frame) (lens: (seed, clip)), so the output is a function of the seed.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/synth/scene.h"

namespace vo::synth {

struct Condition {
  std::string name;
  std::string game_weather;  // GTA native name
  std::string clock;         // game clock at the first frame
  GtaClipTags tags;
  SceneKind scene = SceneKind::kCity;
  // Lighting (linear RGB).
  double sun_elevation_deg = 60;
  double sun_azimuth_deg = 150;  // relative to the clip's initial heading (0 = ahead, ccw)
  Eigen::Vector3d sun_color{1.0, 0.97, 0.9};
  Eigen::Vector3d sky_light{0.30, 0.34, 0.42};  // hemispherical ambient
  Eigen::Vector3d sky_zenith{0.20, 0.38, 0.80}, sky_horizon{0.60, 0.72, 0.90};
  double clouds = 0.35;        // 0 clear .. 1 overcast
  double sun_disc = 0;         // radiance of the visible sun disc (0: not drawn)
  bool night = false;          // headlights, street lights, lit windows
  double fog_distance_m = 0;   // exp(-t / d) attenuation; 0 = none
  Eigen::Vector3d fog_color{0.7, 0.7, 0.7};
  bool wet_road = false;
  bool snow_ground = false;
  // Sensor stage (display units, 0..1).
  int rain_streaks = 0;  // per frame at 640 px width; scaled with the image area
  int snow_flakes = 0;
  double blur_sigma_px = 0;    // at 640 px width, scaled with the image
  double noise_sigma = 0.004;
  double exposure = 1.0;
  double shutter_s = 0;        // exposure time for motion blur; 0 = none (short daylight exposures)
  bool glare = false;
  std::string lens = "clean";  // clean, raindrops, dirt
};

// Every condition, in the order above.
const std::vector<Condition>& SynthConditions();
// nullptr for an unknown name.
const Condition* FindSynthCondition(const std::string& name);

// The static lens layer of a clip (raindrops or dirt; empty for a clean lens).
struct LensLayer {
  cv::Mat map_x, map_y;  // CV_32F: where each pixel samples the (blurred) image inside a drop
  cv::Mat drop_alpha;    // CV_32F 0..1: weight of the refracted sample
  cv::Mat drop_shade;    // CV_32F: darkening of the drop rims (1 = none)
  cv::Mat drop_glint;    // CV_32F: added highlight
  cv::Mat dirt_alpha;    // CV_32F 0..1: dirt opacity
  cv::Vec3f dirt_color{0.10f, 0.12f, 0.14f};  // BGR
  bool empty() const { return drop_alpha.empty() && dirt_alpha.empty(); }
};
LensLayer MakeLensLayer(const Condition& condition, int width, int height, std::uint64_t seed);

// Linear BGR radiance (CV_32FC3) -> the 8-bit BGR frame: weather particles,
// glare, blur, exposure and gamma, lens layer, sensor noise.
cv::Mat FinishFrame(const Condition& condition, const cv::Mat& linear_bgr, const std::optional<cv::Point2d>& sun_px,
                    const LensLayer& lens, std::uint64_t frame_seed);

}  // namespace vo::synth
