#include "reports/figures.h"

#include <cmath>
#include <cstdint>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace vo::reports {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// Three 100 m segments with t_err 1, 2, 3 % and r_err 0.5 deg/100 m, one
// 200 m segment, none of 300 m: the boxes per length in the figure's units.
TEST(SegmentErrorBoxes, GroupsByLengthInPercentAndDegPer100m) {
  const double deg = std::acos(-1.0) / 180.0;
  std::vector<SegmentError> segments;
  for (double t : {0.03, 0.01, 0.02}) segments.push_back({0, 10, 100.0, t, 0.5 * deg / 100, 10});
  segments.push_back({0, 20, 200.0, 0.05, 1.0 * deg / 100, 10});
  const BoxChart t = SegmentErrorBoxes("t", {{"A", segments}, {"B", {}}}, {100, 200, 300}, false);
  ASSERT_EQ(t.groups, (std::vector<std::string>{"100", "200", "300"}));
  ASSERT_EQ(t.methods, (std::vector<std::string>{"A", "B"}));
  ASSERT_EQ(t.boxes.size(), 2u);
  ASSERT_TRUE(t.boxes[0][0].has_value());
  EXPECT_DOUBLE_EQ(t.boxes[0][0]->median, 2.0);
  EXPECT_DOUBLE_EQ(t.boxes[0][0]->q1, 1.5);
  EXPECT_DOUBLE_EQ(t.boxes[0][0]->q3, 2.5);
  EXPECT_EQ(t.boxes[0][0]->count, 3u);
  ASSERT_TRUE(t.boxes[0][1].has_value());
  EXPECT_DOUBLE_EQ(t.boxes[0][1]->median, 5.0);
  EXPECT_FALSE(t.boxes[0][2].has_value());
  EXPECT_FALSE(t.boxes[1][0].has_value());
  EXPECT_EQ(t.y_label, "t_err [%]");
  const BoxChart r = SegmentErrorBoxes("r", {{"A", segments}}, {100, 200}, true);
  EXPECT_NEAR(r.boxes[0][0]->median, 0.5, 1e-12);
  EXPECT_NEAR(r.boxes[0][1]->median, 1.0, 1e-12);
  EXPECT_EQ(r.y_label, "r_err [deg/100m]");
}

std::uint32_t BigEndian(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[at + i]);
  return v;
}

// One drawing, three formats: each file is what its format says, the PNG
// has png_scale pixels per point, the SVG and PDF the size in points.
TEST(RenderFigure, OneDrawingInEveryFormatAtItsSize) {
  LineChart chart;
  chart.title = "t";
  chart.series.push_back({"ground truth", {{0, 0}, {1, 1}, {2, 0}}, true, false, {}});
  chart.series.push_back({"est", {{0, 0}, {1, 1.1}, {2, 0.1}}, false, false, {0, 0.1, 0.1}});
  chart.value_label = "APE [m]";
  FigureSize size;
  size.width = 300;
  size.height = 200;
  size.png_scale = 2;
  const std::string png = RenderFigure(chart, FigureFormat::kPng, size);
  ASSERT_THAT(png, StartsWith("\x89PNG\r\n"));
  EXPECT_EQ(BigEndian(png, 16), 600u);  // IHDR width
  EXPECT_EQ(BigEndian(png, 20), 400u);  // IHDR height
  const std::string svg = RenderFigure(chart, FigureFormat::kSvg, size);
  EXPECT_THAT(svg, HasSubstr("width=\"300pt\" height=\"200pt\""));
  const std::string pdf = RenderFigure(chart, FigureFormat::kPdf, size);
  EXPECT_THAT(pdf, StartsWith("%PDF-"));
  EXPECT_THAT(pdf, HasSubstr("/MediaBox [ 0 0 300 200 ]"));
  EXPECT_EQ(FigureFormatOf("a/b.PDF"), FigureFormat::kPdf);
  EXPECT_EQ(FigureFormatOf("x.svg"), FigureFormat::kSvg);
  EXPECT_EQ(FigureFormatOf("x.png"), FigureFormat::kPng);
  EXPECT_FALSE(FigureFormatOf("x.jpg").has_value());
}

}  // namespace
}  // namespace vo::reports
