#include "reports/figures.h"

#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "metrics/protocol.h"
#include "util/output_file.h"

namespace vo::reports {
namespace {

struct Rgb {
  double r, g, b;
};

Rgb FromHex(const char* hex) {
  unsigned v = 0;
  std::sscanf(hex + 1, "%6x", &v);
  return {((v >> 16) & 0xff) / 255.0, ((v >> 8) & 0xff) / 255.0, (v & 0xff) / 255.0};
}

void SetColor(cairo_t* cr, const Rgb& c, double alpha = 1) { cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha); }

// The viridis colour map at t in [0, 1] (matplotlib's default, what evo
// colours APE with), from 9 of its entries, interpolated linearly.
Rgb Viridis(double t) {
  static const std::array<Rgb, 9> stops = {{{0.267, 0.005, 0.329},
                                            {0.283, 0.141, 0.458},
                                            {0.254, 0.265, 0.530},
                                            {0.207, 0.372, 0.553},
                                            {0.164, 0.471, 0.558},
                                            {0.128, 0.567, 0.551},
                                            {0.135, 0.659, 0.518},
                                            {0.267, 0.749, 0.441},
                                            {0.993, 0.906, 0.144}}};
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * (stops.size() - 1);
  const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(t), stops.size() - 2);
  const double f = t - static_cast<double>(i);
  return {stops[i].r + f * (stops[i + 1].r - stops[i].r), stops[i].g + f * (stops[i + 1].g - stops[i].g),
          stops[i].b + f * (stops[i + 1].b - stops[i].b)};
}

// 1, 2, 5 x 10^k tick step for about `target` ticks over span.
double TickStep(double span, int target) {
  if (!(span > 0)) return 1;
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double norm = raw / mag;
  return (norm < 1.5 ? 1 : norm < 3.5 ? 2 : norm < 7.5 ? 5 : 10) * mag;
}

std::string TickLabel(double v, double step) {
  if (std::abs(v) < step * 1e-6) v = 0;  // no "-0"
  char b[32];
  if (step >= 1) {
    std::snprintf(b, sizeof b, "%.0f", v);
  } else {
    const int decimals = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
  }
  return b;
}

const char* const kFont = "DejaVu Sans";

void Font(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

double TextWidth(cairo_t* cr, const std::string& text) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, text.c_str(), &e);
  return e.x_advance;
}

