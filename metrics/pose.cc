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
  return (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

bool IsRotation(const Eigen::Matrix3d& rotation, double tolerance) {
  if (!rotation.allFinite()) return false;
  return OrthonormalityError(rotation) <= tolerance && rotation.determinant() > 0.0;
}

}  // namespace vo
