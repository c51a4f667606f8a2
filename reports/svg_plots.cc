#include "reports/svg_plots.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "metrics/protocol.h"
#include "reports/escaping.h"

namespace vo::reports {
namespace {

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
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
    const int decimals = static_cast<int>(std::ceil(-std::log10(step)));
    std::snprintf(b, sizeof b, "%.*f", decimals, v);
  }
  return b;
}

}  // namespace

const char* SeriesColor(std::size_t i) {
  static const char* const colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd",
                                       "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};
  return colors[i % (sizeof colors / sizeof colors[0])];
}

std::string LinePlotSvg(const std::vector<PlotSeries>& series, const PlotOptions& o) {
  // Legend items flow in rows under the title; the plot starts below them.
  auto item_width = [](const PlotSeries& s) {
    return 28 + 6.1 * static_cast<double>(std::min<std::size_t>(s.label.size(), 40));
  };
  std::vector<std::pair<double, double>> legend_at;  // x, y of each item
  {
    double x = 8, y = 32;
    for (const PlotSeries& s : series) {
      if (x > 8 && x + item_width(s) > o.width - 6) x = 8, y += 14;
      legend_at.emplace_back(x, y);
      x += item_width(s);
    }
  }
  const double left = 52, right = 12, bottom = 40;
  const double subtitle_h = o.subtitle.empty() ? 0 : 14;
  for (auto& at : legend_at) at.second += subtitle_h;
  const double top = (legend_at.empty() ? 32 + subtitle_h : legend_at.back().second) + 12;
  const double pw = o.width - left - right, ph = o.height - top - bottom;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series) {
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-9) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-9) y0 -= 0.5, y1 += 0.5;
  if (!o.equal_aspect) y0 = std::min(y0, 0.0);  // error curves start at 0
  // 4 % margin.
  const double mx = (x1 - x0) * 0.04, my = (y1 - y0) * 0.04;
  x0 -= mx, x1 += mx, y0 -= o.equal_aspect ? my : 0, y1 += my;
  if (o.equal_aspect) {
    const double sx = pw / (x1 - x0), sy = ph / (y1 - y0);
    if (sx < sy) {
      const double extra = ph / sx - (y1 - y0);
      y0 -= extra / 2, y1 += extra / 2;
    } else {
      const double extra = pw / sy - (x1 - x0);
      x0 -= extra / 2, x1 += extra / 2;
    }
  }
  auto X = [&](double x) { return left + (x - x0) / (x1 - x0) * pw; };
  auto Y = [&](double y) { return top + ph - (y - y0) / (y1 - y0) * ph; };

  std::string svg = "<svg class=\"plot\" width=\"" + std::to_string(o.width) +
                    "\" height=\"" + std::to_string(o.height) + "\" viewBox=\"0 0 " + std::to_string(o.width) + " " +
                    std::to_string(o.height) + "\" role=\"img\">";
  svg += "<title>" + EscapeHtml(o.title) + "</title>";
  svg += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(o.width) + "\" height=\"" + std::to_string(o.height) +
         "\" fill=\"#fff\"/>";
  svg += "<text x=\"8\" y=\"17\" class=\"pt\">" + EscapeHtml(o.title) + "</text>";
  if (!o.subtitle.empty()) svg += "<text x=\"8\" y=\"31\" class=\"lg\">" + EscapeHtml(o.subtitle) + "</text>";
  // Grid and ticks.
  const double xs = TickStep(x1 - x0, 5), ys = TickStep(y1 - y0, 5);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1; t += xs) {
    svg += "<line x1=\"" + Num(X(t)) + "\" y1=\"" + Num(top) + "\" x2=\"" + Num(X(t)) + "\" y2=\"" + Num(top + ph) +
           "\" class=\"grid\"/><text x=\"" + Num(X(t)) + "\" y=\"" + Num(top + ph + 14) +
           "\" class=\"tick\" text-anchor=\"middle\">" + TickLabel(t, xs) + "</text>";
  }
  for (double t = std::ceil(y0 / ys) * ys; t <= y1; t += ys) {
    svg += "<line x1=\"" + Num(left) + "\" y1=\"" + Num(Y(t)) + "\" x2=\"" + Num(left + pw) + "\" y2=\"" + Num(Y(t)) +
           "\" class=\"grid\"/><text x=\"" + Num(left - 4) + "\" y=\"" + Num(Y(t) + 4) +
           "\" class=\"tick\" text-anchor=\"end\">" + TickLabel(t, ys) + "</text>";
  }
  svg += "<rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(pw) + "\" height=\"" + Num(ph) +
         "\" fill=\"none\" stroke=\"#888\"/>";
  svg += "<text x=\"" + Num(left + pw / 2) + "\" y=\"" + Num(o.height - 6.0) + "\" class=\"al\" text-anchor=\"middle\">" +
         EscapeHtml(o.x_label) + "</text>";
  svg += "<text transform=\"translate(13 " + Num(top + ph / 2) + ") rotate(-90)\" class=\"al\" text-anchor=\"middle\">" +
         EscapeHtml(o.y_label) + "</text>";
  // Series: colours by legend order; references drawn last, on top.
  std::vector<std::string> strokes;
  {
    std::size_t next = 0;
    for (const PlotSeries& s : series) strokes.push_back(s.reference ? "#111" : SeriesColor(next++));
  }
  std::vector<std::size_t> draw_order;
  for (bool reference : {false, true}) {
    for (std::size_t i = 0; i < series.size(); ++i) {
      if (series[i].reference == reference) draw_order.push_back(i);
    }
  }
  for (std::size_t i : draw_order) {
    const PlotSeries& s = series[i];
    const std::string& stroke = strokes[i];
    std::string points;
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      points += Num(X(x)) + "," + Num(Y(y)) + " ";
    }
    svg += "<polyline fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"" + (s.reference ? "1.6" : "1.4") + "\"" +
           (s.reference ? " stroke-dasharray=\"5 3\"" : "") + " points=\"" + points + "\"><title>" +
           EscapeHtml(s.label) + "</title></polyline>";
    if (s.markers) {
      for (const auto& [x, y] : s.points) {
        if (std::isfinite(x) && std::isfinite(y)) {
          svg += "<circle cx=\"" + Num(X(x)) + "\" cy=\"" + Num(Y(y)) + "\" r=\"2.5\" fill=\"" + stroke + "\"/>";
        }
      }
    }
  }
  // Legend.
  for (std::size_t i = 0; i < series.size(); ++i) {
    const PlotSeries& s = series[i];
    const std::string& stroke = strokes[i];
    const auto [lx, ly] = legend_at[i];
    svg += "<line x1=\"" + Num(lx) + "\" y1=\"" + Num(ly - 4) + "\" x2=\"" + Num(lx + 16) + "\" y2=\"" + Num(ly - 4) +
           "\" stroke=\"" + stroke + "\" stroke-width=\"2\"" + (s.reference ? " stroke-dasharray=\"5 3\"" : "") +
           "/><text x=\"" + Num(lx + 20) + "\" y=\"" + Num(ly) + "\" class=\"lg\">" + EscapeHtml(s.label) + "</text>";
  }
  return svg + "</svg>";
}