// anchor: 0 left, 0.5 centre, 1 right of x; y is the baseline.
void Text(cairo_t* cr, double x, double y, const std::string& text, double anchor = 0) {
  cairo_move_to(cr, x - anchor * TextWidth(cr, text), y);
  cairo_show_text(cr, text.c_str());
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void Add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

// Where the data lands on the page.
struct Frame {
  double left, top, width, height;
  Range x, y;
  double X(double v) const { return left + (v - x.lo) / (x.hi - x.lo) * width; }
  double Y(double v) const { return top + height - (v - y.lo) / (y.hi - y.lo) * height; }
};

struct LegendItem {
  std::string label;
  Rgb color;
  bool dashed;
  bool box = false;  // a filled square (bars, bands) instead of a line
};

// Legend items flow in rows under the title; returns the y below them.
double DrawLegend(cairo_t* cr, const std::vector<LegendItem>& items, double width, double y) {
  Font(cr, 9.5);
  double x = 8;
  const double row = 13;
  if (!items.empty()) y += row;
  for (const LegendItem& item : items) {
    const double w = 26 + TextWidth(cr, item.label);
    if (x > 8 && x + w > width - 6) x = 8, y += row;
    SetColor(cr, item.color);
    if (item.box) {
      cairo_rectangle(cr, x + 3, y - 9, 10, 10);
      cairo_fill_preserve(cr);
      SetColor(cr, {0.75, 0.75, 0.75});
      cairo_set_line_width(cr, 0.5);
      cairo_stroke(cr);
    } else {
      cairo_set_line_width(cr, 2);
      if (item.dashed) {
        const double dash[] = {5, 3};
        cairo_set_dash(cr, dash, 2, 0);
      }
      cairo_move_to(cr, x, y - 3.5);
      cairo_line_to(cr, x + 16, y - 3.5);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
    SetColor(cr, {0.2, 0.2, 0.2});
    Text(cr, x + 20, y, item.label);
    x += w + 8;
  }
  return y;
}

// The title and, when given, a second line under it; returns the y below.
double DrawTitle(cairo_t* cr, const std::string& title, const std::string& subtitle = "") {
  Font(cr, 11.5, true);
  SetColor(cr, {0.11, 0.14, 0.19});
  Text(cr, 8, 16, title);
  if (subtitle.empty()) return 18;
  Font(cr, 9.5);
  SetColor(cr, {0.36, 0.39, 0.45});
  Text(cr, 8, 30, subtitle);
  return 32;
}

// Grid, ticks, the frame and the axis labels.
void DrawAxes(cairo_t* cr, const Frame& f, const std::string& x_label, const std::string& y_label, double page_height,
              bool x_ticks = true) {
  Font(cr, 9);
  cairo_set_line_width(cr, 0.8);
  const double xs = TickStep(f.x.hi - f.x.lo, 5), ys = TickStep(f.y.hi - f.y.lo, 5);
  if (x_ticks) {
    for (double t = std::ceil(f.x.lo / xs) * xs; t <= f.x.hi + xs * 1e-9; t += xs) {
      SetColor(cr, {0.925, 0.937, 0.957});
      cairo_move_to(cr, f.X(t), f.top);
      cairo_line_to(cr, f.X(t), f.top + f.height);
      cairo_stroke(cr);
      SetColor(cr, {0.36, 0.39, 0.45});
      Text(cr, f.X(t), f.top + f.height + 12, TickLabel(t, xs), 0.5);
    }
  }
  for (double t = std::ceil(f.y.lo / ys) * ys; t <= f.y.hi + ys * 1e-9; t += ys) {
    SetColor(cr, {0.925, 0.937, 0.957});
    cairo_move_to(cr, f.left, f.Y(t));
    cairo_line_to(cr, f.left + f.width, f.Y(t));
    cairo_stroke(cr);
    SetColor(cr, {0.36, 0.39, 0.45});
    Text(cr, f.left - 4, f.Y(t) + 3, TickLabel(t, ys), 1);
  }
  SetColor(cr, {0.53, 0.53, 0.53});
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_stroke(cr);
  Font(cr, 10);
  SetColor(cr, {0.2, 0.2, 0.2});
  Text(cr, f.left + f.width / 2, page_height - 6, x_label, 0.5);
  cairo_save(cr);
  cairo_translate(cr, 12, f.top + f.height / 2);
  cairo_rotate(cr, -std::numbers::pi / 2);
  Text(cr, 0, 0, y_label, 0.5);
  cairo_restore(cr);
}

// The widest y tick label, for the left margin.
double YTickWidth(cairo_t* cr, const Range& y) {
  Font(cr, 9);
  const double ys = TickStep(y.hi - y.lo, 5);
  double widest = 0;
  for (double t = std::ceil(y.lo / ys) * ys; t <= y.hi + ys * 1e-9; t += ys) {
    widest = std::max(widest, TextWidth(cr, TickLabel(t, ys)));
  }
  return widest;
}

void DrawLineChart(cairo_t* cr, const LineChart& chart, double width, double height) {
  double top = DrawTitle(cr, chart.title, chart.subtitle);
  std::vector<LegendItem> legend;
  std::size_t color = 0;
  std::vector<Rgb> colors;
  bool any_values = false;
  Range values;
  for (const LineSeries& s : chart.series) {
    const Rgb c = s.reference ? Rgb{0.07, 0.07, 0.07} : FromHex(SeriesColor(color++));
    colors.push_back(c);
    if (!s.values.empty()) {
      any_values = true;
      for (double v : s.values) values.Add(v);
    } else {
      legend.push_back({s.label, c, s.reference});
    }
  }
  top = DrawLegend(cr, legend, width, top) + 10;

  Range x, y;
  for (const LineSeries& s : chart.series) {
    for (const auto& [px, py] : s.points) {
      if (std::isfinite(px) && std::isfinite(py)) x.Add(px), y.Add(py);
    }
  }
  if (x.empty()) x = {0, 1}, y = {0, 1};
  // One x value (a per-length curve with only the 100 m segments): half its
  // size either side, so that the ticks read 60 .. 140 m, not 99.6 .. 100.4.
  if (x.hi - x.lo < 1e-9) {
    const double half = std::max(0.5, 0.5 * std::abs(x.lo));
    x.lo -= half, x.hi += half;
  }
  if (y.hi - y.lo < 1e-9) y.lo -= 0.5, y.hi += 0.5;
  if (!chart.equal_aspect && chart.y_from_zero) y.lo = std::min(y.lo, 0.0);
  const double mx = (x.hi - x.lo) * 0.04, my = (y.hi - y.lo) * 0.04;
  x.lo -= mx, x.hi += mx, y.hi += my;
  if (chart.equal_aspect || !chart.y_from_zero) y.lo -= my;

  const double bar = any_values ? 58 : 0;  // the colour bar with its ticks
  Frame f;
  f.left = 22 + YTickWidth(cr, y) + 6;
  f.top = top;
  f.width = width - f.left - 12 - bar;
  f.height = height - top - 34;
  if (chart.equal_aspect) {
    const double sx = f.width / (x.hi - x.lo), sy = f.height / (y.hi - y.lo);
    if (sx < sy) {
      const double extra = f.height / sx - (y.hi - y.lo);
      y.lo -= extra / 2, y.hi += extra / 2;
    } else {
      const double extra = f.width / sy - (x.hi - x.lo);
      x.lo -= extra / 2, x.hi += extra / 2;
    }
  }
  f.x = x;
  f.y = y;
  DrawAxes(cr, f, chart.x_label, chart.y_label, height);

  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  const double value_span = values.empty() || values.hi - values.lo < 1e-12 ? 1 : values.hi - values.lo;
  // Colours follow the legend order; references (the ground truth) are drawn
  // last, on top, so that an estimate lying on them cannot hide them; under
  // a line coloured by its values (APE) they go first, or they would hide
  // the colours where the estimate is good.
  std::vector<std::size_t> draw_order;
  for (bool reference : {any_values, !any_values}) {
    for (std::size_t k = 0; k < chart.series.size(); ++k) {
      if (chart.series[k].reference == reference) draw_order.push_back(k);
    }
  }
  for (std::size_t k : draw_order) {
    const LineSeries& s = chart.series[k];
    const bool coloured = !s.values.empty() && s.values.size() == s.points.size();
    cairo_set_line_width(cr, s.reference ? 1.4 : coloured ? 2.2 : 1.3);
    if (s.reference) {
      const double dash[] = {5, 3};
      cairo_set_dash(cr, dash, 2, 0);
    }
    bool open = false;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      const auto [px, py] = s.points[i];
      if (!std::isfinite(px) || !std::isfinite(py)) {
        open = false;
        continue;
      }
      if (coloured && open) {
        const double v = 0.5 * (s.values[i - 1] + s.values[i]);
        SetColor(cr, Viridis((v - values.lo) / value_span));
        cairo_line_to(cr, f.X(px), f.Y(py));
        cairo_stroke(cr);
      }
      if (coloured || !open) cairo_move_to(cr, f.X(px), f.Y(py));
      if (!coloured && open) cairo_line_to(cr, f.X(px), f.Y(py));
      open = true;
    }
    if (!coloured) {
      SetColor(cr, colors[k]);
      cairo_stroke(cr);
    } else {
      cairo_new_path(cr);
    }
    cairo_set_dash(cr, nullptr, 0, 0);
    if (s.markers) {
      SetColor(cr, colors[k]);
      for (const auto& [px, py] : s.points) {
        if (!std::isfinite(px) || !std::isfinite(py)) continue;
        cairo_new_sub_path(cr);
        cairo_arc(cr, f.X(px), f.Y(py), 2.3, 0, 2 * std::numbers::pi);
      }
      cairo_fill(cr);
    }
  }
  cairo_restore(cr);

  if (any_values) {
    // The colour bar: the scale's range from bottom (low) to top (high).
    const double bx = f.left + f.width + 12, bw = 10;
    const int steps = 64;
    for (int i = 0; i < steps; ++i) {
      SetColor(cr, Viridis((i + 0.5) / steps));
      const double y0 = f.top + f.height * (1 - static_cast<double>(i + 1) / steps);
      cairo_rectangle(cr, bx, y0, bw, f.height / steps + 0.3);
      cairo_fill(cr);
    }
    SetColor(cr, {0.53, 0.53, 0.53});
    cairo_set_line_width(cr, 0.8);
    cairo_rectangle(cr, bx, f.top, bw, f.height);
    cairo_stroke(cr);
    Font(cr, 9);
    SetColor(cr, {0.36, 0.39, 0.45});
    Range v = values;
    if (v.empty()) v = {0, 1};
    const double vs = TickStep(value_span, 4);
    for (double t = std::ceil(v.lo / vs) * vs; t <= v.hi + vs * 1e-9; t += vs) {
      const double ty = f.top + f.height * (1 - (t - v.lo) / value_span);
      Text(cr, bx + bw + 3, ty + 3, TickLabel(t, vs));
    }
    Font(cr, 10);
    SetColor(cr, {0.2, 0.2, 0.2});
    cairo_save(cr);
    cairo_translate(cr, width - 4, f.top + f.height / 2);
    cairo_rotate(cr, -std::numbers::pi / 2);
    Text(cr, 0, 0, chart.value_label, 0.5);
    cairo_restore(cr);
  }
}

void DrawBoxChart(cairo_t* cr, const BoxChart& chart, double width, double height) {
  double top = DrawTitle(cr, chart.title);
  std::vector<LegendItem> legend;
  for (std::size_t m = 0; m < chart.methods.size(); ++m) legend.push_back({chart.methods[m], FromHex(SeriesColor(m)), false});
  top = DrawLegend(cr, legend, width, top) + 10;
  Range y;
  y.Add(0);
  for (const auto& row : chart.boxes) {
    for (const std::optional<BoxSummary>& b : row) {
      if (b) y.Add(b->whisker_high), y.Add(b->whisker_low);
    }
  }
  if (y.hi - y.lo < 1e-12) y.hi = y.lo + 1;
  y.hi += (y.hi - y.lo) * 0.05;
  Frame f;
  f.left = 22 + YTickWidth(cr, y) + 6;
  f.top = top;
  f.width = width - f.left - 12;
  f.height = height - top - 34;
  const double groups = static_cast<double>(std::max<std::size_t>(1, chart.groups.size()));
  f.x = {0, groups};
  f.y = y;
  DrawAxes(cr, f, chart.x_label, chart.y_label, height, false);
  Font(cr, 9);
  SetColor(cr, {0.36, 0.39, 0.45});
  for (std::size_t g = 0; g < chart.groups.size(); ++g) Text(cr, f.X(static_cast<double>(g) + 0.5), f.top + f.height + 12, chart.groups[g], 0.5);
  const double methods = static_cast<double>(std::max<std::size_t>(1, chart.methods.size()));
  const double slot = 0.8 / methods;  // of a group's width
  cairo_set_line_width(cr, 1);
  for (std::size_t m = 0; m < chart.boxes.size(); ++m) {
    const Rgb c = FromHex(SeriesColor(m));
    for (std::size_t g = 0; g < chart.boxes[m].size() && g < chart.groups.size(); ++g) {
      const std::optional<BoxSummary>& b = chart.boxes[m][g];
      if (!b) continue;
      const double centre = static_cast<double>(g) + 0.1 + slot * (static_cast<double>(m) + 0.5);
      const double half = 0.35 * slot;
      const double x0 = f.X(centre - half), x1 = f.X(centre + half), xc = f.X(centre);
      SetColor(cr, c, 0.25);
      cairo_rectangle(cr, x0, f.Y(b->q3), x1 - x0, f.Y(b->q1) - f.Y(b->q3));
      cairo_fill_preserve(cr);
      SetColor(cr, c);
      cairo_stroke(cr);
      cairo_move_to(cr, xc, f.Y(b->q3));
      cairo_line_to(cr, xc, f.Y(b->whisker_high));
      cairo_move_to(cr, xc, f.Y(b->q1));
      cairo_line_to(cr, xc, f.Y(b->whisker_low));
      const double cap = 0.5 * (x1 - x0);
      cairo_move_to(cr, xc - cap / 2, f.Y(b->whisker_high));
      cairo_line_to(cr, xc + cap / 2, f.Y(b->whisker_high));
      cairo_move_to(cr, xc - cap / 2, f.Y(b->whisker_low));
      cairo_line_to(cr, xc + cap / 2, f.Y(b->whisker_low));
      cairo_stroke(cr);
      cairo_set_line_width(cr, 2);
      cairo_move_to(cr, x0, f.Y(b->median));
      cairo_line_to(cr, x1, f.Y(b->median));
      cairo_stroke(cr);
      cairo_set_line_width(cr, 1);
    }
  }
}

void DrawDotChart(cairo_t* cr, const DotChart& chart, double width, double height) {
  const double top = DrawTitle(cr, chart.title) + 12;
  Range y;
  y.Add(0);
  for (const auto& [name, values] : chart.columns) {
    for (double v : values) y.Add(v);
  }
  if (y.hi - y.lo < 1e-12) y.hi = y.lo + 1;
  y.hi += (y.hi - y.lo) * 0.05;
  Frame f;
  f.left = 22 + YTickWidth(cr, y) + 6;
  f.top = top;
  f.width = width - f.left - 12;
  f.height = height - top - 46;
  const double columns = static_cast<double>(std::max<std::size_t>(1, chart.columns.size()));
  f.x = {0, columns};
  f.y = y;
  DrawAxes(cr, f, "", chart.y_label, height, false);
  const double column_width = f.width / columns;
  for (std::size_t m = 0; m < chart.columns.size(); ++m) {
    const auto& [name, raw] = chart.columns[m];
    std::vector<double> values;
    for (double v : raw) {
      if (std::isfinite(v)) values.push_back(v);
    }
    const double cx = f.X(static_cast<double>(m) + 0.5);
    const Rgb c = FromHex(SeriesColor(m));
    Font(cr, 9);
    SetColor(cr, {0.36, 0.39, 0.45});
    Text(cr, cx, f.top + f.height + 12, name.size() > 14 ? name.substr(0, 13) + "\u2026" : name, 0.5);
    Text(cr, cx, f.top + f.height + 24, "n=" + std::to_string(values.size()), 0.5);
    const std::optional<BoxSummary> box = ComputeBoxSummary(values);
    if (!box) continue;
    const double half = std::min(30.0, column_width * 0.3);
    cairo_set_line_width(cr, 1);
    SetColor(cr, c, 0.15);
    cairo_rectangle(cr, cx - half, f.Y(box->q3), 2 * half, std::max(0.5, f.Y(box->q1) - f.Y(box->q3)));
    cairo_fill_preserve(cr);
    SetColor(cr, c);
    cairo_stroke(cr);
    cairo_set_line_width(cr, 2);
    cairo_move_to(cr, cx - half, f.Y(box->median));
    cairo_line_to(cr, cx + half, f.Y(box->median));
    cairo_stroke(cr);
    // Dots spread over the column by a fixed pattern (no randomness: the
    // same store draws the same figure).
    SetColor(cr, c, 0.7);
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double offset = (static_cast<double>((i * 7) % 11) / 10.0 - 0.5) * 2 * half * 0.8;
      cairo_new_sub_path(cr);
      cairo_arc(cr, cx + offset, f.Y(values[i]), 2.2, 0, 2 * std::numbers::pi);
    }
    cairo_fill(cr);
  }
}

