#include "metrics/alignment.h"

#include <Eigen/SVD>

#include "util/input_error.h"

namespace vo {

std::string ToString(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone: return "none";
    case Alignment::kScale: return "scale";
    case Alignment::kPerFrameScale: return "per-frame-scale";
    case Alignment::kSe3: return "se3";
    case Alignment::kSim3: return "sim3";
  }
  return "none";
}

std::optional<Alignment> ParseAlignment(const std::string& name) {
  for (Alignment a : {Alignment::kNone, Alignment::kScale, Alignment::kPerFrameScale, Alignment::kSe3, Alignment::kSim3}) {
    if (ToString(a) == name) return a;
  }
  return std::nullopt;
}

bool IsPrivileged(Alignment alignment) { return alignment != Alignment::kNone; }

Eigen::Matrix3Xd Positions(const Trajectory& trajectory) {
  Eigen::Matrix3Xd points(3, static_cast<Eigen::Index>(trajectory.size()));
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    points.col(static_cast<Eigen::Index>(i)) = trajectory.poses[i].translation;
  }
  return points;
}

namespace {

// Umeyama over n point pairs given by accessors, so trajectories need not be
// copied into matrices first.
template <typename Src, typename Dst>
Sim3d Umeyama(Eigen::Index n, const Src& src, const Dst& dst, bool with_scale) {
  if (n < 3) throw InputError("alignment: " + std::to_string(n) + " poses; Umeyama needs at least 3");
  const double inv_n = 1.0 / static_cast<double>(n);
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero(), mean_dst = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    mean_src += src(i);
    mean_dst += dst(i);
  }
  mean_src *= inv_n;
  mean_dst *= inv_n;
  Eigen::Matrix3d sigma = Eigen::Matrix3d::Zero();
  double var_src = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d a = src(i) - mean_src;
    const Eigen::Vector3d b = dst(i) - mean_dst;
    sigma.noalias() += b * a.transpose();
    var_src += a.squaredNorm();
  }
  sigma *= inv_n;
  var_src *= inv_n;
  if (var_src <= 1e-18) throw InputError("alignment: the estimate's positions are all equal; cannot align");

  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d singular = svd.singularValues();
  if (singular(1) <= 1e-12 * std::max(1.0, singular(0))) {
    throw InputError("alignment: positions are collinear (rank < 2); rotation is not determined");
  }
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) s(2, 2) = -1.0;
  Sim3d result;
  result.rotation = svd.matrixU() * s * svd.matrixV().transpose();
  result.scale = with_scale ? (singular.asDiagonal() * s).trace() / var_src : 1.0;
  result.translation = mean_dst - result.scale * (result.rotation * mean_src);
  return result;
}

}  // namespace

Sim3d UmeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, bool with_scale) {
  if (src.cols() != dst.cols()) throw InputError("alignment: point counts differ");
  return Umeyama(
      src.cols(), [&](Eigen::Index i) -> Eigen::Vector3d { return src.col(i); },
      [&](Eigen::Index i) -> Eigen::Vector3d { return dst.col(i); }, with_scale);
}

double LeastSquaresScale(const Trajectory& gt, const Trajectory& est) {
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < est.size(); ++i) {
    num += est.poses[i].translation.dot(gt.poses[i].translation);
    den += est.poses[i].translation.squaredNorm();
  }
  if (den <= 0.0) throw InputError("alignment: the estimate does not move; the least-squares scale is undefined");
  return num / den;
}

namespace {

void PerFrameScaleInPlace(const Trajectory& gt, Trajectory& est) {
  if (est.empty()) return;
  Rigid3d previous_original = est.poses[0];
  for (std::size_t i = 1; i < est.size(); ++i) {
    Rigid3d step = RelativePose(previous_original, est.poses[i]);
    previous_original = est.poses[i];
    const double gt_length = (gt.poses[i].translation - gt.poses[i - 1].translation).norm();
    const double est_length = step.translation.norm();
    if (est_length > 0.0) step.translation *= gt_length / est_length;
    est.poses[i] = est.poses[i - 1] * step;
  }
}

}  // namespace

Trajectory PerFrameScaleAligned(const Trajectory& gt, const Trajectory& est) {
  Trajectory out = est;
  PerFrameScaleInPlace(gt, out);
  return out;
}

AlignmentResult AlignEstimate(const Trajectory& gt, Trajectory& est, Alignment mode) {
  if (gt.size() != est.size()) throw InputError("alignment: GT and estimate have different lengths");
  AlignmentResult result;
  result.mode = mode;
  result.privileged = IsPrivileged(mode);
  const auto n = static_cast<Eigen::Index>(est.size());
  switch (mode) {
    case Alignment::kNone:
      return result;
    case Alignment::kPerFrameScale:
      PerFrameScaleInPlace(gt, est);
      return result;
    case Alignment::kScale:
      result.transform.scale = LeastSquaresScale(gt, est);
      break;
    case Alignment::kSe3:
    case Alignment::kSim3:
      result.transform = Umeyama(
          n, [&](Eigen::Index i) -> const Eigen::Vector3d& { return est.poses[static_cast<std::size_t>(i)].translation; },
          [&](Eigen::Index i) -> const Eigen::Vector3d& { return gt.poses[static_cast<std::size_t>(i)].translation; },
          mode == Alignment::kSim3);
      break;
  }
  for (Rigid3d& pose : est.poses) pose = result.transform.Apply(pose);
  return result;
}

}  // namespace vo
