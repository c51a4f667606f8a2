#include "loaders/conditions/lens_contamination.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace vo::conditions {
namespace {

constexpr double kAreaScale = 0.003;       // contaminated share moves by ~0.3 % between windows
constexpr double kBrightnessScale = 0.05;

double Median(std::vector<float>& values) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

}  // namespace

LensMeasures MeasureLensWindow(const cv::Mat& mean, const cv::Mat& edge) {
  LensMeasures m;
  m.interior_brightness = std::numeric_limits<double>::quiet_NaN();
  const cv::Size size = mean.size();
  const cv::Mat kept = GradientMagnitude(mean);

  // Static ratio of every textured pixel: edge strength kept by the mean.
  cv::Mat is_static = cv::Mat::zeros(size, CV_8U);
  std::vector<float> ratios;
  for (int r = 0; r < size.height; ++r) {
    const float* e = edge.ptr<float>(r);
    const float* k = kept.ptr<float>(r);
    std::uint8_t* s = is_static.ptr<std::uint8_t>(r);
    for (int c = 0; c < size.width; ++c) {
      if (e[c] < kLensTexture) continue;
      const float ratio = k[c] / e[c];
      ratios.push_back(ratio);
      if (ratio >= kStaticRatio) s[c] = 255;
    }
  }
  if (ratios.empty()) return m;
  m.moving_ratio = Median(ratios);
  m.decided = m.moving_ratio <= kMovingSceneRatio;
  if (!m.decided) return m;

  // Compact static structures: join a rim's fragments, then keep what is
  // neither elongated (lane lines, the bonnet edge) nor a speck.
  cv::morphologyEx(is_static, is_static, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(is_static, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat interior = cv::Mat::zeros(size, CV_8U);
  const double min_side = kMinStructure * size.width, max_side = kMaxStructure * size.width;
  for (const std::vector<cv::Point>& contour : contours) {
    const cv::RotatedRect box = cv::minAreaRect(contour);
    const double long_side = std::max(box.size.width, box.size.height);
    const double short_side = std::max(1.0f, std::min(box.size.width, box.size.height));
    if (long_side < min_side || long_side > max_side || long_side / short_side > kMaxStaticAspect) continue;
    std::vector<cv::Point> hull;
    cv::convexHull(contour, hull);
    cv::fillConvexPoly(interior, hull, cv::Scalar(255));
    ++m.structures;
  }
  m.contaminated_area = cv::countNonZero(interior) / static_cast<double>(size.area());
  if (m.structures > 0) {
    // Core (the structures without their rims, 2 px) against a ring outside:
    // a drop's rim is dark by total internal reflection, which says nothing
    // about absorption.
    cv::Mat core, ring;
    cv::erode(interior, core, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
    if (cv::countNonZero(core) == 0) core = interior;
    cv::dilate(interior, ring, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
    ring &= ~interior;
    m.interior_brightness = cv::mean(mean, core)[0] / std::max(1e-6, cv::mean(mean, ring)[0]);
  }
  return m;
}

std::optional<TagDecision> DecideLens(const LensMeasures& m) {
  if (!m.decided) return std::nullopt;
  const double area = MarginConfidence(m.contaminated_area, kLensArea, kAreaScale);
  if (m.contaminated_area < kLensArea) return TagDecision{kLensKey, kClean, area};
  const double kind = std::isfinite(m.interior_brightness)
                          ? MarginConfidence(m.interior_brightness, kDirtBrightness, kBrightnessScale)
                          : 0.0;
  const bool dirt = std::isfinite(m.interior_brightness) && m.interior_brightness <= kDirtBrightness;
  return TagDecision{kLensKey, dirt ? kDirt : kRaindrops, std::min(area, kind)};
}

std::vector<MeasureReport> ReportLens(const LensMeasures& m) {
  std::vector<MeasureReport> reports;
  const double moving = MarginConfidence(m.moving_ratio, kMovingSceneRatio, 0.05);
  reports.push_back({"lens_moving_ratio", kLensKey, m.moving_ratio, {{"decided_at_most", kMovingSceneRatio}}, moving});
  if (!m.decided) return reports;
  reports.push_back({"lens_contaminated_area", kLensKey, m.contaminated_area, {{"contaminated_at_least", kLensArea}},
                     MarginConfidence(m.contaminated_area, kLensArea, kAreaScale)});
  reports.push_back({"lens_structures", kLensKey, static_cast<double>(m.structures), {}, 0.0});
  if (std::isfinite(m.interior_brightness)) {
    reports.push_back({"lens_interior_brightness", kLensKey, m.interior_brightness,
                       {{"dirt_at_most", kDirtBrightness}},
                       MarginConfidence(m.interior_brightness, kDirtBrightness, kBrightnessScale)});
  }
  return reports;
}

void LensTracker::Reset() {
  frames_.clear();
  gradients_.clear();
  sum_.release();
  gradient_sum_.release();
}

void LensTracker::Push(const AnalysisFrame& frame) {
  cv::Mat small;
  const int height = std::max(1, frame.luma.rows / 2);
  cv::resize(frame.luma, small, cv::Size(kLensWidth, height), 0, 0, cv::INTER_AREA);
  if (!frames_.empty() && frames_.front().size() != small.size()) {
    // A frame of another size (the camera changes inside the sequence): the
    // window starts again; earlier frames keep what their window measured.
    for (std::pair<std::size_t, LensMeasures>& r : Finish()) ready_.push_back(std::move(r));
    Reset();
  }
  if (sum_.empty()) {
    sum_ = cv::Mat::zeros(small.size(), CV_64F);
    gradient_sum_ = cv::Mat::zeros(small.size(), CV_64F);
  }
  cv::Mat gradient = GradientMagnitude(small), small64, gradient64;
  small.convertTo(small64, CV_64F);
  gradient.convertTo(gradient64, CV_64F);
  sum_ += small64;
  gradient_sum_ += gradient64;
  frames_.push_back(small64);
  gradients_.push_back(gradient64);
  ++pushed_;
  if (frames_.size() > static_cast<std::size_t>(kLensWindow)) {
    sum_ -= frames_.front();
    gradient_sum_ -= gradients_.front();
    frames_.pop_front();
    gradients_.pop_front();
  }
  if (frames_.size() < static_cast<std::size_t>(kLensWindow)) return;
  const double n = static_cast<double>(frames_.size());
  cv::Mat mean, edge;
  cv::Mat(sum_ / n).convertTo(mean, CV_32F);
  cv::Mat(gradient_sum_ / n).convertTo(edge, CV_32F);
  last_ = MeasureLensWindow(mean, edge);
  // The window holds frames [pushed - W, pushed): it is centred on frame
  // pushed - W + W/2 and also serves the earlier frames still waiting.
  const std::size_t centre = pushed_ - kLensWindow + kLensWindow / 2;
  for (; next_ <= centre; ++next_) ready_.emplace_back(next_, *last_);
}

std::vector<std::pair<std::size_t, LensMeasures>> LensTracker::TakeReady() {
  std::vector<std::pair<std::size_t, LensMeasures>> out;
  out.swap(ready_);
  return out;
}

std::vector<std::pair<std::size_t, LensMeasures>> LensTracker::Finish() {
  std::vector<std::pair<std::size_t, LensMeasures>> out = TakeReady();
  if (last_) {
    for (; next_ < pushed_; ++next_) out.emplace_back(next_, *last_);
  }
  next_ = pushed_;
  last_.reset();
  return out;
}

}  // namespace vo::conditions