const Rgb kGrid{0.925, 0.937, 0.957};
const Rgb kTick{0.36, 0.39, 0.45};
const Rgb kInk{0.2, 0.2, 0.2};

// A label cut to `max_width` points, with an ellipsis.
std::string Fit(cairo_t* cr, const std::string& text, double max_width) {
  if (TextWidth(cr, text) <= max_width) return text;
  std::string cut = text;
  while (!cut.empty() && TextWidth(cr, cut + "\u2026") > max_width) {
    cut.pop_back();
    while (!cut.empty() && (static_cast<unsigned char>(cut.back()) & 0xc0) == 0x80) cut.pop_back();  // whole UTF-8 characters
  }
  return cut + "\u2026";
}

constexpr double kBarHeight = 16, kBarGap = 8;

void DrawStackedBars(cairo_t* cr, const StackedBarChart& chart, double width, double height) {
  double top = DrawTitle(cr, chart.title);
  std::vector<LegendItem> legend;
  for (std::size_t k = 0; k < chart.part_names.size(); ++k) {
    legend.push_back({chart.part_names[k], FromHex(SeriesColor(k)), false, true});
  }
  top = DrawLegend(cr, legend, width, top) + 12;
  Range x;  // shares; at least 0..100 %
  x.Add(0), x.Add(1);
  for (const StackedBar& b : chart.bars) {
    double negative = 0, positive = 0;
    for (const std::optional<double>& p : b.parts) {
      if (p && std::isfinite(*p)) (*p < 0 ? negative : positive) += *p;
    }
    x.Add(negative), x.Add(positive);
  }
  Font(cr, 9.5);
  double labels = 0;
  for (const StackedBar& b : chart.bars) labels = std::max(labels, TextWidth(cr, b.label));
  Frame f;
  f.left = 8 + std::min(labels, width * 0.4) + 8;
  f.top = top;
  f.width = width - f.left - 16;
  f.height = std::max(1.0, height - top - 30);
  f.x = x;
  f.y = {0, 1};
  Font(cr, 9);
  cairo_set_line_width(cr, 0.8);
  const double step = TickStep((x.hi - x.lo) * 100, 5) / 100;
  for (double t = std::ceil(x.lo / step) * step; t <= x.hi + step * 1e-9; t += step) {
    SetColor(cr, kGrid);
    cairo_move_to(cr, f.X(t), f.top - 4);
    cairo_line_to(cr, f.X(t), f.top + f.height);
    cairo_stroke(cr);
    SetColor(cr, kTick);
    Text(cr, f.X(t), f.top + f.height + 12, TickLabel(t * 100, step * 100) + "%", 0.5);
  }
  for (std::size_t i = 0; i < chart.bars.size(); ++i) {
    const StackedBar& b = chart.bars[i];
    const double y = f.top + static_cast<double>(i) * (kBarHeight + kBarGap);
    Font(cr, 9.5);
    SetColor(cr, kInk);
    Text(cr, f.left - 6, y + kBarHeight - 4, Fit(cr, b.label, f.left - 14), 1);
    double positive = 0, negative = 0;
    bool any = false;
    for (std::size_t k = 0; k < b.parts.size(); ++k) {
      if (!b.parts[k] || !std::isfinite(*b.parts[k])) continue;
      any = true;
      const double v = *b.parts[k];
      const double from = v >= 0 ? positive : negative + v;
      SetColor(cr, FromHex(SeriesColor(k)));
      cairo_rectangle(cr, f.X(from), y, f.X(from + std::abs(v)) - f.X(from), kBarHeight);
      cairo_fill(cr);
      (v >= 0 ? positive : negative) += v;
    }
    if (!any) {
      Font(cr, 9);
      SetColor(cr, kTick);
      Text(cr, f.X(0) + 4, y + kBarHeight - 4, "n/a (nothing to attribute)");
    }
  }
  SetColor(cr, {0.33, 0.33, 0.33});
  cairo_set_line_width(cr, 1);
  cairo_move_to(cr, f.X(0), f.top - 4);
  cairo_line_to(cr, f.X(0), f.top + f.height);
  cairo_stroke(cr);
}

