// Lens contamination on constructed clips: a textured scene that moves
// through the view (a diagonal drift of 3 px per frame at 320 px), with
// static dirt (dark, absorbing blobs) or drops (clear discs that show a
// blurred, flipped view of what is behind them, with a darker rim) on the
// lens, or with a clean lens; and a standing camera.

#include <random>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "loaders/conditions/lens_contamination.h"

namespace vo::conditions {
namespace {

enum class Lens { kClean, kDirt, kDrops };

cv::Mat World() {
  std::mt19937 rng(7);
  cv::Mat world(600, 900, CV_8UC3, cv::Scalar(110, 110, 110));
  std::uniform_int_distribution<int> x(0, 899), y(0, 599), size(6, 40), shade(30, 220);
  for (int k = 0; k < 2500; ++k) {
    const int s = shade(rng);
    cv::rectangle(world, cv::Rect(x(rng), y(rng), size(rng), size(rng)), cv::Scalar(s, s, s), cv::FILLED);
  }
  return world;
}

const std::vector<cv::Point> kSpots = {{50, 40}, {140, 60}, {250, 50}, {80, 130}, {200, 140}, {280, 160}};
constexpr int kSpotRadius = 12;

cv::Mat Frame(const cv::Mat& world, int k, Lens lens, int step) {
  cv::Mat frame = world(cv::Rect(20 + step * k, 20 + step * k, 320, 192)).clone();
  for (const cv::Point& p : kSpots) {
    cv::Mat mask = cv::Mat::zeros(frame.size(), CV_8U);
    cv::circle(mask, p, kSpotRadius, cv::Scalar(255), cv::FILLED);
    if (lens == Lens::kDirt) {
      cv::Mat dirt = frame.clone();
      cv::circle(dirt, p, kSpotRadius, cv::Scalar(25, 35, 45), cv::FILLED);
      cv::addWeighted(frame, 0.15, dirt, 0.85, 0, dirt);
      dirt.copyTo(frame, mask);
    } else if (lens == Lens::kDrops) {
      const cv::Rect box(p.x - kSpotRadius, p.y - kSpotRadius, 2 * kSpotRadius + 1, 2 * kSpotRadius + 1);
      cv::Mat inside;
      cv::GaussianBlur(frame(box), inside, cv::Size(0, 0), 3.0);
      cv::flip(inside, inside, -1);
      inside.copyTo(frame(box), mask(box));
      cv::circle(frame, p, kSpotRadius, cv::Scalar(60, 60, 60), 2, cv::LINE_AA);
    }
  }
  return frame;
}

std::vector<std::pair<std::size_t, LensMeasures>> Track(Lens lens, int frames, int step = 3) {
  const cv::Mat world = World();
  LensTracker tracker;
  std::vector<std::pair<std::size_t, LensMeasures>> out;
  for (int k = 0; k < frames; ++k) {
    tracker.Push(PrepareAnalysisFrame(Frame(world, k, lens, step)));
    for (auto& r : tracker.TakeReady()) out.push_back(r);
  }
  for (auto& r : tracker.Finish()) out.push_back(r);
  return out;
}

std::string_view Verdict(const LensMeasures& m) {
  const std::optional<TagDecision> d = DecideLens(m);
  return d ? d->value : std::string_view("undecided");
}

TEST(LensContamination, EveryFrameGetsTheMeasuresOfItsWindowInOrder) {
  const auto measured = Track(Lens::kClean, kLensWindow + 7);
  ASSERT_EQ(measured.size(), static_cast<std::size_t>(kLensWindow + 7));
  for (std::size_t i = 0; i < measured.size(); ++i) EXPECT_EQ(measured[i].first, i);
}

TEST(LensContamination, AClipShorterThanTheWindowIsNotMeasured) {
  EXPECT_TRUE(Track(Lens::kDirt, kLensWindow - 1).empty());
}

TEST(LensContamination, CleanDirtAndDrops) {
  for (const auto& [lens, expected] : std::vector<std::pair<Lens, std::string_view>>{
           {Lens::kClean, kClean}, {Lens::kDirt, kDirt}, {Lens::kDrops, kRaindrops}}) {
    const auto measured = Track(lens, kLensWindow + 4);
    for (const auto& [frame, m] : measured) {
      EXPECT_TRUE(m.decided) << "frame " << frame;
      EXPECT_EQ(Verdict(m), expected) << "frame " << frame << ": area " << m.contaminated_area << ", brightness "
                                      << m.interior_brightness;
    }
    if (lens != Lens::kClean) {
      // Six spots of radius 12 on 320x192: 4.4 % of the view.
      EXPECT_GT(measured.front().second.contaminated_area, kLensArea);
      EXPECT_GE(measured.front().second.structures, 3);
    }
  }
}

TEST(LensContamination, AStandingCameraDecidesNothing) {
  for (const auto& [frame, m] : Track(Lens::kDirt, kLensWindow, 0)) {
    EXPECT_FALSE(m.decided) << "frame " << frame;
    EXPECT_EQ(Verdict(m), "undecided");
  }
}

}  // namespace
}  // namespace vo::conditions
