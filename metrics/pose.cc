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