// Where a timeline's parts go: the legend of tag values under the title,
// then the bands, then the curve. Text widths need the context, so the
// natural size lays out on a scratch one.
struct TimelineLayout {
  struct Entry {
    Rgb color;
    std::string label;
    double x, y;
  };
  std::vector<Entry> legend;
  double bands_top = 0, curve_top = 0;
};
constexpr double kBandHeight = 11, kBandGap = 3, kCurveHeight = 150, kTimelineBottom = 36, kTimelineLeft = 96;

TimelineLayout LayOutTimeline(cairo_t* cr, const TimelineChart& chart, double width) {
  // One legend entry per colour ("key=value"); the neutral values (no,
  // clean, clear) as one entry.
  const std::string neutral = TagValueColor("", "no");
  std::vector<std::pair<std::string, std::string>> entries;  // colour, label
  bool any_neutral = false;
  for (const TimelineBand& b : chart.bands) {
    for (const TimelineRun& r : b.runs) {
      const std::string color = TagValueColor(b.key, r.value);
      if (color == neutral) {
        any_neutral = true;
        continue;
      }
      const std::pair<std::string, std::string> entry{color, b.key + "=" + r.value};
      if (std::find(entries.begin(), entries.end(), entry) == entries.end()) entries.push_back(entry);
    }
  }
  if (any_neutral) entries.emplace_back(neutral, "no / clean / clear");
  TimelineLayout layout;
  Font(cr, 9.5);
  double x = 8, y = 34;
  for (const auto& [color, label] : entries) {
    const double w = 22 + TextWidth(cr, label);
    if (x > 8 && x + w > width - 6) x = 8, y += 14;
    layout.legend.push_back({FromHex(color.c_str()), label, x, y});
    x += w;
  }
  layout.bands_top = entries.empty() ? 28 : y + 8;
  layout.curve_top = layout.bands_top + static_cast<double>(chart.bands.size()) * (kBandHeight + kBandGap) + 6;
  return layout;
}

