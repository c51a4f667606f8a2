#include "metrics/trajectory_errors.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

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

}  // namespace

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

ApeResult AbsolutePoseError(const Trajectory& gt, const Trajectory& est, PoseInverse inverse,
                            RotationAngleMethod angle, ApeSeries* series) {
  CheckSameSize(gt, est, "APE");
  std::vector<double> rotation(gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const Eigen::Matrix3d error = Inverse(est.poses[i], inverse).rotation * gt.poses[i].rotation;
    rotation[i] = RotationAngle(error, angle) * 180.0 / std::numbers::pi;
  }
  std::vector<double> translation = PositionErrors(gt, est);
  if (series != nullptr) {
    // The statistics consume their vectors (the median reorders them).
    series->translation_m = translation;
    series->rotation_deg = rotation;
  }
  ApeResult out;
  out.translation_m = ComputeStatistics(std::move(translation));
  out.rotation_deg = ComputeStatistics(std::move(rotation));
  return out;
}

}  // namespace vo
