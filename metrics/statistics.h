#pragma once

#include <cstddef>
#include <vector>

namespace vo {

// Summary of one error series (per-frame APE, per-pair RPE, ...), with evo's
// definitions (evo.core.metrics.PE.get_statistic, numpy underneath):
//   rmse   = sqrt(mean(e^2))        sse = sum(e^2)
//   mean   = mean(e)                std = sqrt(mean((e - mean)^2)), the
//   median = middle value, or the    population deviation (np.std, ddof 0;
//            mean of the two middle  ov_eval divides by n - 1 instead)
//            values for even count   min, max
// count = 0 means the series is empty and every other field is undefined
// (reported as null, never 0).
struct Statistics {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
  bool defined() const { return count > 0; }
};

// Takes the series by value: the median reorders it.
Statistics ComputeStatistics(std::vector<double> values);

}  // namespace vo