void DrawTimeline(cairo_t* cr, const TimelineChart& chart, double width, double height) {
  DrawTitle(cr, chart.title);
  const TimelineLayout layout = LayOutTimeline(cr, chart, width);
  Font(cr, 9.5);
  for (const TimelineLayout::Entry& e : layout.legend) {
    SetColor(cr, e.color);
    cairo_rectangle(cr, e.x, e.y - 9, 10, 10);
    cairo_fill_preserve(cr);
    SetColor(cr, {0.75, 0.75, 0.75});
    cairo_set_line_width(cr, 0.5);
    cairo_stroke(cr);
    SetColor(cr, kInk);
    Text(cr, e.x + 13, e.y, e.label);
  }
  Range x, y;
  y.Add(0);
  for (const auto& [px, py] : chart.curve) {
    x.Add(px);
    if (std::isfinite(px)) y.Add(py);
  }
  for (const TimelineBand& b : chart.bands) {
    for (const TimelineRun& r : b.runs) x.Add(r.first), x.Add(r.last);
  }
  if (x.empty()) x = {0, 0};
  if (!(y.hi > chart.min_y_range)) y.hi = chart.min_y_range;
  if (!(y.hi > 0)) y.hi = 1;
  y.hi *= 1.05;
  // Frame f covers [X(f), X(f + 1)): the curve and the ticks sit at the
  // frames' centres.
  Frame f;
  f.left = kTimelineLeft;
  f.top = layout.curve_top;
  f.width = width - f.left - 12;
  f.height = std::max(1.0, height - layout.curve_top - kTimelineBottom);
  f.x = {x.lo, x.hi + 1};
  f.y = y;
  const double frame_width = f.width / (f.x.hi - f.x.lo);
  const auto centre = [&](double frame) { return f.X(frame) + frame_width / 2; };
  for (std::size_t i = 0; i < chart.bands.size(); ++i) {
    const TimelineBand& band = chart.bands[i];
    const double by = layout.bands_top + static_cast<double>(i) * (kBandHeight + kBandGap);
    Font(cr, 9);
    SetColor(cr, kTick);
    Text(cr, f.left - 6, by + kBandHeight - 2, Fit(cr, band.key, f.left - 14), 1);
    SetColor(cr, {0.98, 0.984, 0.988});
    cairo_rectangle(cr, f.left, by, f.width, kBandHeight);
    cairo_fill(cr);
    for (const TimelineRun& r : band.runs) {
      SetColor(cr, FromHex(TagValueColor(band.key, r.value)));
      cairo_rectangle(cr, f.X(r.first), by, f.X(r.last + 1) - f.X(r.first), kBandHeight);
      cairo_fill(cr);
    }
  }
  for (const TimelineMark& m : chart.marks) {
    // Shaded over the curve; a dark bar above it marks the span under the bands.
    const double x0 = f.X(m.first), w = f.X(m.last + 1) - x0;
    SetColor(cr, {0.839, 0.153, 0.157}, 0.12);
    cairo_rectangle(cr, x0, f.top, w, f.height);
    cairo_fill(cr);
    SetColor(cr, {0.839, 0.153, 0.157});
    cairo_rectangle(cr, x0, f.top - 5, w, 3);
    cairo_fill(cr);
    Font(cr, 9.5);
    SetColor(cr, kInk);
    Text(cr, x0 + 2, f.top + 11, m.label);
  }
  Font(cr, 9);
  cairo_set_line_width(cr, 0.8);
  const double xs = TickStep(std::max(1.0, x.hi - x.lo), 8), ys = TickStep(y.hi, 4);
  for (double t = std::ceil(x.lo / xs) * xs; t <= x.hi; t += xs) {
    SetColor(cr, kGrid);
    cairo_move_to(cr, centre(t), f.top);
    cairo_line_to(cr, centre(t), f.top + f.height);
    cairo_stroke(cr);
    SetColor(cr, kTick);
    Text(cr, centre(t), f.top + f.height + 12, TickLabel(t, xs), 0.5);
  }
  for (double t = 0; t <= y.hi; t += ys) {
    SetColor(cr, kGrid);
    cairo_move_to(cr, f.left, f.Y(t));
    cairo_line_to(cr, f.left + f.width, f.Y(t));
    cairo_stroke(cr);
    SetColor(cr, kTick);
    Text(cr, f.left - 4, f.Y(t) + 3, TickLabel(t, ys), 1);
  }
  SetColor(cr, {0.53, 0.53, 0.53});
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_stroke(cr);
  // The curve, broken where it is undefined (the vehicle stands).
  cairo_save(cr);
  cairo_rectangle(cr, f.left, f.top, f.width, f.height);
  cairo_clip(cr);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_width(cr, 1.3);
  bool open = false;
  for (const auto& [px, py] : chart.curve) {
    if (!std::isfinite(px) || !std::isfinite(py)) {
      open = false;
      continue;
    }
    if (open) {
      cairo_line_to(cr, centre(px), f.Y(py));
    } else {
      cairo_move_to(cr, centre(px), f.Y(py));
    }
    open = true;
  }
  SetColor(cr, {0.839, 0.153, 0.157});
  cairo_stroke(cr);
  if (chart.median && std::isfinite(*chart.median)) {
    const double dash[] = {4, 3};
    cairo_set_dash(cr, dash, 2, 0);
    SetColor(cr, {0.33, 0.33, 0.33});
    cairo_set_line_width(cr, 1);
    cairo_move_to(cr, f.left, f.Y(*chart.median));
    cairo_line_to(cr, f.left + f.width, f.Y(*chart.median));
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
  }
  cairo_restore(cr);
  Font(cr, 10);
  SetColor(cr, kInk);
  Text(cr, f.left + f.width / 2, height - 6, "frame", 0.5);
  cairo_save(cr);
  cairo_translate(cr, 13, f.top + f.height / 2);
  cairo_rotate(cr, -std::numbers::pi / 2);
  Text(cr, 0, 0, chart.y_label, 0.5);
  cairo_restore(cr);
}