std::string TrajectorySvg(const std::string& title, const Trajectory& gt,
                          const std::vector<std::pair<std::string, Trajectory>>& estimates, std::size_t max_points,
                          const std::string& subtitle) {
  auto top_down = [&](const Trajectory& t) {
    std::vector<std::pair<double, double>> points;
    if (t.empty()) return points;
    const std::size_t stride = std::max<std::size_t>(1, (t.size() + max_points - 1) / std::max<std::size_t>(1, max_points));
    for (std::size_t i = 0; i < t.size(); i += stride) {
      const Eigen::Vector3d& p = t.poses[i].translation;
      points.emplace_back(p.x(), p.z());
    }
    const Eigen::Vector3d& last = t.poses.back().translation;
    points.emplace_back(last.x(), last.z());
    return points;
  };
  std::vector<PlotSeries> series;
  if (!gt.empty()) series.push_back({"ground truth", top_down(gt), true, false});
  for (const auto& [name, t] : estimates) series.push_back({name, top_down(t), false, false});
  PlotOptions o;
  o.title = title;
  o.subtitle = subtitle;
  o.x_label = "x [m]";
  o.y_label = "z [m]";
  o.equal_aspect = true;
  o.width = 366;
  o.height = 330;
  return LinePlotSvg(series, o);
}

