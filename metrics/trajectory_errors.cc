#include "metrics/trajectory_errors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "util/input_error.h"

namespace vo {
namespace {

void CheckSameSize(const Trajectory& gt, const Trajectory& est, const char* what) {
  if (gt.size() != est.size()) {
    throw InputError(std::string(what) + ": GT has " + std::to_string(gt.size()) + " poses, the estimate " +
                     std::to_string(est.size()) + "; expected associated trajectories of equal length");
  }
}

// |t(P_(i-1)^-1 P_i)| = |p_i - p_(i-1)|: a rotation keeps lengths.
double StepLength(const Trajectory& t, std::size_t i) {
  return (t.poses[i].translation - t.poses[i - 1].translation).norm();
}

// Keeps the errors for a series when one is wanted (the statistics consume theirs).
RpeResult Summarise(RpeDeltaUnit unit, double delta, IndexPairs&& pairs, std::vector<double>&& translation,
                    std::vector<double>&& rotation, RpeSeries* series) {
  RpeResult result;
  result.delta_unit = unit;
  result.delta = delta;
  if (series != nullptr) {
    series->pairs = std::move(pairs);
    series->translation_m = translation;
    series->rotation_deg = rotation;
  }
  result.translation_m = ComputeStatistics(std::move(translation));
  result.rotation_deg = ComputeStatistics(std::move(rotation));
  return result;
}

}  // namespace

std::string ToString(RpeDeltaUnit unit) { return unit == RpeDeltaUnit::kFrames ? "frames" : "m"; }

ErrorStatistics ComputeStatistics(std::vector<double> values) {
  ErrorStatistics stats;
  stats.count = values.size();
  if (values.empty()) return stats;
  double sum = 0, sum_sq = 0;
  stats.min = values.front();
  stats.max = values.front();
  for (double v : values) {
    sum += v;
    sum_sq += v * v;
    stats.min = std::min(stats.min, v);
    stats.max = std::max(stats.max, v);
  }
  const double n = static_cast<double>(values.size());
  stats.mean = sum / n;
  stats.rmse = std::sqrt(sum_sq / n);
  double var = 0;
  for (double v : values) var += (v - stats.mean) * (v - stats.mean);
  stats.std = std::sqrt(var / n);
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  if (values.size() % 2 == 1) {
    stats.median = values[mid];
  } else {
    const double upper = values[mid];
    const double lower = *std::max_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid));
    stats.median = 0.5 * (lower + upper);
  }
  return stats;
}

std::vector<double> PositionErrors(const Trajectory& gt, const Trajectory& est) {
  CheckSameSize(gt, est, "ATE");
  std::vector<double> errors(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    errors[i] = (gt.poses[i].translation - est.poses[i].translation).norm();
  }
  return errors;
}

double AbsoluteTrajectoryError(const Trajectory& gt, const Trajectory& est) {
  CheckSameSize(gt, est, "ATE");
  if (gt.empty()) throw InputError("ATE: no poses");
  double sum_sq = 0;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    sum_sq += (gt.poses[i].translation - est.poses[i].translation).squaredNorm();
  }
  return std::sqrt(sum_sq / static_cast<double>(gt.size()));
}

ScaleErrors ComputeScaleErrors(const Trajectory& gt, const Trajectory& est, const ScaleErrorOptions& options) {
  CheckSameSize(gt, est, "s_err");
  double reference_sum = 0, printed_sum = 0;
  std::size_t reference_count = 0;
  for (std::size_t i = 1; i < gt.size(); ++i) {
    const double a = StepLength(gt, i);
    const double b = StepLength(est, i);
    printed_sum += 1.0 - std::min(b / std::max(a, options.eps), a / std::max(b, options.eps));
    if (a <= options.min_step_m) continue;
    const double ratio = (a + options.eps) / (b + options.eps);
    reference_sum += 1.0 - std::min(ratio, 1.0 / ratio);
    ++reference_count;
  }
  ScaleErrors out;
  out.reference = reference_count == 0 ? 0.0 : reference_sum / static_cast<double>(reference_count);
  if (gt.size() >= 2) out.printed = printed_sum / static_cast<double>(gt.size() - 1);
  return out;
}