void Draw(cairo_t* cr, const Figure& figure, double width, double height) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (const LineChart* line = std::get_if<LineChart>(&figure)) {
    DrawLineChart(cr, *line, width, height);
  } else if (const BoxChart* box = std::get_if<BoxChart>(&figure)) {
    DrawBoxChart(cr, *box, width, height);
  } else if (const DotChart* dots = std::get_if<DotChart>(&figure)) {
    DrawDotChart(cr, *dots, width, height);
  } else if (const StackedBarChart* bars = std::get_if<StackedBarChart>(&figure)) {
    DrawStackedBars(cr, *bars, width, height);
  } else {
    DrawTimeline(cr, std::get<TimelineChart>(figure), width, height);
  }
}

cairo_status_t AppendTo(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

void Check(cairo_status_t status, const char* what) {
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(std::string("cairo: ") + what + ": " + cairo_status_to_string(status));
  }
}

}  // namespace

BoxChart SegmentErrorBoxes(const std::string& title,
                           const std::vector<std::pair<std::string, std::vector<SegmentError>>>& methods,
                           const std::vector<double>& lengths_m, bool rotation) {
  BoxChart chart;
  chart.title = title;
  chart.x_label = "segment length [m]";
  chart.y_label = rotation ? "r_err [deg/100m]" : "t_err [%]";
  for (double length : lengths_m) {
    char label[32];
    std::snprintf(label, sizeof label, "%g", length);
    chart.groups.push_back(label);
  }
  for (const auto& [name, segments] : methods) {
    chart.methods.push_back(name);
    std::vector<std::optional<BoxSummary>> boxes;
    for (double length : lengths_m) {
      std::vector<double> values;
      for (const SegmentError& e : segments) {
        if (e.length_m == length) values.push_back(rotation ? ToDegPer100m(e.r_err) : ToPercent(e.t_err));
      }
      boxes.push_back(ComputeBoxSummary(std::move(values)));
    }
    chart.boxes.push_back(std::move(boxes));
  }
  return chart;
}

