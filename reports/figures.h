#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "metrics/segment_errors.h"
#include "metrics/statistics.h"

namespace vo::reports {

// Figures drawn once with cairo and written as SVG, PDF or PNG from the same
// drawing (`vo-bench plot --out F.pdf|svg|png`, the HTML report's plots), so
// no format is written by hand. A figure is data in its own units; the
// drawing (axes, ticks, legend, colours) is decided here.

enum class FigureFormat { kSvg, kPdf, kPng };
// By extension: .svg, .pdf, .png (case-insensitive); nullopt otherwise.
std::optional<FigureFormat> FigureFormatOf(const std::filesystem::path& path);

struct LineSeries {
  std::string label;
  std::vector<std::pair<double, double>> points;
  bool reference = false;  // drawn black and dashed (the ground truth)
  bool markers = false;
  // One value per point: the line is coloured by it on a colour scale (a
  // trajectory coloured by its APE), with a colour bar. Empty: one colour.
  std::vector<double> values;
};

struct LineChart {
  std::string title, x_label, y_label;
  std::string subtitle;  // a second title line (the ATE of each estimate), when set
  std::vector<LineSeries> series;
  bool equal_aspect = false;  // one metre is as long on both axes (trajectories)
  bool y_from_zero = true;    // error curves start at 0 (ignored with equal_aspect)
  std::string value_label;    // the colour bar's label, for series with values
};

// rpg_trajectory_evaluation's relative-error box plots: one group per
// segment length, one box per method in each group.
struct BoxChart {
  std::string title, x_label, y_label;
  std::vector<std::string> groups;                      // "100", "200", ...
  std::vector<std::string> methods;                     // legend, one colour each
  std::vector<std::vector<std::optional<BoxSummary>>> boxes;  // [method][group]; nullopt: no data
};

// Per-sequence values of one metric, one column per method: every value as
// a dot (spread sideways so that equal values stay visible) over a box of
// the quartiles with the median; what a mean hides.
struct DotChart {
  std::string title, y_label;
  std::vector<std::pair<std::string, std::vector<double>>> columns;  // method, values
};

// Horizontal stacked bars, one per label: each part a share (1 = 100 %),
// positive parts stacked right of 0, negative ones left of it (a part whose
// correction made the error larger). Parts are named in a legend; an
// undefined part is left out of its bar, and a bar with none says "n/a".
// The drift attribution of the HTML report.
struct StackedBar {
  std::string label;
  std::vector<std::optional<double>> parts;  // one per part name
};
struct StackedBarChart {
  std::string title;
  std::vector<std::string> part_names;
  std::vector<StackedBar> bars;
};

// A sequence's timeline: bands of frame tags (one row per key, runs of
// frames coloured by value, a legend naming the values) above a curve
// against the frame index, with its median dashed and marked spans shaded
// and numbered. Frame f covers [f, f + 1) on the x axis, so bands and spans
// end at the plot's edge. Where the error grows in the HTML report.
struct TimelineRun {
  double first = 0, last = 0;  // frame indices, inclusive
  std::string value;
};
struct TimelineBand {
  std::string key;
  std::vector<TimelineRun> runs;
};
struct TimelineMark {
  double first = 0, last = 0;
  std::string label;  // "1", "2"...
};
struct TimelineChart {
  std::string title, y_label;
  std::vector<TimelineBand> bands;
  std::vector<std::pair<double, double>> curve;  // frame, value; a non-finite value breaks the curve
  std::optional<double> median;
  std::vector<TimelineMark> marks;
  // The y axis reaches at least this far, so that a curve of rounding noise
  // (an exact estimate) draws flat on 0 instead of being stretched to fill it.
  double min_y_range = 0;
};

using Figure = std::variant<LineChart, BoxChart, DotChart, StackedBarChart, TimelineChart>;

// The box chart of relative errors per segment length and method, as
// rpg_trajectory_evaluation draws it: for each length of `lengths_m`, one box
// per method over its segments of that length, t_err in % (r_err in
// deg/100 m with `rotation`). `vo-bench plot box` and the HTML report.
BoxChart SegmentErrorBoxes(const std::string& title,
                           const std::vector<std::pair<std::string, std::vector<SegmentError>>>& methods,
                           const std::vector<double>& lengths_m, bool rotation);

// Size in points (1/72 inch): the page of a PDF, the user units of an SVG;
// a PNG gets `png_scale` pixels per point.
struct FigureSize {
  double width = 480, height = 360;
  double png_scale = 2;
};

// The size that fits these figures at `width`: one bar row per bar, a
// legend row per wrap, one band per tag key and a curve of fixed height.
FigureSize NaturalSize(const StackedBarChart& chart, double width = 560);
FigureSize NaturalSize(const TimelineChart& chart, double width = 900);

// The figure as a complete file in `format` (bytes of the SVG, PDF or PNG).
std::string RenderFigure(const Figure& figure, FigureFormat format, const FigureSize& size = {});
// Writes it atomically; throws InputError naming the file and the system's
// reason when it cannot be written.
void WriteFigure(const std::filesystem::path& path, const Figure& figure, FigureFormat format,
                 const FigureSize& size = {});

// The colour of series i, the same in every figure and legend ("#1f77b4"...).
const char* SeriesColor(std::size_t i);
// The fill of a tag value in timelines ("#27325e" for night...): fixed for
// the vocabulary's values, so that night is dark in every report; the
// neutral values (no, clean, clear) share one light grey.
const char* TagValueColor(const std::string& key, const std::string& value);

}  // namespace vo::reports
