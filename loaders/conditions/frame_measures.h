#pragma once

// Per-frame condition measures computed from one image, and the tags they
// decide: time of day, glare, visibility, motion blur. The lens tag needs a
// window of frames and lives in lens_contamination.h. Every threshold below
// is explained in docs/conditions.md; the comments give the one-line reason.
//
// All measures work on the frame resized to kAnalysisWidth pixels across
// (PrepareAnalysisFrame; image_input.h decodes JPEGs at a reduced size on
// the way), so a threshold in pixels means the same at any source
// resolution, and in linear relative luminance (the sRGB transfer function
// undone), so that ratios of light are ratios of pixel values.

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

namespace vo::conditions {

// Width of the image every measure works on: enough for edge widths of a
// pixel and for drops and dirt blobs, small enough that the measures of a
// frame cost about 2 ms whatever its size.
inline constexpr int kAnalysisWidth = 320;

// --- the tags the measures emit: keys and values of ConditionVocabulary()
// (loaders/condition_vocabulary.cc); a test checks each one is there.
inline constexpr std::string_view kTimeOfDayKey = "time_of_day";
inline constexpr std::string_view kGlareKey = "glare";
inline constexpr std::string_view kVisibilityKey = "visibility";
inline constexpr std::string_view kLensKey = "lens";
inline constexpr std::string_view kMotionBlurKey = "motion_blur";
inline constexpr std::string_view kDay = "day", kDusk = "dusk", kNight = "night";
inline constexpr std::string_view kYes = "yes", kNo = "no";
inline constexpr std::string_view kClear = "clear", kFog = "fog";
inline constexpr std::string_view kClean = "clean", kRaindrops = "raindrops", kDirt = "dirt";

// The keys in the order tag output lists them.
const std::vector<std::string_view>& InferredTagKeys();
// The values the tagger can give `key` (empty for a key it does not infer).
const std::vector<std::string_view>& InferredTagValues(std::string_view key);

// --- thresholds (docs/conditions.md, "Measures and thresholds").
// Middle grey: auto exposure places the scene's mean near 18 % reflectance.
inline constexpr double kMiddleGrey = 0.18;
// Upper third of the frame (sky and facades) relative to middle grey, in
// stops: daylight keeps it within ~2 stops (open shade is lit by the sky at
// 1/4..1/8 of sun and sky); at night the sky is >= 10 stops below lit street
// surfaces and only lamps and lit facades rise above the noise floor.
inline constexpr double kNightUpperStops = -3.0;
inline constexpr double kDayUpperStops = -2.0;
// Black: 1 % linear, 4.2 stops under middle grey, the darkest diffuse surface
// (black paint, albedo 0.04) in open shade in daylight. At night the unlit sky
// alone is at least a tenth of a forward view.
inline constexpr double kBlackLuminance = 0.01;
inline constexpr double kNightBlackFraction = 0.10;
// Clipped: sRGB code >= 250 of 255 (JPEG ringing keeps a clipped area from
// staying at exactly 255).
inline constexpr double kClippedLuma = 250.0 / 255.0;
// Glare counts clipped pixels below this fraction of the height: the horizon
// band and the ground, where only a light source, its reflection or light
// scattered in the optics exceeds white. The sky above is excluded: a bright
// overcast sky is clipped by auto exposure without glare, and it is dimmest
// at the horizon (CIE overcast sky: a third of its zenith luminance).
inline constexpr double kGlareLine = 0.45;
// Only clipped blobs of at least 0.1 % of the frame count (58 px at 320x180,
// a disc 1.6 deg across at a 60 deg field of view, three sun diameters): the
// least a sun with its aureole, or a near headlight with its bloom, leaves
// clipped; distant lamps and glints on cars and drops are smaller. Glare is
// any such blob.
inline constexpr double kGlareArea = 0.001;
// Visibility (Koschmieder): through fog of transmission t and airlight A, a
// scene of mean luminance J keeps the fraction t J / (t J + (1 - t) A) of its
// local contrast; with the sky (airlight) about twice the scene mean, that is
// t / (2 - t). Fog is a mean transmission of at most 0.4 (optical depth 0.9;
// visibility below ~3.3x the distance of the scene): contrast at most a
// quarter of clear weather's. Clear weather's contrast is 0.21, the median
// over KITTI 06's first 51 frames (clear day, a reference outside the test
// photographs). The airlight veil is checked with the dark channel prior:
// 90 % of haze-free dark-channel pixels are below 25/255 (He et al.), so a
// median above it is a veil; a low-contrast frame without one (a dark or
// underexposed frame) is not fog.
inline constexpr double kClearContrast = 0.21;
inline constexpr double kFogTransmission = 0.4;
inline constexpr double kFogContrast = kClearContrast * kFogTransmission / (2.0 - kFogTransmission);
inline constexpr double kHazeFreeDarkChannel = 0.0097;  // 25/255 sRGB in linear units
inline constexpr int kDarkChannelPatch = 9;  // He et al.'s 15 px at 600 px, at kAnalysisWidth
// Motion blur: Gaussian-equivalent edge width at kAnalysisWidth. 1 px is a
// box smear of 3.5 px, 1.1 % of the width (7 px at 640): wider than the
// radius-3 circle of a FAST corner at 640 px, so corners smear out.
inline constexpr double kMotionBlurPx = 1.0;
inline constexpr double kReblurSigmaPx = 1.0;
inline constexpr double kEdgeGradientFloor = 0.03;  // per-pixel luma step above sensor/JPEG noise
inline constexpr int kMinEdgePixels = 30;

// The frame as the measures see it.
struct AnalysisFrame {
  cv::Mat bgr;          // CV_8UC3, kAnalysisWidth wide
  cv::Mat luma;         // CV_32F, sRGB-encoded Rec. 709 luma in [0, 1] (edges, clipping)
  cv::Mat luminance;    // CV_32F, linear relative luminance in [0, 1]
  cv::Mat min_channel;  // CV_32F, linear min(R, G, B) (dark channel)
};

// Any 8-bit image (1, 3 or 4 channels) resized to kAnalysisWidth wide.
AnalysisFrame PrepareAnalysisFrame(const cv::Mat& image);

struct FrameMeasures {
  double upper_luminance_stops = 0;  // log2(median luminance of the top third / kMiddleGrey)
  double black_fraction = 0;         // share of pixels below kBlackLuminance
  double clipped_area = 0;           // share of the frame clipped (anywhere)
  double glare_area = 0;             // share of the frame in clipped blobs of >= kGlareArea below kGlareLine
  int glare_blobs = 0;               // how many such blobs
  double contrast = 0;               // mean |gradient of luminance| per pixel / mean luminance
  double dark_channel = 0;           // median dark channel, linear (He et al.)
  double transmission = 0;           // 1 - dark_channel / airlight (airlight: the haziest 0.1 %)
  double edge_blur_x_px = 0;         // edge width along x (horizontal smear), NaN without kMinEdgePixels edges
  double edge_blur_y_px = 0;         // along y (vertical smear)
  double edge_blur_px = 0;           // the wider of the two; NaN when neither is measurable
};

FrameMeasures MeasureFrame(const AnalysisFrame& frame);

// One decided tag: key and value from the vocabulary, confidence in [0, 1]
// (0 on the threshold, -> 1 far from it).
struct TagDecision {
  std::string_view key;
  std::string_view value;
  double confidence = 0;
};

// One measure as reported: what it decides, its value, its thresholds.
struct MeasureReport {
  std::string_view name;
  std::string_view tag;
  double value = 0;
  std::vector<std::pair<std::string_view, double>> thresholds;  // e.g. {"night_at_most", -3}
  double confidence = 0;  // how far the value is from the nearest threshold
};

struct FrameDecisions {
  std::vector<TagDecision> tags;  // time_of_day, glare, visibility, motion_blur (when measurable)
  std::vector<MeasureReport> measures;
};

FrameDecisions DecideFrame(const FrameMeasures& measures);

// |gradient| per pixel (Sobel / 8, replicated borders), CV_32F.
cv::Mat GradientMagnitude(const cv::Mat& image);

// 1 - exp(-|value - threshold| / scale): 0 on the threshold, 0.63 one scale
// away; the scale is the measure's own uncertainty.
double MarginConfidence(double value, double threshold, double scale);

}  // namespace vo::conditions
