#include "metrics/scores.h"

#include <cmath>

#include "util/finite_number.h"

namespace vo {

const std::vector<MetricDefinition>& MetricDefinitions() {
  static const std::vector<MetricDefinition> metrics = {
      {"t_err", "t_err [%]", "%", &Scores::t_err, true, 1e10},
      {"r_err", "r_err [deg/100m]", "deg/100m", &Scores::r_err, true, 180.0},
      {"ate", "ATE [m]", "m", &Scores::ate, true, 1e10, true},
      {"s_err", "s_err", "", &Scores::s_err, true, 1.0},
      {"s_err_printed", "s_err (printed formula)", "", &Scores::s_err_printed, false, 1.0},
      {"ape_rot", "APE_rot [deg]", "deg", &Scores::ape_rot, false, 180.0, true},
      {"rpe_trans", "RPE_trans [m]", "m", &Scores::rpe_trans, false, 1e10, true},
      {"rpe_rot", "RPE_rot [deg]", "deg", &Scores::rpe_rot, false, 180.0, true},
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

const std::vector<const MetricDefinition*>& PoseErrorMetrics() {
  static const std::vector<const MetricDefinition*> pose = [] {
    std::vector<const MetricDefinition*> out;
    for (const MetricDefinition& m : MetricDefinitions()) {
      if (m.pose_error) out.push_back(&m);
    }
    return out;
  }();
  return pose;
}

const std::vector<const MetricDefinition*>& SequenceTableMetrics() {
  static const std::vector<const MetricDefinition*> columns = [] {
    std::vector<const MetricDefinition*> out = HeadlineMetrics();
    for (const MetricDefinition* m : PoseErrorMetrics()) {
      if (!m->headline) out.push_back(m);
    }
    return out;
  }();
  return columns;
}

const MetricDefinition* FindMetric(std::string_view name) {
  for (const MetricDefinition& m : MetricDefinitions()) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

std::string MetricRangeViolation(const MetricDefinition& metric, double value) {
  if (std::isfinite(value) && value >= 0.0 && value <= metric.max_value) return "";
  const std::string unit = metric.unit.empty() ? "" : " " + std::string(metric.unit);
  return std::string(metric.name) + " " + NumberText(value) + ": expected a finite number, 0 <= " +
         std::string(metric.name) + " <= " + NumberText(metric.max_value) + unit;
}

std::optional<double> ScoreOf(const Scores& scores, std::string_view name) {
  const MetricDefinition* metric = FindMetric(name);
  if (metric == nullptr) return std::nullopt;
  return scores.*(metric->field);
}

}  // namespace vo