double ScaleErrorReference(const Trajectory& gt, const Trajectory& est, const ScaleErrorOptions& options) {
  return ComputeScaleErrors(gt, est, options).reference;
}

std::optional<double> ScaleErrorPrinted(const Trajectory& gt, const Trajectory& est, double eps) {
  ScaleErrorOptions options;
  options.eps = eps;
  return ComputeScaleErrors(gt, est, options).printed;
}

IndexPairs RpePairsByFrames(std::size_t poses, std::size_t delta_frames) {
  IndexPairs pairs;
  if (delta_frames == 0 || poses <= delta_frames) return pairs;
  pairs.reserve(poses - delta_frames);
  for (std::size_t i = 0; i + delta_frames < poses; ++i) pairs.emplace_back(i, i + delta_frames);
  return pairs;
}

IndexPairs RpePairsByDistance(const std::vector<double>& d, double delta_m, double tolerance) {
  IndexPairs pairs;
  pairs.reserve(d.size());
  const std::size_t n = d.size();
  std::size_t j = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double target = d[i] + delta_m;
    if (j <= i) j = i + 1;
    // Advance while the next frame is at least as close to the target; d is
    // non-decreasing, so the closest j for later i never lies behind.
    while (j + 1 < n && std::abs(d[j + 1] - target) <= std::abs(d[j] - target)) ++j;
    if (j >= n) break;
    if (std::abs(d[j] - target) <= delta_m * tolerance) pairs.emplace_back(i, j);
  }
  return pairs;
}

void RelativePoseErrors(const Trajectory& gt, const Trajectory& est, const IndexPairs& pairs,
                        std::vector<double>& translation_m, std::vector<double>& rotation_deg) {
  translation_m.resize(pairs.size());
  rotation_deg.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    const Rigid3d gt_motion = RelativePose(gt.poses[i], gt.poses[j]);
    const Rigid3d est_motion = RelativePose(est.poses[i], est.poses[j]);
    // E = gt_motion^-1 est_motion; trace(R_g^T R_e) is the elementwise product sum.
    const Eigen::Vector3d t = gt_motion.rotation.transpose() * (est_motion.translation - gt_motion.translation);
    const double trace = gt_motion.rotation.cwiseProduct(est_motion.rotation).sum();
    translation_m[k] = t.norm();
    rotation_deg[k] = std::acos(std::clamp((trace - 1.0) * 0.5, -1.0, 1.0)) * 180.0 / std::numbers::pi;
  }
}

RpeResult RelativePoseErrorFrames(const Trajectory& gt, const Trajectory& est, std::size_t delta_frames,
                                  RpeSeries* series) {
  CheckSameSize(gt, est, "RPE");
  IndexPairs pairs = RpePairsByFrames(gt.size(), delta_frames);
  std::vector<double> translation, rotation;
  RelativePoseErrors(gt, est, pairs, translation, rotation);
  return Summarise(RpeDeltaUnit::kFrames, static_cast<double>(delta_frames), std::move(pairs), std::move(translation),
                   std::move(rotation), series);
}

RpeResult RelativePoseErrorDistance(const Trajectory& gt, const Trajectory& est, double delta_m, double tolerance) {
  return RelativePoseErrorDistance(gt, est, PathDistances(gt), delta_m, tolerance);
}

RpeResult RelativePoseErrorDistance(const Trajectory& gt, const Trajectory& est, const std::vector<double>& d,
                                    double delta_m, double tolerance, RpeSeries* series) {
  CheckSameSize(gt, est, "RPE");
  if (d.size() != gt.size()) throw InputError("RPE: one GT distance per pose expected");
  IndexPairs pairs = RpePairsByDistance(d, delta_m, tolerance);
  std::vector<double> translation, rotation;
  RelativePoseErrors(gt, est, pairs, translation, rotation);
  return Summarise(RpeDeltaUnit::kMeters, delta_m, std::move(pairs), std::move(translation), std::move(rotation),
                   series);
}

}  // namespace vo
