#include "metrics/statistics.h"

#include <algorithm>
#include <cmath>

namespace vo {

Statistics ComputeStatistics(std::vector<double> values) {
  Statistics s;
  s.count = values.size();
  if (values.empty()) return s;
  double sum = 0, sum_sq = 0;
  s.min = values.front();
  s.max = values.front();
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
    s.min = std::min(s.min, v);
    s.max = std::max(s.max, v);
  }
  const double n = static_cast<double>(values.size());
  s.mean = sum / n;
  s.sse = sum_sq;
  s.rmse = std::sqrt(sum_sq / n);
  // Two passes for the deviation: sum_sq / n - mean^2 cancels badly when the
  // errors are large and nearly equal.
  double var = 0;
  for (double v : values) var += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(var / n);
  const std::size_t mid = values.size() / 2;
  const auto mid_it = values.begin() + static_cast<std::ptrdiff_t>(mid);
  std::nth_element(values.begin(), mid_it, values.end());
  if (values.size() % 2 == 1) {
    s.median = *mid_it;
  } else {
    // nth_element leaves every smaller value before mid: the lower middle one
    // is their maximum.
    s.median = 0.5 * (*std::max_element(values.begin(), mid_it) + *mid_it);
  }
  return s;
}

}  // namespace vo
