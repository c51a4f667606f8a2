#include "metrics/alignment.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo {

std::string ToString(Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone: return "none";
    case Alignment::kScale: return "scale";
    case Alignment::kScale7Dof: return "scale-7dof";
    case Alignment::kPerFrameScale: return "per-frame-scale";
    case Alignment::kSe3: return "se3";
    case Alignment::kSim3: return "sim3";
    case Alignment::kPosYaw: return "posyaw";
  }
  return "none";
}

const std::vector<Alignment>& AllAlignments() {
  static const std::vector<Alignment> all = {Alignment::kNone,          Alignment::kScale, Alignment::kScale7Dof,
                                             Alignment::kPerFrameScale, Alignment::kSe3,   Alignment::kSim3,
                                             Alignment::kPosYaw};
  return all;
}

std::optional<Alignment> ParseAlignment(const std::string& name) {
  const std::string canonical = CanonicalName(name);
  for (Alignment a : AllAlignments()) {
    if (ToString(a) == canonical) return a;
  }
  // The peers' names for the same modes (kitti-odom-eval --align 6dof /
  // 7dof; the group names as papers write them).
  if (canonical == "6dof" || canonical == "se(3)") return Alignment::kSe3;
  if (canonical == "7dof" || canonical == "sim(3)") return Alignment::kSim3;
  return std::nullopt;
}

std::vector<std::string> AlignmentNames() {
  std::vector<std::string> names;
  for (Alignment a : AllAlignments()) names.push_back(ToString(a));
  return names;
}

bool IsPrivileged(Alignment alignment) { return alignment != Alignment::kNone; }

bool IsPrivileged(const AlignmentOptions& options) { return IsPrivileged(options.mode) || options.origin; }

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

namespace {

// Maximises trace(R(axis, theta) C): with Rodrigues' formula the trace is
// cos(theta) (trace C - a^T C a) + sin(theta) trace([a]x C) + a^T C a.
Eigen::Matrix3d BestRotationAbout(const Eigen::Matrix3d& c, const Eigen::Vector3d& axis) {
  Eigen::Matrix3d skew;
  skew << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
  const double cos_part = c.trace() - axis.dot(c * axis);
  const double sin_part = (skew * c).trace();
  if (std::hypot(cos_part, sin_part) <= 1e-12 * std::max(1.0, c.cwiseAbs().maxCoeff())) {
    throw InputError("alignment: the yaw about the vertical axis is undetermined (the positions do not move "
                     "across it)");
  }
  return Eigen::AngleAxisd(std::atan2(sin_part, cos_part), axis).toRotationMatrix();
}

template <typename Src, typename Dst>
Sim3d PositionYaw(Eigen::Index n, const Src& src, const Dst& dst, const Eigen::Vector3d& axis) {
  if (n < 2) throw InputError("alignment: " + std::to_string(n) + " pose(s); a position-yaw fit needs at least 2");
  Eigen::Vector3d mean_src = Eigen::Vector3d::Zero(), mean_dst = Eigen::Vector3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    mean_src += src(i);
    mean_dst += dst(i);
  }
  mean_src /= static_cast<double>(n);
  mean_dst /= static_cast<double>(n);
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) c.noalias() += (src(i) - mean_src) * (dst(i) - mean_dst).transpose();
  Sim3d result;
  result.rotation = BestRotationAbout(c, axis);
  result.translation = mean_dst - result.rotation * mean_src;
  return result;
}

Eigen::Vector3d Axis(int index) {
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  axis(index) = 1.0;
  return axis;
}

}  // namespace

Sim3d PositionYawAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst, const Eigen::Vector3d& axis) {
  if (src.cols() != dst.cols()) throw InputError("alignment: point counts differ");
  return PositionYaw(
      src.cols(), [&](Eigen::Index i) -> Eigen::Vector3d { return src.col(i); },
      [&](Eigen::Index i) -> Eigen::Vector3d { return dst.col(i); }, axis.normalized());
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

// Positions only: p'_i = p'_(i-1) + s_i (p_i - p_(i-1)). This is the
// rescaled relative translation R_(i-1) (s_i t_i) composed along the
// estimate's own rotation R_(i-1) (R_(i-1) t_i = p_i - p_(i-1)), written
// without forming R_(i-1) R_(i-1)^-1; rotations are never touched.
void PerFrameScaleInPlace(const Trajectory& gt, Trajectory& est) {
  if (est.empty()) return;
  Eigen::Vector3d previous_original = est.poses[0].translation;
  for (std::size_t i = 1; i < est.size(); ++i) {
    const Eigen::Vector3d step = est.poses[i].translation - previous_original;
    previous_original = est.poses[i].translation;
    const double gt_length = (gt.poses[i].translation - gt.poses[i - 1].translation).norm();
    const double est_length = step.norm();
    const double scale = est_length > 0.0 ? gt_length / est_length : 1.0;
    est.poses[i].translation = est.poses[i - 1].translation + scale * step;
  }
}

std::string Count(std::size_t n) { return std::to_string(n); }

// x -> a(b(x)).
Sim3d Compose(const Sim3d& a, const Sim3d& b) {
  return Sim3d(a.scale * b.scale, a.rotation * b.rotation, a.scale * (a.rotation * b.translation) + a.translation);
}

}  // namespace

Trajectory PerFrameScaleAligned(const Trajectory& gt, const Trajectory& est) {
  Trajectory out = est;
  PerFrameScaleInPlace(gt, out);
  return out;
}