std::optional<FigureFormat> FigureFormatOf(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".svg") return FigureFormat::kSvg;
  if (ext == ".pdf") return FigureFormat::kPdf;
  if (ext == ".png") return FigureFormat::kPng;
  return std::nullopt;
}

const char* SeriesColor(std::size_t i) {
  static const char* const colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                       "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
  return colors[i % (sizeof colors / sizeof colors[0])];
}

const char* TagValueColor(const std::string& key, const std::string& value) {
  static const std::pair<const char*, const char*> fixed[] = {
      {"day", "#f3d36b"},       {"dusk", "#e08a4a"},      {"night", "#27325e"},        {"dawn", "#e08a4a"},
      {"fog", "#9aa6b2"},       {"raindrops", "#4f8fd1"}, {"dirt", "#8a5a2b"},         {"corrupted", "#b0306a"},
      {"rain", "#4f8fd1"},      {"snow", "#c9d6e3"},      {"strong_light", "#ffe53b"}, {"low_sun", "#ffb23b"}};
  if (value == "no" || value == "clean" || value == "clear") return "#eef0f3";
  if (value == "yes") return key == "glare" ? "#ffe53b" : key == "motion_blur" ? "#b57bd8" : "#d9534f";
  for (const auto& [v, color] : fixed) {
    if (value == v) return color;
  }
  return SeriesColor(std::hash<std::string>{}(value) % 10);
}

