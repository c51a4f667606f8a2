#include "loaders/conditions/frame_measures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace vo::conditions {
namespace {

// Measurement scales of MarginConfidence, per measure: half a stop is the
// exposure error of auto exposure; shares move by ~0.05 between neighbouring
// frames of one scene, clipped areas by ~0.1 %, edge widths by ~0.25 px.
constexpr double kStopsScale = 0.5;
constexpr double kShareScale = 0.05;
constexpr double kAreaScale = 0.0005;
constexpr double kBlurScale = 0.25;
constexpr double kContrastScale = 0.01;  // a fifth of the fog threshold
constexpr double kDarkScale = 0.005;     // half the haze-free level

const std::array<float, 256>& SrgbToLinear() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double v = i / 255.0;
      t[i] = static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
    }
    return t;
  }();
  return table;
}

// The q-quantile of a float image region (q in [0, 1]).
double Quantile(const cv::Mat& m, double q) {
  std::vector<float> values;
  values.reserve(m.total());
  for (int r = 0; r < m.rows; ++r) {
    const float* row = m.ptr<float>(r);
    values.insert(values.end(), row, row + m.cols);
  }
  if (values.empty()) return 0;
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(q * static_cast<double>(values.size())));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

// Gaussian-equivalent width of the frame's strongest edges along one image
// axis, by the re-blur gradient ratio: a Gaussian edge of width s has a
// gradient peak proportional to 1/s; blurring it again by r along the same
// axis gives 1/sqrt(s^2 + r^2), so the ratio R of the two peaks gives
// s = r / sqrt(R^2 - 1). The central difference itself averages the
// derivative over 2 px (variance 1/3), which is taken out.
double AxisEdgeWidth(const cv::Mat& luma, bool along_x) {
  const int dx = along_x ? 1 : 0, dy = along_x ? 0 : 1;
  cv::Mat g1, reblurred, g2;
  cv::Sobel(luma, g1, CV_32F, dx, dy, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  const cv::Mat gaussian =
      cv::getGaussianKernel(2 * static_cast<int>(std::ceil(3 * kReblurSigmaPx)) + 1, kReblurSigmaPx, CV_32F);
  const cv::Mat identity = cv::Mat::ones(1, 1, CV_32F);
  cv::sepFilter2D(luma, reblurred, CV_32F, along_x ? gaussian : identity, along_x ? identity : gaussian,
                  cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
  cv::Sobel(reblurred, g2, CV_32F, dx, dy, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  g1 = cv::abs(g1);
  g2 = cv::abs(g2);
  const double floor = std::max(kEdgeGradientFloor, Quantile(g1, 0.95));
  std::vector<double> widths;
  for (int r = 1; r + 1 < g1.rows; ++r) {
    const float* a = g1.ptr<float>(r);
    const float* b = g2.ptr<float>(r);
    for (int c = 1; c + 1 < g1.cols; ++c) {
      if (a[c] < floor || b[c] <= 0) continue;
      const double ratio = static_cast<double>(a[c]) / b[c];
      constexpr double kWidest = 10.0;  // ratio -> 1: already blurred far beyond the re-blur
      double s = ratio > 1.0 + 1e-6 ? kReblurSigmaPx / std::sqrt(ratio * ratio - 1.0) : kWidest;
      s = std::min(kWidest, std::sqrt(std::max(0.0, s * s - 1.0 / 3.0)));
      widths.push_back(s);
    }
  }
  if (widths.size() < static_cast<std::size_t>(kMinEdgePixels)) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = widths.begin() + static_cast<std::ptrdiff_t>(widths.size() / 2);
  std::nth_element(widths.begin(), middle, widths.end());
  return *middle;
}

// Motion smears edges along the motion and leaves edges across it sharp:
// the wider of the two axes is the smear (a yaw or a bump).
double WiderAxis(double x, double y) {
  if (std::isnan(x)) return y;
  if (std::isnan(y)) return x;
  return std::max(x, y);
}

}  // namespace

const std::vector<std::string_view>& InferredTagKeys() {
  static const std::vector<std::string_view> keys = {kTimeOfDayKey, kGlareKey, kVisibilityKey, kLensKey,
                                                     kMotionBlurKey};
  return keys;
}

const std::vector<std::string_view>& InferredTagValues(std::string_view key) {
  static const std::vector<std::string_view> time_of_day = {kDay, kDusk, kNight};
  static const std::vector<std::string_view> yes_no = {kYes, kNo};
  static const std::vector<std::string_view> visibility = {kClear, kFog};
  static const std::vector<std::string_view> lens = {kClean, kRaindrops, kDirt};
  static const std::vector<std::string_view> none;
  if (key == kTimeOfDayKey) return time_of_day;
  if (key == kGlareKey || key == kMotionBlurKey) return yes_no;
  if (key == kVisibilityKey) return visibility;
  if (key == kLensKey) return lens;
  return none;
}

AnalysisFrame PrepareAnalysisFrame(const cv::Mat& image) {
  CV_Assert(!image.empty() && image.depth() == CV_8U);
  cv::Mat bgr;
  if (image.channels() == 1) {
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = image;
  }
  AnalysisFrame f;
  if (bgr.cols == kAnalysisWidth) {
    f.bgr = bgr;
  } else {
    const int height = std::max(1, static_cast<int>(std::lround(static_cast<double>(bgr.rows) * kAnalysisWidth / bgr.cols)));
    cv::resize(bgr, f.bgr, cv::Size(kAnalysisWidth, height), 0, 0,
               bgr.cols > kAnalysisWidth ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  const std::array<float, 256>& linear = SrgbToLinear();
  f.luma.create(f.bgr.size(), CV_32F);
  f.luminance.create(f.bgr.size(), CV_32F);
  f.min_channel.create(f.bgr.size(), CV_32F);
  for (int r = 0; r < f.bgr.rows; ++r) {
    const cv::Vec3b* in = f.bgr.ptr<cv::Vec3b>(r);
    float* luma = f.luma.ptr<float>(r);
    float* lum = f.luminance.ptr<float>(r);
    float* lo = f.min_channel.ptr<float>(r);
    for (int c = 0; c < f.bgr.cols; ++c) {
      const float b = linear[in[c][0]], g = linear[in[c][1]], red = linear[in[c][2]];
      luma[c] = (0.0722f * in[c][0] + 0.7152f * in[c][1] + 0.2126f * in[c][2]) / 255.0f;
      lum[c] = 0.0722f * b + 0.7152f * g + 0.2126f * red;
      lo[c] = std::min(b, std::min(g, red));
    }
  }
  return f;
}

FrameMeasures MeasureFrame(const AnalysisFrame& f) {
  FrameMeasures m;
  const int w = f.luminance.cols, h = f.luminance.rows;
  const double pixels = static_cast<double>(w) * h;

  // Time of day.
  const cv::Mat upper = f.luminance(cv::Rect(0, 0, w, std::max(1, h / 3)));
  m.upper_luminance_stops = std::log2(std::max(1e-6, Quantile(upper, 0.5)) / kMiddleGrey);
  m.black_fraction = cv::countNonZero(f.luminance < kBlackLuminance) / pixels;

  // Glare: clipped blobs below the glare line, each at least kGlareArea.
  const cv::Mat clipped = f.luma >= kClippedLuma;
  m.clipped_area = cv::countNonZero(clipped) / pixels;
  const int line = std::min(h - 1, static_cast<int>(std::lround(kGlareLine * h)));
  const cv::Mat low = clipped(cv::Rect(0, line, w, h - line));
  if (cv::countNonZero(low) >= kGlareArea * pixels) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(low, labels, stats, centroids, 8, CV_32S);
    for (int k = 1; k < n; ++k) {
      const int area = stats.at<int>(k, cv::CC_STAT_AREA);
      if (area < kGlareArea * pixels) continue;
      m.glare_area += area / pixels;
      ++m.glare_blobs;
    }
  }

  // Visibility: contrast of the whole frame, and the dark channel.
  const cv::Mat gradient = GradientMagnitude(f.luminance);
  m.contrast = cv::mean(gradient)[0] / std::max(1e-6, cv::mean(f.luminance)[0]);
  cv::Mat dark;
  cv::erode(f.min_channel, dark, cv::getStructuringElement(cv::MORPH_RECT, {kDarkChannelPatch, kDarkChannelPatch}),
            cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  m.dark_channel = Quantile(dark, 0.5);
  m.transmission = 1.0 - std::min(1.0, m.dark_channel / std::max(1e-6, Quantile(dark, 0.999)));

  m.edge_blur_x_px = AxisEdgeWidth(f.luma, true);
  m.edge_blur_y_px = AxisEdgeWidth(f.luma, false);
  m.edge_blur_px = WiderAxis(m.edge_blur_x_px, m.edge_blur_y_px);
  return m;
}

cv::Mat GradientMagnitude(const cv::Mat& image) {
  cv::Mat gx, gy, magnitude;
  // Sobel / 8: a per-pixel difference, so a unit step gives ~0.5 per pixel on each side.
  cv::Sobel(image, gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(image, gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::magnitude(gx, gy, magnitude);
  return magnitude;
}

double MarginConfidence(double value, double threshold, double scale) {
  return 1.0 - std::exp(-std::abs(value - threshold) / scale);
}

FrameDecisions DecideFrame(const FrameMeasures& m) {
  FrameDecisions d;
  // Time of day: night needs a dark sky band and black areas; day a bright
  // sky band; between the two thresholds (or a dark band without black
  // areas) is dusk.
  const double to_night = MarginConfidence(m.upper_luminance_stops, kNightUpperStops, kStopsScale);
  const double to_day = MarginConfidence(m.upper_luminance_stops, kDayUpperStops, kStopsScale);
  const double black = MarginConfidence(m.black_fraction, kNightBlackFraction, kShareScale);
  if (m.upper_luminance_stops <= kNightUpperStops && m.black_fraction >= kNightBlackFraction) {
    d.tags.push_back({kTimeOfDayKey, kNight, std::min(to_night, black)});
  } else if (m.upper_luminance_stops >= kDayUpperStops) {
    d.tags.push_back({kTimeOfDayKey, kDay, to_day});
  } else if (m.upper_luminance_stops <= kNightUpperStops) {
    d.tags.push_back({kTimeOfDayKey, kDusk, black});
  } else {
    d.tags.push_back({kTimeOfDayKey, kDusk, std::min(to_night, to_day)});
  }
  d.measures.push_back({"upper_luminance_stops", kTimeOfDayKey, m.upper_luminance_stops,
                        {{"night_at_most", kNightUpperStops}, {"day_at_least", kDayUpperStops}},
                        std::min(to_night, to_day)});
  d.measures.push_back(
      {"black_fraction", kTimeOfDayKey, m.black_fraction, {{"night_at_least", kNightBlackFraction}}, black});

  const double glare = MarginConfidence(m.glare_area, kGlareArea, kAreaScale);
  d.tags.push_back({kGlareKey, m.glare_area >= kGlareArea ? kYes : kNo, glare});
  d.measures.push_back({"glare_area", kGlareKey, m.glare_area, {{"yes_at_least", kGlareArea}}, glare});
  d.measures.push_back({"glare_blobs", kGlareKey, static_cast<double>(m.glare_blobs), {}, glare});
  d.measures.push_back({"clipped_area", kGlareKey, m.clipped_area, {}, glare});

  const double contrast = MarginConfidence(m.contrast, kFogContrast, kContrastScale);
  const double veil = MarginConfidence(m.dark_channel, kHazeFreeDarkChannel, kDarkScale);
  const bool low_contrast = m.contrast < kFogContrast;
  const bool veiled = m.dark_channel >= kHazeFreeDarkChannel;
  // Fog needs both; clear needs one of them to fail, and is as certain as the
  // more certain failure.
  const double visibility = low_contrast && veiled ? std::min(contrast, veil)
                            : !low_contrast && !veiled ? std::max(contrast, veil)
                            : !low_contrast            ? contrast
                                                       : veil;
  d.tags.push_back({kVisibilityKey, low_contrast && veiled ? kFog : kClear, visibility});
  d.measures.push_back({"contrast", kVisibilityKey, m.contrast, {{"fog_below", kFogContrast}}, contrast});
  d.measures.push_back(
      {"dark_channel", kVisibilityKey, m.dark_channel, {{"fog_at_least", kHazeFreeDarkChannel}}, veil});
  d.measures.push_back({"transmission", kVisibilityKey, m.transmission, {}, veil});

  if (std::isfinite(m.edge_blur_px)) {
    const double blur = MarginConfidence(m.edge_blur_px, kMotionBlurPx, kBlurScale);
    d.tags.push_back({kMotionBlurKey, m.edge_blur_px >= kMotionBlurPx ? kYes : kNo, blur});
    d.measures.push_back({"edge_blur_px", kMotionBlurKey, m.edge_blur_px, {{"yes_at_least", kMotionBlurPx}}, blur});
    d.measures.push_back({"edge_blur_x_px", kMotionBlurKey, m.edge_blur_x_px, {}, blur});
    d.measures.push_back({"edge_blur_y_px", kMotionBlurKey, m.edge_blur_y_px, {}, blur});
  }
  return d;
}

}  // namespace vo::conditions
