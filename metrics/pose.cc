#include "metrics/pose.h"

#include <algorithm>
#include <cmath>

namespace vo {

Rigid3d Rigid3d::FromQuaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  return Rigid3d(q.normalized().toRotationMatrix(), t);
}

Rigid3d Rigid3d::FromMatrix(const Eigen::Matrix<double, 3, 4>& m) {
  return Rigid3d(m.leftCols<3>(), m.col(3));
}

Eigen::Matrix<double, 3, 4> Rigid3d::ToMatrix3x4() const {
  Eigen::Matrix<double, 3, 4> m;
  m.leftCols<3>() = rotation;
  m.col(3) = translation;
  return m;
}

Sim3d Sim3d::Inverse() const {
  Sim3d inv;
  inv.scale = 1.0 / scale;
  inv.rotation = rotation.transpose();
  inv.translation = -(inv.scale * (inv.rotation * translation));
  return inv;
}

Rigid3d Sim3d::Apply(const Rigid3d& pose) const {
  return Rigid3d(rotation * pose.rotation, (*this) * pose.translation);
}

double RotationAngle(const Eigen::Matrix3d& rotation) {
  const double c = std::clamp((rotation.trace() - 1.0) * 0.5, -1.0, 1.0);
  return std::acos(c);
}

std::string ToString(PoseInverse inverse) { return inverse == PoseInverse::kMatrix ? "matrix" : "transpose"; }

std::optional<PoseInverse> ParsePoseInverse(std::string_view name) {
  if (name == "matrix") return PoseInverse::kMatrix;
  if (name == "transpose") return PoseInverse::kTranspose;
  return std::nullopt;
}

Rigid3d Inverse(const Rigid3d& pose, PoseInverse inverse) {
  if (inverse == PoseInverse::kTranspose) return pose.Inverse();
  Rigid3d out;
  out.rotation = pose.rotation.inverse();
  out.translation = -(out.rotation * pose.translation);
  return out;
}

Rigid3d RelativePose(const Rigid3d& a, const Rigid3d& b, PoseInverse inverse) { return Inverse(a, inverse) * b; }

std::string ToString(RotationAngleMethod method) {
  return method == RotationAngleMethod::kTrace ? "trace" : "quaternion";
}

std::optional<RotationAngleMethod> ParseRotationAngleMethod(std::string_view name) {
  if (name == "trace") return RotationAngleMethod::kTrace;
  if (name == "quaternion") return RotationAngleMethod::kQuaternion;
  return std::nullopt;
}

Eigen::Quaterniond QuaternionFromMatrix(const Eigen::Matrix3d& m) {
  // Of the four equivalent expressions of (x, y, z, w) the one with the largest
  // leading term (trace or a diagonal entry) divides by the least small number.
  const double trace = m.trace();
  int choice = 3;
  double best = trace;
  for (int i = 0; i < 3; ++i) {
    if (m(i, i) > best) {
      best = m(i, i);
      choice = i;
    }
  }
  double q[4];  // x, y, z, w
  if (choice == 3) {
    q[0] = m(2, 1) - m(1, 2);
    q[1] = m(0, 2) - m(2, 0);
    q[2] = m(1, 0) - m(0, 1);
    q[3] = 1.0 + trace;
  } else {
    const int i = choice, j = (i + 1) % 3, k = (j + 1) % 3;
    q[i] = 1.0 - trace + 2.0 * m(i, i);
    q[j] = m(j, i) + m(i, j);
    q[k] = m(k, i) + m(i, k);
    q[3] = m(k, j) - m(j, k);
  }
  double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (q[3] < 0.0) norm = -norm;
  return Eigen::Quaterniond(q[3] / norm, q[0] / norm, q[1] / norm, q[2] / norm);
}

double RotationAngle(const Eigen::Matrix3d& rotation, RotationAngleMethod method) {
  if (method == RotationAngleMethod::kTrace) return RotationAngle(rotation);
  const Eigen::Quaterniond q = QuaternionFromMatrix(rotation);
  return 2.0 * std::atan2(q.vec().norm(), q.w());
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d x = m;
  for (int step = 0; step < 8; ++step) {
    const Eigen::Matrix3d gram = x.transpose() * x;
    if ((gram - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() <= 1e-15) break;
    x = x * (3.0 * Eigen::Matrix3d::Identity() - gram) * 0.5;
  }
  return x;
}

double OrthonormalityError(const Eigen::Matrix3d& rotation) {
  // max |R^T R - I|: R^T R is symmetric, so its six distinct entries (the
  // columns' dot products) hold the maximum. Every pose read from a file or an
  // array goes through here (a million poses), so not the full 3x3 product.
  const auto c0 = rotation.col(0), c1 = rotation.col(1), c2 = rotation.col(2);
  return std::max({std::abs(c0.squaredNorm() - 1.0), std::abs(c1.squaredNorm() - 1.0), std::abs(c2.squaredNorm() - 1.0),
                   std::abs(c0.dot(c1)), std::abs(c0.dot(c2)), std::abs(c1.dot(c2))});
}

bool IsRotation(const Eigen::Matrix3d& rotation, double tolerance) {
  if (!rotation.allFinite()) return false;
  // det R as the triple product c0 . (c1 x c2).
  return OrthonormalityError(rotation) <= tolerance &&
         rotation.col(0).dot(rotation.col(1).cross(rotation.col(2))) > 0.0;
}

}  // namespace vo