AlignmentResult AlignEstimate(const Trajectory& gt, Trajectory& est, Alignment mode) {
  AlignmentOptions options;
  options.mode = mode;
  return AlignEstimate(gt, est, options);
}

AlignmentResult AlignEstimate(const Trajectory& gt, Trajectory& est, const AlignmentOptions& o) {
  if (gt.size() != est.size()) throw InputError("alignment: GT and estimate have different lengths");
  const std::string name = ToString(o.mode);
  if (o.frames > est.size()) {
    throw OptionError("--align-frames", Count(o.frames),
                      "the estimate has " + Count(est.size()) + " paired poses; expected at most that many");
  }
  if (o.frames > 0 && (o.mode == Alignment::kNone || o.mode == Alignment::kPerFrameScale)) {
    throw OptionError("--align-frames", Count(o.frames),
                      "--align " + name + " estimates nothing; expected --align scale, scale-7dof, se3, sim3 or posyaw");
  }
  if (o.origin && o.mode != Alignment::kNone && o.mode != Alignment::kScale && o.mode != Alignment::kScale7Dof) {
    throw OptionError("--align-origin", "with --align " + name,
                      "expected --align none, scale or scale-7dof (a rigid alignment already places the origin; evo "
                      "refuses --align_origin with -a too)");
  }
  if (o.yaw_axis < 0 || o.yaw_axis > 2) throw OptionError("--yaw-axis", Count(static_cast<std::size_t>(o.yaw_axis)), "expected x, y or z");

  AlignmentResult result;
  result.mode = o.mode;
  result.privileged = IsPrivileged(o);
  const std::size_t used = o.frames == 0 ? est.size() : o.frames;
  const auto n = static_cast<Eigen::Index>(used);
  auto est_position = [&](Eigen::Index i) -> const Eigen::Vector3d& {
    return est.poses[static_cast<std::size_t>(i)].translation;
  };
  auto gt_position = [&](Eigen::Index i) -> const Eigen::Vector3d& {
    return gt.poses[static_cast<std::size_t>(i)].translation;
  };
  const std::string where = o.frames == 0 ? "on all " + Count(used) + " poses" : "on the first " + Count(used) + " poses";
  auto rethrow = [&](const InputError& e) {
    throw OptionError("--align", name, std::string(e.what()) + " (" + where + "; " +
                                           (o.frames == 0 ? "expected a trajectory that moves in 2 dimensions"
                                                          : "expected a larger --align-frames") +
                                           ")");
  };
  if (o.mode != Alignment::kNone && o.mode != Alignment::kPerFrameScale) result.frames_used = used;
  try {
    switch (o.mode) {
      case Alignment::kNone:
        break;
      case Alignment::kPerFrameScale:
        PerFrameScaleInPlace(gt, est);
        break;
      case Alignment::kScale: {
        double num = 0.0, den = 0.0;
        for (std::size_t i = 0; i < used; ++i) {
          num += est.poses[i].translation.dot(gt.poses[i].translation);
          den += est.poses[i].translation.squaredNorm();
        }
        if (den <= 0.0) throw InputError("alignment: the estimate does not move; the least-squares scale is undefined");
        result.transform.scale = num / den;
        break;
      }
      case Alignment::kScale7Dof:
        if (n < 3) throw InputError("alignment: Umeyama needs at least 3 poses, got " + Count(used));
        result.transform.scale = Umeyama(n, est_position, gt_position, true).scale;
        break;
      case Alignment::kSe3:
      case Alignment::kSim3:
        if (o.mode == Alignment::kSe3 && used == 1) {
          // rpg / ov_eval se3single: R = R_G0 R_E0^T, t = p_G0 - R p_E0.
          result.transform.rotation = gt.poses[0].rotation * est.poses[0].rotation.transpose();
          result.transform.translation = gt.poses[0].translation - result.transform.rotation * est.poses[0].translation;
          break;
        }
        if (n < 3) throw InputError("alignment: Umeyama needs at least 3 poses, got " + Count(used));
        result.transform = Umeyama(n, est_position, gt_position, o.mode == Alignment::kSim3);
        break;
      case Alignment::kPosYaw:
        if (used == 1) {
          // rpg / ov_eval posyawsingle: the yaw that best turns R_E0 into R_G0.
          result.transform.rotation =
              BestRotationAbout(est.poses[0].rotation * gt.poses[0].rotation.transpose(), Axis(o.yaw_axis));
          result.transform.translation = gt.poses[0].translation - result.transform.rotation * est.poses[0].translation;
          break;
        }
        result.transform = PositionYaw(n, est_position, gt_position, Axis(o.yaw_axis));
        break;
    }
  } catch (const OptionError&) {
    throw;
  } catch (const InputError& e) {
    rethrow(e);
  }
  if (o.mode != Alignment::kNone && o.mode != Alignment::kPerFrameScale) {
    for (Rigid3d& pose : est.poses) pose = result.transform.Apply(pose);
  }
  if (o.origin && !est.empty()) {
    const Rigid3d to_origin = gt.poses[0] * Inverse(est.poses[0], o.inverse);
    for (Rigid3d& pose : est.poses) pose = to_origin * pose;
    result.transform = Compose(Sim3d(1.0, to_origin.rotation, to_origin.translation), result.transform);
    result.origin = true;
  }
  return result;
}

}  // namespace vo
