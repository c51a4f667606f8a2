#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vo {

// The numbers a VO paper's tables print for one sequence or one dataset, in
// the units papers print them: t_err %, r_err deg/100 m, ATE m, s_err
// unitless. nullopt means undefined (no segment of 100 m, a per-frame-scale
// s_err, a failed sequence) and is never shown or averaged as 0.
//
// Defined once here and embedded in every type that carries results
// (SequenceEvaluation, DatasetEvaluation, the store's SequenceRecord, the
// leaderboard's rows, imported sequences), so that adding a metric means this
// struct, its MetricDefinition, a store migration and the writers.
struct Scores {
  std::optional<double> t_err;
  std::optional<double> r_err;
  std::optional<double> ate;
  std::optional<double> s_err;
  std::optional<double> s_err_printed;  // the paper's printed s_err formula (METRICS.md)
  // RMSEs of the pose-error series (their full statistics travel beside, in
  // ApeResult / RpeResult): rotation APE in deg (ate is the translation
  // APE's), RPE translation in m and rotation in deg under the run's RPE
  // options, which every place that shows them prints with them.
  std::optional<double> ape_rot;
  std::optional<double> rpe_trans;
  std::optional<double> rpe_rot;

  bool operator==(const Scores&) const = default;
};

// What a metric is called and how it is shown, read by the store schema, the
// report writers, the importers and the command line. `name` is the store
// column, the JSON key, the CSV header and the value of --metric.
struct MetricDefinition {
  std::string_view name;   // "t_err"
  std::string_view label;  // "t_err [%]": a table header with its unit
  std::string_view unit;   // "%", "deg/100m", "m", "" (unitless)
  std::optional<double> Scores::*field;
  bool headline;  // one of the four columns of the paper's Table 1
  // The largest value the metric takes for poses within the physical bound
  // (util/finite_number.h: |x| <= 1e9 m), so that a larger one (an imported
  // 1e308, an overflow) is refused rather than ranked. All metrics are >= 0.
  //   ATE: re-based positions lie within 2 sqrt(3) 1e9 = 3.5e9 m of the first
  //        frame, so an error is at most 7e9 m (alignments only lower it;
  //        per-frame scale can exceed it only for GT jumping ~1e9 m a frame) -> 1e10 m
  //   t_err: a relative-motion error of at most 7e9 m over a segment of at
  //        least 100 m                                                     -> 1e10 %
  //   r_err: a rotation angle is at most 180 deg, segments >= 100 m       -> 180 deg/100m
  //   s_err (either formula): a mean of 1 - min(a/b, b/a), in [0, 1]      -> 1
  //   ape_rot, rpe_rot: a rotation angle, at most 180 deg                  -> 180 deg
  //   rpe_trans: the difference of two relative motions, each at most
  //        3.5e9 m long (as ATE)                                          -> 1e10 m
  double max_value;
  // A pose error (APE, RPE): reports show these in their own table, with the
  // RPE's pairs. Lower is better for every metric.
  bool pose_error = false;
};

// "" when `value` is a possible value of `metric` (finite, 0..max_value),
// else why not: "ate -1: expected a finite number, 0 <= ate <= 1e+10 m".
std::string MetricRangeViolation(const MetricDefinition& metric, double value);

// Every metric of Scores, in the order tables and files list them.
const std::vector<MetricDefinition>& MetricDefinitions();
// The four headline metrics in Table 1 order: t_err, r_err, ATE, s_err.
const std::vector<const MetricDefinition*>& HeadlineMetrics();
// The pose-error table: ATE (the translation APE RMSE), ape_rot, rpe_trans, rpe_rot.
const std::vector<const MetricDefinition*>& PoseErrorMetrics();
// The columns of per-sequence tables (eval, run, reports): the headline
// metrics, then the pose errors not among them.
const std::vector<const MetricDefinition*>& SequenceTableMetrics();
// nullptr when no metric has that name.
const MetricDefinition* FindMetric(std::string_view name);
// The value of the metric called `name`; nullopt when undefined or unknown.
std::optional<double> ScoreOf(const Scores& scores, std::string_view name);

}  // namespace vo