std::string PerLengthSvg(const std::string& title, bool rotation,
                         const std::vector<std::pair<std::string, std::vector<LengthErrors>>>& methods) {
  std::vector<PlotSeries> series;
  for (const auto& [name, lengths] : methods) {
    PlotSeries s;
    s.label = name;
    s.markers = true;
    for (const LengthErrors& l : lengths) {
      if (l.segments == 0) continue;
      s.points.emplace_back(l.length_m, rotation ? ToDegPer100m(l.r_err) : ToPercent(l.t_err));
    }
    series.push_back(std::move(s));
  }
  PlotOptions o;
  o.title = title;
  o.x_label = "segment length [m]";
  o.y_label = rotation ? "r_err [deg/100m]" : "t_err [%]";
  o.width = 556;
  o.height = 300;
  return LinePlotSvg(series, o);
}

}  // namespace vo::reports

namespace vo::reports {
namespace {

std::string Rect(double x, double y, double w, double h, const std::string& fill, const std::string& title = "") {
  std::string r = "<rect x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" width=\"" + Num(std::max(w, 0.0)) + "\" height=\"" +
                  Num(h) + "\" fill=\"" + fill + "\"";
  if (title.empty()) return r + "/>";
  return r + "><title>" + EscapeHtml(title) + "</title></rect>";
}

std::string Text(double x, double y, const std::string& cls, const std::string& text, const char* anchor = "start") {
  return "<text x=\"" + Num(x) + "\" y=\"" + Num(y) + "\" class=\"" + cls + "\" text-anchor=\"" + anchor + "\">" +
         EscapeHtml(text) + "</text>";
}

std::string SvgOpen(int width, int height, const std::string& title) {
  const std::string w = std::to_string(width), h = std::to_string(height);
  return "<svg class=\"plot\" width=\"" + w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w + " " + h +
         "\" role=\"img\"><title>" + EscapeHtml(title) + "</title><rect x=\"0\" y=\"0\" width=\"" + w +
         "\" height=\"" + h + "\" fill=\"#fff\"/>";
}

std::string Percent(double share) {
  char b[32];
  std::snprintf(b, sizeof b, "%.0f%%", 100.0 * share);
  return b;
}

}  // namespace

const char* TagValueColor(const std::string& key, const std::string& value) {
  static const std::pair<const char*, const char*> fixed[] = {
      {"day", "#f3d36b"},       {"dusk", "#e08a4a"},      {"night", "#27325e"},      {"dawn", "#e08a4a"},
      {"fog", "#9aa6b2"},       {"raindrops", "#4f8fd1"}, {"dirt", "#8a5a2b"},       {"corrupted", "#b0306a"},
      {"rain", "#4f8fd1"},      {"snow", "#c9d6e3"},      {"strong_light", "#ffe53b"}, {"low_sun", "#ffb23b"}};
  if (value == "no" || value == "clean" || value == "clear") return "#eef0f3";
  if (value == "yes") return key == "glare" ? "#ffe53b" : key == "motion_blur" ? "#b57bd8" : "#d9534f";
  for (const auto& [v, color] : fixed) {
    if (value == v) return color;
  }
  return SeriesColor(std::hash<std::string>{}(value) % 10);
}

std::string StackedBarsSvg(const std::string& title, const std::vector<std::string>& part_names,
                           const std::vector<StackedBar>& bars, int width) {
  const double left = 150, right = 16, top = 42, bar_h = 16, gap = 8;
  const double height = top + static_cast<double>(bars.size()) * (bar_h + gap) + 30;
  double lo = 0, hi = 1;  // shares; at least 0..100 %
  for (const StackedBar& b : bars) {
    double neg = 0, pos = 0;
    for (const std::optional<double>& p : b.parts) {
      if (!p) continue;
      (*p < 0 ? neg : pos) += *p;
    }
    lo = std::min(lo, neg);
    hi = std::max(hi, pos);
  }
  const double pw = width - left - right;
  auto X = [&](double v) { return left + (v - lo) / (hi - lo) * pw; };
  std::string svg = SvgOpen(width, static_cast<int>(height), title);
  svg += Text(8, 17, "pt", title);
  double lx = 8;
  for (std::size_t k = 0; k < part_names.size(); ++k) {
    svg += Rect(lx, 26, 10, 10, SeriesColor(k)) + Text(lx + 14, 35, "lg", part_names[k]);
    lx += 24 + 6.5 * static_cast<double>(part_names[k].size());
  }
  const double axis_y = top + static_cast<double>(bars.size()) * (bar_h + gap);
  const double step = TickStep((hi - lo) * 100, 5) / 100;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-12; t += step) {
    svg += "<line x1=\"" + Num(X(t)) + "\" y1=\"" + Num(top - 4) + "\" x2=\"" + Num(X(t)) + "\" y2=\"" + Num(axis_y) +
           "\" class=\"grid\"/>" + Text(X(t), axis_y + 14, "tick", TickLabel(t * 100, step * 100) + "%", "middle");
  }
  svg += "<line x1=\"" + Num(X(0)) + "\" y1=\"" + Num(top - 4) + "\" x2=\"" + Num(X(0)) + "\" y2=\"" + Num(axis_y) +
         "\" stroke=\"#555\"/>";
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const StackedBar& b = bars[i];
    const double y = top + static_cast<double>(i) * (bar_h + gap);
    svg += Text(left - 6, y + bar_h - 4, "al", b.label, "end");
    double pos = 0, neg = 0;
    bool any = false;
    for (std::size_t k = 0; k < b.parts.size(); ++k) {
      if (!b.parts[k]) continue;
      any = true;
      const double v = *b.parts[k];
      const std::string tip = (k < part_names.size() ? part_names[k] : "") + ": " + Percent(v);
      if (v >= 0) {
        svg += Rect(X(pos), y, X(pos + v) - X(pos), bar_h, SeriesColor(k), tip);
        pos += v;
      } else {
        svg += Rect(X(neg + v), y, X(neg) - X(neg + v), bar_h, SeriesColor(k), tip);
        neg += v;
      }
    }
    if (!any) svg += Text(X(0) + 4, y + bar_h - 4, "tick", "n/a (nothing to attribute)");
  }
  return svg + "</svg>";
}

