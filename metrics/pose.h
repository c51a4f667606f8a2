#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vo {

// A rigid transform x -> R x + t in double precision. Poses are camera-to-world
// (T_world_cam) unless a name says otherwise. The rotation is kept as a matrix
// so that poses read from KITTI files are used exactly as written.
struct Rigid3d {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Rigid3d() = default;
  Rigid3d(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : rotation(r), translation(t) {}
  // Quaternion in Hamilton convention; normalised here.
  static Rigid3d FromQuaternion(const Eigen::Quaterniond& q, const Eigen::Vector3d& t);
  static Rigid3d FromMatrix(const Eigen::Matrix<double, 3, 4>& m);

  Rigid3d Inverse() const {
    const Eigen::Matrix3d rt = rotation.transpose();
    return Rigid3d(rt, -(rt * translation));
  }
  Rigid3d operator*(const Rigid3d& other) const {
    return Rigid3d(rotation * other.rotation, rotation * other.translation + translation);
  }
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return rotation * point + translation; }
  Eigen::Matrix<double, 3, 4> ToMatrix3x4() const;
  Eigen::Quaterniond Quaternion() const { return Eigen::Quaterniond(rotation).normalized(); }
};

// x -> s R x + t.
struct Sim3d {
  double scale = 1.0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  Sim3d() = default;
  Sim3d(double s, const Eigen::Matrix3d& r, const Eigen::Vector3d& t) : scale(s), rotation(r), translation(t) {}

  Sim3d Inverse() const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const { return scale * (rotation * point) + translation; }
  // Applies the similarity to a camera pose: the camera centre moves with the
  // similarity and the orientation is rotated; the pose stays rigid.
  Rigid3d Apply(const Rigid3d& pose) const;
};

// a^-1 b: the pose of b expressed in a.
inline Rigid3d RelativePose(const Rigid3d& a, const Rigid3d& b) { return a.Inverse() * b; }

// The rotation angle in radians, acos(clamp((trace R - 1) / 2, -1, 1)), the
// definition the KITTI devkit and the ZeroVO evaluation use.
double RotationAngle(const Eigen::Matrix3d& rotation);

// Largest |(R^T R - I)_ij| and the determinant; a rotation passes when the
// first is at most `tolerance` and the determinant is positive.
double OrthonormalityError(const Eigen::Matrix3d& rotation);
bool IsRotation(const Eigen::Matrix3d& rotation, double tolerance);

}  // namespace vo
