#include "metrics/scores.h"

namespace vo {

const std::vector<MetricDefinition>& MetricDefinitions() {
  static const std::vector<MetricDefinition> metrics = {
      {"t_err", "t_err [%]", "%", &Scores::t_err, true},
      {"r_err", "r_err [deg/100m]", "deg/100m", &Scores::r_err, true},
      {"ate", "ATE [m]", "m", &Scores::ate, true},
      {"s_err", "s_err", "", &Scores::s_err, true},
      {"s_err_printed", "s_err (printed formula)", "", &Scores::s_err_printed, false},
  };
  return metrics;
}

const std::vector<const MetricDefinition*>& HeadlineMetrics() {
  static const std::vector<const MetricDefinition*> headline = [] {
    std::vector<const MetricDefinition*> out;
    for (const MetricDefinition& m : MetricDefinitions()) {
      if (m.headline) out.push_back(&m);
    }
    return out;
  }();
  return headline;
}

const MetricDefinition* FindMetric(std::string_view name) {
  for (const MetricDefinition& m : MetricDefinitions()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::optional<double> ScoreOf(const Scores& scores, std::string_view name) {
  const MetricDefinition* metric = FindMetric(name);
  if (metric == nullptr) return std::nullopt;
  return scores.*(metric->field);
}

}  // namespace vo