FigureSize NaturalSize(const StackedBarChart& chart, double width) {
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1));
  std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
  std::vector<LegendItem> legend;
  for (const std::string& name : chart.part_names) legend.push_back({name, {0, 0, 0}, false, true});
  const double top = DrawLegend(cr.get(), legend, width, 18) + 12;  // as DrawStackedBars, drawn off-page
  FigureSize size;
  size.width = width;
  size.height = top + static_cast<double>(chart.bars.size()) * (kBarHeight + kBarGap) + 30;
  return size;
}

FigureSize NaturalSize(const TimelineChart& chart, double width) {
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1));
  std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
  FigureSize size;
  size.width = width;
  size.height = LayOutTimeline(cr.get(), chart, width).curve_top + kCurveHeight + kTimelineBottom;
  return size;
}

std::string RenderFigure(const Figure& figure, FigureFormat format, const FigureSize& size) {
  std::string bytes;
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface;
  switch (format) {
    case FigureFormat::kSvg:
      surface.reset(cairo_svg_surface_create_for_stream(&AppendTo, &bytes, size.width, size.height));
      break;
    case FigureFormat::kPdf:
      surface.reset(cairo_pdf_surface_create_for_stream(&AppendTo, &bytes, size.width, size.height));
      break;
    case FigureFormat::kPng:
      surface.reset(cairo_image_surface_create(CAIRO_FORMAT_ARGB32,
                                               static_cast<int>(std::lround(size.width * size.png_scale)),
                                               static_cast<int>(std::lround(size.height * size.png_scale))));
      break;
  }
  Check(cairo_surface_status(surface.get()), "surface");
  {
    std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    if (format == FigureFormat::kPng) cairo_scale(cr.get(), size.png_scale, size.png_scale);
    Draw(cr.get(), figure, size.width, size.height);
    Check(cairo_status(cr.get()), "drawing");
  }
  if (format == FigureFormat::kPng) {
    Check(cairo_surface_write_to_png_stream(surface.get(), &AppendTo, &bytes), "png");
  }
  cairo_surface_finish(surface.get());
  Check(cairo_surface_status(surface.get()), "finish");
  return bytes;
}

void WriteFigure(const std::filesystem::path& path, const Figure& figure, FigureFormat format, const FigureSize& size) {
  // Whole or not at all, with the system's reason on failure (util/output_file.h).
  WriteFileAtomically(path, RenderFigure(figure, format, size));
}

}  // namespace vo::reports
