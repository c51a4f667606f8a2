// The per-frame measures on constructed images whose answer follows from the
// physics the thresholds rest on: known edge blur, a clipped light source
// below or above the horizon band, a scene under a known transmission.

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "loaders/condition_vocabulary.h"
#include "loaders/conditions/frame_measures.h"

namespace vo::conditions {
namespace {

// A street-like test card: grey level blocks of random size and shade
// (sharp edges, sRGB-coded), 320x192.
cv::Mat Blocks(std::uint32_t seed, int lo = 20, int hi = 230) {
  std::mt19937 rng(seed);
  cv::Mat image(192, 320, CV_8UC3, cv::Scalar(120, 120, 120));
  std::uniform_int_distribution<int> x(0, 319), y(0, 191), size(6, 40), shade(lo, hi);
  for (int k = 0; k < 220; ++k) {
    const int s = shade(rng);
    cv::rectangle(image, cv::Rect(x(rng), y(rng), size(rng), size(rng)), cv::Scalar(s, s, s), cv::FILLED);
  }
  return image;
}

std::string_view TagOf(const FrameDecisions& d, std::string_view key) {
  for (const TagDecision& t : d.tags) {
    if (t.key == key) return t.value;
  }
  return "";
}

FrameDecisions Decide(const cv::Mat& image) { return DecideFrame(MeasureFrame(PrepareAnalysisFrame(image))); }

TEST(FrameMeasures, EveryInferredTagIsInTheVocabulary) {
  for (std::string_view key : InferredTagKeys()) {
    ASSERT_FALSE(InferredTagValues(key).empty()) << key;
    for (std::string_view value : InferredTagValues(key)) {
      EXPECT_EQ(CheckConditionTag(key, value), TagCheck::kKnown) << key << "=" << value;
    }
  }
}

TEST(FrameMeasures, EdgeBlurRecoversAKnownGaussianBlur) {
  const cv::Mat sharp = Blocks(1);
  const double sharp_width = MeasureFrame(PrepareAnalysisFrame(sharp)).edge_blur_px;
  EXPECT_LT(sharp_width, 0.75);  // pixel-sharp edges: sampling and the Sobel stencil only
  for (double sigma : {1.5, 2.5}) {
    cv::Mat blurred;
    cv::GaussianBlur(sharp, blurred, cv::Size(0, 0), sigma);
    const double width = MeasureFrame(PrepareAnalysisFrame(blurred)).edge_blur_px;
    EXPECT_NEAR(width, sigma, 0.3) << "sigma " << sigma;
  }
}

TEST(FrameMeasures, AHorizontalSmearIsMotionBlur) {
  const cv::Mat sharp = Blocks(2);
  EXPECT_EQ(TagOf(Decide(sharp), kMotionBlurKey), kNo);
  // An 8 px box smear (2.5 % of the width): sigma 8 / sqrt(12) = 2.3 px.
  cv::Mat smeared;
  cv::blur(sharp, smeared, cv::Size(8, 1));
  EXPECT_EQ(TagOf(Decide(smeared), kMotionBlurKey), kYes);
  const FrameMeasures m = MeasureFrame(PrepareAnalysisFrame(smeared));
  EXPECT_GT(m.edge_blur_x_px, kMotionBlurPx);
  EXPECT_LT(m.edge_blur_y_px, kMotionBlurPx);  // edges across the smear stay sharp
  EXPECT_EQ(m.edge_blur_px, m.edge_blur_x_px);
}

TEST(FrameMeasures, AFrameWithoutEdgesHasNoMotionBlurTag) {
  const cv::Mat flat(192, 320, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_TRUE(std::isnan(MeasureFrame(PrepareAnalysisFrame(flat)).edge_blur_px));
  EXPECT_EQ(TagOf(Decide(flat), kMotionBlurKey), "");
}

TEST(FrameMeasures, ClippedSourceBelowTheHorizonBandIsGlare) {
  cv::Mat image = Blocks(3, 20, 200);
  const int r = 10;  // disc of ~314 px: 0.5 % of the frame
  cv::Mat sun = image.clone();
  cv::circle(sun, {160, 110}, r, cv::Scalar(255, 255, 255), cv::FILLED);
  const FrameMeasures m = MeasureFrame(PrepareAnalysisFrame(sun));
  EXPECT_EQ(m.glare_blobs, 1);
  EXPECT_GT(m.glare_area, kGlareArea);
  EXPECT_EQ(TagOf(DecideFrame(m), kGlareKey), kYes);
  // The same disc in the sky band: a clipped sky, not glare.
  cv::Mat sky = image.clone();
  cv::circle(sky, {160, 30}, r, cv::Scalar(255, 255, 255), cv::FILLED);
  EXPECT_EQ(TagOf(Decide(sky), kGlareKey), kNo);
  // Many glints below the line, each smaller than kGlareArea: no glare.
  cv::Mat glints = image.clone();
  for (int k = 0; k < 40; ++k) cv::circle(glints, {8 + 7 * k, 150}, 2, cv::Scalar(255, 255, 255), cv::FILLED);
  const FrameMeasures g = MeasureFrame(PrepareAnalysisFrame(glints));
  EXPECT_GT(g.clipped_area, kGlareArea);
  EXPECT_EQ(TagOf(DecideFrame(g), kGlareKey), kNo);
}

// A frame whose linear luminance is `scale` times the test card's, with the
// top third replaced by `sky` (linear), as a camera at its exposure limit sees it.
cv::Mat Exposed(double sky, double scale) {
  cv::Mat card = Blocks(4);
  cv::Mat out(card.size(), CV_8UC3);
  auto encode = [](double linear) {
    linear = std::clamp(linear, 0.0, 1.0);
    const double v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
    return cv::saturate_cast<std::uint8_t>(std::lround(255 * v));
  };
  for (int y = 0; y < card.rows; ++y) {
    for (int x = 0; x < card.cols; ++x) {
      const double v = card.at<cv::Vec3b>(y, x)[0] / 255.0;
      const double linear = y < card.rows / 3 ? sky : scale * std::pow((v + 0.055) / 1.055, 2.4);
      const std::uint8_t c = encode(linear);
      out.at<cv::Vec3b>(y, x) = {c, c, c};
    }
  }
  return out;
}

TEST(FrameMeasures, TimeOfDayFromTheSkyBandInStops) {
  // Sky one stop above middle grey: day.
  EXPECT_EQ(TagOf(Decide(Exposed(2 * kMiddleGrey, 1.0)), kTimeOfDayKey), kDay);
  // Sky 2.5 stops under middle grey: twilight.
  EXPECT_EQ(TagOf(Decide(Exposed(kMiddleGrey / std::pow(2.0, 2.5), 1.0)), kTimeOfDayKey), kDusk);
  // Sky 6 stops under and the unlit scene at the noise floor: night.
  const cv::Mat night = Exposed(kMiddleGrey / 64, 0.02);
  const FrameMeasures m = MeasureFrame(PrepareAnalysisFrame(night));
  EXPECT_GE(m.black_fraction, kNightBlackFraction);
  EXPECT_EQ(TagOf(DecideFrame(m), kTimeOfDayKey), kNight);
  // A sky band 3.5 stops under middle grey (above the 1 % black level) over
  // a scene without black areas: twilight, not night.
  const FrameMeasures dim = MeasureFrame(PrepareAnalysisFrame(Exposed(kMiddleGrey / std::pow(2.0, 3.5), 1.0)));
  EXPECT_LT(dim.upper_luminance_stops, kNightUpperStops);
  EXPECT_LT(dim.black_fraction, kNightBlackFraction);
  EXPECT_EQ(TagOf(DecideFrame(dim), kTimeOfDayKey), kDusk);
}

// Koschmieder: I = J t + A (1 - t) in linear light.
cv::Mat ThroughFog(const cv::Mat& scene, double t, double airlight) {
  cv::Mat out(scene.size(), CV_8UC3);
  for (int y = 0; y < scene.rows; ++y) {
    for (int x = 0; x < scene.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double v = scene.at<cv::Vec3b>(y, x)[c] / 255.0;
        const double j = v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
        const double i = j * t + airlight * (1 - t);
        const double e = i <= 0.0031308 ? 12.92 * i : 1.055 * std::pow(i, 1 / 2.4) - 0.055;
        out.at<cv::Vec3b>(y, x)[c] = cv::saturate_cast<std::uint8_t>(std::lround(255 * e));
      }
    }
  }
  return out;
}

TEST(FrameMeasures, FogIsLostContrastUnderAnAirlightVeil) {
  const cv::Mat scene = Blocks(5);
  const FrameMeasures clear = MeasureFrame(PrepareAnalysisFrame(scene));
  EXPECT_EQ(TagOf(DecideFrame(clear), kVisibilityKey), kClear);
  // Transmission 0.15 under a bright airlight: contrast falls far below a
  // quarter of clear weather's, the dark channel rises.
  const FrameMeasures fog = MeasureFrame(PrepareAnalysisFrame(ThroughFog(scene, 0.15, 0.8)));
  EXPECT_LT(fog.contrast, clear.contrast / 4);
  EXPECT_GE(fog.dark_channel, kHazeFreeDarkChannel);
  EXPECT_EQ(TagOf(DecideFrame(fog), kVisibilityKey), kFog);
  // A dark, flat frame has no contrast either, but no veil: not fog.
  const cv::Mat dark(192, 320, CV_8UC3, cv::Scalar(6, 6, 6));
  EXPECT_EQ(TagOf(Decide(dark), kVisibilityKey), kClear);
}

TEST(FrameMeasures, ConfidenceIsZeroOnTheThresholdAndGrowsAway) {
  EXPECT_DOUBLE_EQ(MarginConfidence(1.0, 1.0, 0.5), 0.0);
  EXPECT_NEAR(MarginConfidence(1.5, 1.0, 0.5), 1 - std::exp(-1.0), 1e-12);
  EXPECT_GT(MarginConfidence(3.0, 1.0, 0.5), MarginConfidence(2.0, 1.0, 0.5));
}

}  // namespace
}  // namespace vo::conditions
