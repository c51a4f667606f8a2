#include "metrics/error_growth.h"

#include <algorithm>

#include "metrics/pose.h"
#include "metrics/segment_errors.h"
#include "util/input_error.h"

namespace vo {

ErrorGrowth ComputeErrorGrowth(const Trajectory& gt, const Trajectory& est, double window_m, double min_path_m) {
  if (gt.size() != est.size()) {
    throw InputError("error growth: GT has " + std::to_string(gt.size()) + " poses, the estimate " +
                     std::to_string(est.size()) + "; expected associated trajectories of equal length");
  }
  if (!(window_m > 0)) throw InputError("error growth: the window must be longer than 0 m");
  ErrorGrowth out;
  out.window_m = window_m;
  const std::size_t n = gt.size();
  out.first.resize(n);
  out.last.resize(n);
  out.rate.resize(n);
  if (n == 0) return out;
  const std::vector<double> d = PathDistances(gt);
  const double half = window_m / 2;
  // a(i): the largest a <= i with d_i - d_a >= half (else 0); non-decreasing
  // in i because d is. b(i): the smallest b >= i with d_b - d_i >= half (else
  // n - 1); non-decreasing too. One forward sweep each.
  std::size_t a = 0, b = 0;
  std::vector<double> defined;
  defined.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    while (a + 1 <= i && d[i] - d[a + 1] >= half) ++a;
    if (d[i] - d[a] < half) a = 0;  // not yet half a window from the start
    if (b < i) b = i;
    while (b + 1 < n && d[b] - d[i] < half) ++b;
    out.first[i] = a;
    out.last[i] = b;
    const double path = d[b] - d[a];
    if (path <= min_path_m) continue;
    // The devkit's segment error of rows a..b.
    constexpr PoseInverse kDevkit = PoseInverse::kMatrix;
    const Rigid3d error = RelativePose(RelativePose(est.poses[a], est.poses[b], kDevkit),
                                       RelativePose(gt.poses[a], gt.poses[b], kDevkit), kDevkit);
    out.rate[i] = error.translation.norm() / path;
    defined.push_back(*out.rate[i]);
  }
  if (!defined.empty()) {
    const std::size_t mid = defined.size() / 2;
    std::nth_element(defined.begin(), defined.begin() + static_cast<std::ptrdiff_t>(mid), defined.end());
    double median = defined[mid];
    if (defined.size() % 2 == 0) {
      median = (median + *std::max_element(defined.begin(), defined.begin() + static_cast<std::ptrdiff_t>(mid))) / 2;
    }
    out.median = median;
  }
  return out;
}

std::vector<ErrorSpan> WorstSpans(const Trajectory& gt, const ErrorGrowth& growth, std::size_t max_spans) {
  std::vector<ErrorSpan> spans;
  const std::size_t n = growth.rate.size();
  if (n == 0 || max_spans == 0) return spans;
  const std::vector<double> d = PathDistances(gt);
  if (d.size() != n) throw InputError("error growth: one rate per GT pose expected");
  // A stretch at the sequence's median growth (to rounding) or below is
  // where the error grows as it usually does, not where it grows fastest.
  const double threshold = growth.median.value_or(0.0) + kGrowthFloor;
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < n; ++i) {
    if (growth.rate[i] && *growth.rate[i] > threshold) order.push_back(i);
  }
  // Worst first; ties go to the earlier frame so the result does not depend
  // on the sort's stability.
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return *growth.rate[x] != *growth.rate[y] ? *growth.rate[x] > *growth.rate[y] : x < y;
  });
  for (std::size_t i : order) {
    if (spans.size() == max_spans) break;
    const std::size_t first = growth.first[i], last = growth.last[i];
    const bool overlaps = std::any_of(spans.begin(), spans.end(), [&](const ErrorSpan& s) {
      return first <= s.last && s.first <= last;
    });
    if (overlaps) continue;
    spans.push_back({first, last, i, *growth.rate[i], d[last] - d[first]});
  }
  return spans;
}

}  // namespace vo
