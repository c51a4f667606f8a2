#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metrics/segment_errors.h"
#include "metrics/trajectory.h"

namespace vo::reports {

struct PlotSeries {
  std::string label;  // escaped here
  std::vector<std::pair<double, double>> points;
  bool reference = false;  // drawn black and dashed (the ground truth)
  bool markers = false;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  std::string subtitle;  // a second title line (the ATE of each estimate), when set
  int width = 420, height = 320;
  bool equal_aspect = false;  // one metre is as long on both axes (trajectories)
};

// An inline <svg> element (no external references), with axes, ticks and a
// legend; labels are HTML-escaped. Reference series (the ground truth) are
// drawn last, on top, so that an estimate lying on them cannot hide them.
std::string LinePlotSvg(const std::vector<PlotSeries>& series, const PlotOptions& options);

// Top-down (x right, z forward in camera-0 axes) view of GT and each method's
// estimate, as given (the caller re-bases and aligns), each thinned to at most
// `max_points` points.
std::string TrajectorySvg(const std::string& title, const Trajectory& gt,
                          const std::vector<std::pair<std::string, Trajectory>>& estimates, std::size_t max_points = 800,
                          const std::string& subtitle = "");

// Per-sequence values of one metric, one column per method: every value as
// a dot (spread sideways so that equal values stay visible) over a box of
// the quartiles with the median; what a mean hides (imported results have
// nothing else to plot).
std::string DistributionSvg(const std::string& title, const std::string& y_label,
                            const std::vector<std::pair<std::string, std::vector<double>>>& methods);

// Per-length error curves (t_err in % or r_err in deg/100 m against segment
// length), one line per method, from pooled LengthErrors.
std::string PerLengthSvg(const std::string& title, bool rotation,
                         const std::vector<std::pair<std::string, std::vector<LengthErrors>>>& methods);

// Horizontal stacked bars, one per label: each part a share (1 = 100 %),
// positive parts stacked right of 0, negative ones left of it (a part whose
// correction made the error larger). Parts are named in a legend; an
// undefined part is left out of its bar and the bar is marked "n/a" when all are.
struct StackedBar {
  std::string label;
  std::vector<std::optional<double>> parts;  // one per part name
};
std::string StackedBarsSvg(const std::string& title, const std::vector<std::string>& part_names,
                           const std::vector<StackedBar>& bars, int width = 560);

// A sequence's timeline: bands of frame tags (one row per key, runs of
// frames coloured by value; a legend names the values) above a curve of the
// error growth against the frame index, with the median dashed and marked
// spans shaded and numbered.
struct TimelineRun {
  double first = 0, last = 0;  // frame indices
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
struct TimelineOptions {
  std::string title, y_label;
  int width = 900;
  int curve_height = 150;
  // The curve's y axis reaches at least this far, so that a curve of
  // rounding noise (an exact estimate) draws flat on 0 instead of being
  // stretched to fill the plot.
  double min_y_range = 0;
};
std::string TimelineSvg(const std::vector<TimelineBand>& bands, const std::vector<std::pair<double, double>>& curve,
                        std::optional<double> median, const std::vector<TimelineMark>& marks,
                        const TimelineOptions& options);
// The fill of a tag value in timelines (fixed for the vocabulary's values, so
// that night is dark in every report).
const char* TagValueColor(const std::string& key, const std::string& value);

// The colour of series i (the same in every plot and legend).
const char* SeriesColor(std::size_t i);

}  // namespace vo::reports