std::string TimelineSvg(const std::vector<TimelineBand>& bands, const std::vector<std::pair<double, double>>& curve,
                        std::optional<double> median, const std::vector<TimelineMark>& marks,
                        const TimelineOptions& o) {
  const double left = 96, right = 12, band_h = 11, band_gap = 3;
  // Legend of the values seen, under the title: one entry per colour
  // ("key=value"), the neutral values (no, clean, clear) as one entry.
  const std::string neutral = TagValueColor("", "no");
  std::vector<std::pair<std::string, std::string>> legend;  // colour, label
  bool any_neutral = false;
  for (const TimelineBand& b : bands) {
    for (const TimelineRun& r : b.runs) {
      const std::string color = TagValueColor(b.key, r.value);
      if (color == neutral) {
        any_neutral = true;
        continue;
      }
      const std::string label = b.key + "=" + r.value;
      if (std::find(legend.begin(), legend.end(), std::pair{color, label}) == legend.end()) legend.emplace_back(color, label);
    }
  }
  if (any_neutral) legend.emplace_back(neutral, "no / clean / clear");
  std::string legend_svg;
  double lx = 8, ly = 32;
  for (const auto& [color, label] : legend) {
    const double w = 22 + 6.2 * static_cast<double>(label.size());
    if (lx > 8 && lx + w > o.width - 6) lx = 8, ly += 14;
    legend_svg += Rect(lx, ly - 9, 10, 10, color) + Text(lx + 13, ly, "lg", label);
    lx += w;
  }
  const double bands_top = (legend.empty() ? 26 : ly + 8);
  const double curve_top = bands_top + static_cast<double>(bands.size()) * (band_h + band_gap) + 6;
  const double ph = o.curve_height, height = curve_top + ph + 36, pw = o.width - left - right;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y1 = 0;
  for (const auto& [x, y] : curve) {
    if (!std::isfinite(x)) continue;
    x0 = std::min(x0, x);
    x1 = std::max(x1, x);
    if (std::isfinite(y)) y1 = std::max(y1, y);
  }
  for (const TimelineBand& b : bands) {
    for (const TimelineRun& r : b.runs) x0 = std::min(x0, r.first), x1 = std::max(x1, r.last);
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 0;
  if (!(y1 > o.min_y_range)) y1 = o.min_y_range;
  if (!(y1 > 0)) y1 = 1;
  y1 *= 1.05;
  // Frame f covers [X(f), X(f + 1)): bands and spans end at the plot's edge,
  // the curve and the ticks sit at the frames' centres.
  const double frame_w = pw / (x1 - x0 + 1);
  auto X = [&](double x) { return left + (x - x0) * frame_w; };
  auto Xc = [&](double x) { return X(x) + frame_w / 2; };
  auto Y = [&](double y) { return curve_top + ph - y / y1 * ph; };
  std::string svg = SvgOpen(o.width, static_cast<int>(height), o.title);
  svg += Text(8, 17, "pt", o.title) + legend_svg;
  for (std::size_t i = 0; i < bands.size(); ++i) {
    const double y = bands_top + static_cast<double>(i) * (band_h + band_gap);
    svg += Text(left - 6, y + band_h - 2, "tick", bands[i].key, "end");
    svg += Rect(left, y, pw, band_h, "#fafbfc");
    for (const TimelineRun& r : bands[i].runs) {
      svg += Rect(X(r.first), y, X(r.last) - X(r.first) + frame_w, band_h, TagValueColor(bands[i].key, r.value),
                  bands[i].key + "=" + r.value + ", frames " + TickLabel(r.first, 1) + "-" + TickLabel(r.last, 1));
    }
  }
  for (const TimelineMark& m : marks) {
    // Shaded over the curve; a dark tick under the bands marks it there.
    svg += Rect(X(m.first), curve_top, X(m.last) - X(m.first) + frame_w, ph, "rgba(214,39,40,0.12)",
                "span " + m.label + ": frames " + TickLabel(m.first, 1) + "-" + TickLabel(m.last, 1));
    svg += Rect(X(m.first), curve_top - 5, X(m.last) - X(m.first) + frame_w, 3, "#d62728");
    svg += Text(X(m.first) + 2, curve_top + 11, "lg", m.label);
  }
  const double xs = TickStep(std::max(1.0, x1 - x0), 8), ys = TickStep(y1, 4);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1; t += xs) {
    svg += "<line x1=\"" + Num(Xc(t)) + "\" y1=\"" + Num(curve_top) + "\" x2=\"" + Num(Xc(t)) + "\" y2=\"" +
           Num(curve_top + ph) + "\" class=\"grid\"/>" + Text(Xc(t), curve_top + ph + 14, "tick", TickLabel(t, xs), "middle");
  }
  for (double t = 0; t <= y1; t += ys) {
    svg += "<line x1=\"" + Num(left) + "\" y1=\"" + Num(Y(t)) + "\" x2=\"" + Num(left + pw) + "\" y2=\"" + Num(Y(t)) +
           "\" class=\"grid\"/>" + Text(left - 4, Y(t) + 4, "tick", TickLabel(t, ys), "end");
  }
  svg += "<rect x=\"" + Num(left) + "\" y=\"" + Num(curve_top) + "\" width=\"" + Num(pw) + "\" height=\"" + Num(ph) +
         "\" fill=\"none\" stroke=\"#888\"/>";
  // The curve, broken where the growth is undefined (the vehicle stands).
  std::string points;
  auto flush = [&] {
    if (!points.empty()) svg += "<polyline fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.3\" points=\"" + points + "\"/>";
    points.clear();
  };
  for (const auto& [x, y] : curve) {
    if (!std::isfinite(y)) {
      flush();
      continue;
    }
    points += Num(Xc(x)) + "," + Num(Y(y)) + " ";
  }
  flush();
  if (median && std::isfinite(*median)) {
    svg += "<line x1=\"" + Num(left) + "\" y1=\"" + Num(Y(*median)) + "\" x2=\"" + Num(left + pw) + "\" y2=\"" +
           Num(Y(*median)) + "\" stroke=\"#555\" stroke-dasharray=\"4 3\"><title>median</title></line>";
  }
  svg += Text(left + pw / 2, height - 6, "al", "frame", "middle");
  svg += "<text transform=\"translate(13 " + Num(curve_top + ph / 2) + ") rotate(-90)\" class=\"al\" text-anchor=\"middle\">" +
         EscapeHtml(o.y_label) + "</text>";
  return svg + "</svg>";
}

