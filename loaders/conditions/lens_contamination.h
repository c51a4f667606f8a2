#pragma once

// Lens contamination (raindrops, dirt) from a window of consecutive frames of
// one sequence: while the camera moves, the scene's edges move through the
// image and average out in the window's mean image; an edge on the lens (the
// rim of a drop, the border of a dirt blob) stays where it is and keeps its
// full strength in the mean. A compact static edge structure is
// contamination; an absorbing deposit (dirt) is darker than what surrounds
// it, while a drop, a small clear lens, is about as bright.
//
// Thresholds and reasons: docs/conditions.md, "Lens contamination".

#include <cstddef>
#include <deque>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "loaders/conditions/frame_measures.h"

namespace vo::conditions {

// Frames per window: 3 s at the 10 Hz of KITTI, GTA and OpenDV (2.5 s at
// nuScenes' 12 Hz). Under forward motion an edge that lies along its own
// image motion (a lane line, a facade's perspective line) slides along
// itself and stays, and a far periodic facade repeats; over a few seconds
// the vehicle's speed and heading change and the scene's remaining static
// edges are the radial lines that the shape test removes.
inline constexpr int kLensWindow = 30;
// Measures run on the analysis frame halved (160 px across): drops and dirt
// blobs are 2..20 % of the width, their rims several pixels wide.
inline constexpr int kLensWidth = kAnalysisWidth / 2;
// A pixel is textured when its mean gradient over the window exceeds sensor
// and JPEG noise (a luma step of 2 % per pixel).
inline constexpr double kLensTexture = 0.02;
// Static: the mean image keeps at least 90 % of the edge strength. An edge of
// Gaussian width s that drifts by d during the window keeps about
// 1 - d^2 / (24 s^2) of it: 90 % is a drift under 1.5 edge widths (1.5 px at
// kLensWidth) in 3 s, which a scene edge across its own image motion does
// only far beyond the street; an edge on the lens does not drift at all.
inline constexpr double kStaticRatio = 0.9;
// The scene moves when the median textured pixel keeps at most half of its
// edge strength in the mean; otherwise (the car stands) nothing is decided.
inline constexpr double kMovingSceneRatio = 0.5;
// Contamination: compact static structures (minimum-area rectangle aspect at
// most 3: a drop's rim or a blob, not a lane line or the bonnet edge that
// stay put while driving straight; between 3 % and half of the width across)
// covering at least 1 % of the view: the share of features a tracker can
// lose before a contaminated lens matters.
inline constexpr double kMaxStaticAspect = 3.0;
inline constexpr double kMinStructure = 0.03, kMaxStructure = 0.5;
inline constexpr double kLensArea = 0.01;
// Dirt vs raindrops: mean brightness inside the structures over a ring
// around them. Clear water transmits ~95 % (2 % Fresnel loss per surface)
// and gathers light from a wider cone than the pixel's own, so a drop is
// about as bright as its surroundings; a deposit that absorbs 15 % or more
// is dirt.
inline constexpr double kDirtBrightness = 0.85;

struct LensMeasures {
  bool decided = false;             // false: the scene did not move in the window
  double moving_ratio = 0;          // median static ratio of textured pixels
  double contaminated_area = 0;     // share of the frame inside compact static structures
  int structures = 0;               // how many
  double interior_brightness = 0;   // mean inside them / mean of a ring around them (NaN when none)
};

// Measures of one window from its per-pixel statistics (CV_32F, kLensWidth
// wide): the mean image and the mean of the frames' gradient magnitudes.
LensMeasures MeasureLensWindow(const cv::Mat& mean, const cv::Mat& mean_gradient);

// The lens tag of one window's measures; nullopt when undecided.
std::optional<TagDecision> DecideLens(const LensMeasures& measures);
std::vector<MeasureReport> ReportLens(const LensMeasures& measures);

// Streams a sequence's frames through a sliding window: frame i is measured
// on the window of kLensWindow frames centred on it (clamped at the ends).
// Keeps one window of small frames and running sums in memory.
class LensTracker {
 public:
  // The analysis frame's luma, halved.
  void Push(const AnalysisFrame& frame);
  // (frame number, measures) of frames whose window is complete.
  std::vector<std::pair<std::size_t, LensMeasures>> TakeReady();
  // The remaining frames, measured on the last window. Empty when the
  // sequence had fewer than kLensWindow frames (frames() says how many).
  std::vector<std::pair<std::size_t, LensMeasures>> Finish();
  std::size_t frames() const { return pushed_; }

 private:
  void Reset();
  std::deque<cv::Mat> frames_, gradients_;
  cv::Mat sum_, gradient_sum_;  // CV_64F: a long sequence adds and removes thousands of frames
  std::size_t pushed_ = 0;
  std::size_t next_ = 0;  // first frame without measures
  std::optional<LensMeasures> last_;
  std::vector<std::pair<std::size_t, LensMeasures>> ready_;
};

}  // namespace vo::conditions