std::string DistributionSvg(const std::string& title, const std::string& y_label,
                            const std::vector<std::pair<std::string, std::vector<double>>>& methods) {
  const int width = std::max(260, 70 + 90 * static_cast<int>(methods.size())), height = 300;
  const double left = 52, right = 12, top = 30, bottom = 46;
  const double pw = width - left - right, ph = height - top - bottom;
  double y1 = 0;
  for (const auto& [name, values] : methods) {
    for (double v : values) {
      if (std::isfinite(v)) y1 = std::max(y1, v);
    }
  }
  if (!(y1 > 0)) y1 = 1;
  y1 *= 1.05;
  auto Y = [&](double y) { return top + ph - y / y1 * ph; };
  const double column = pw / static_cast<double>(std::max<std::size_t>(1, methods.size()));
  std::string svg = SvgOpen(width, height, title) + Text(8, 17, "pt", title);
  const double ys = TickStep(y1, 5);
  for (double t = 0; t <= y1; t += ys) {
    svg += "<line x1=\"" + Num(left) + "\" y1=\"" + Num(Y(t)) + "\" x2=\"" + Num(left + pw) + "\" y2=\"" + Num(Y(t)) +
           "\" class=\"grid\"/><text x=\"" + Num(left - 4) + "\" y=\"" + Num(Y(t) + 4) +
           "\" class=\"tick\" text-anchor=\"end\">" + TickLabel(t, ys) + "</text>";
  }
  svg += "<rect x=\"" + Num(left) + "\" y=\"" + Num(top) + "\" width=\"" + Num(pw) + "\" height=\"" + Num(ph) +
         "\" fill=\"none\" stroke=\"#888\"/>";
  svg += "<text transform=\"translate(13 " + Num(top + ph / 2) + ") rotate(-90)\" class=\"al\" text-anchor=\"middle\">" +
         EscapeHtml(y_label) + "</text>";
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const auto& [name, raw] = methods[m];
    std::vector<double> values;
    for (double v : raw) {
      if (std::isfinite(v)) values.push_back(v);
    }
    std::sort(values.begin(), values.end());
    const double cx = left + column * (static_cast<double>(m) + 0.5);
    const std::string color = SeriesColor(m);
    svg += "<text x=\"" + Num(cx) + "\" y=\"" + Num(top + ph + 14) + "\" class=\"tick\" text-anchor=\"middle\">" +
           EscapeHtml(name.size() > 14 ? name.substr(0, 13) + "\u2026" : name) + "</text>";
    svg += "<text x=\"" + Num(cx) + "\" y=\"" + Num(top + ph + 27) + "\" class=\"tick\" text-anchor=\"middle\">n=" +
           std::to_string(values.size()) + "</text>";
    if (values.empty()) continue;
    // Quartiles by linear interpolation between order statistics.
    auto quantile = [&](double q) {
      const double at = q * static_cast<double>(values.size() - 1);
      const std::size_t lo = static_cast<std::size_t>(std::floor(at));
      const std::size_t hi = std::min(values.size() - 1, lo + 1);
      return values[lo] + (values[hi] - values[lo]) * (at - static_cast<double>(lo));
    };
    const double half = std::min(30.0, column * 0.3);
    svg += "<rect x=\"" + Num(cx - half) + "\" y=\"" + Num(Y(quantile(0.75))) + "\" width=\"" + Num(2 * half) +
           "\" height=\"" + Num(std::max(0.5, Y(quantile(0.25)) - Y(quantile(0.75)))) + "\" fill=\"" + color +
           "\" fill-opacity=\"0.15\" stroke=\"" + color + "\"/>";
    svg += "<line x1=\"" + Num(cx - half) + "\" y1=\"" + Num(Y(quantile(0.5))) + "\" x2=\"" + Num(cx + half) +
           "\" y2=\"" + Num(Y(quantile(0.5))) + "\" stroke=\"" + color + "\" stroke-width=\"2\"><title>median " +
           TickLabel(quantile(0.5), ys / 100) + "</title></line>";
    // Dots spread over the column by a fixed pattern (no randomness: the
    // same store draws the same figure).
    for (std::size_t i = 0; i < values.size(); ++i) {
      const double offset = (static_cast<double>((i * 7) % 11) / 10.0 - 0.5) * 2 * half * 0.8;
      svg += "<circle cx=\"" + Num(cx + offset) + "\" cy=\"" + Num(Y(values[i])) + "\" r=\"2.2\" fill=\"" + color +
             "\" fill-opacity=\"0.7\"/>";
    }
  }
  return svg + "</svg>";
}

}  // namespace vo::reports
