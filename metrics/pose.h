#pragma once

#include <optional>
#include <string>
#include <string_view>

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

// How a pose [R|t] is inverted. The two agree for an exact rotation; they
// differ for rotations read from files that print ~7 significant digits
// (R^T R = I only to ~1e-7), and that difference reaches the rotation angle
// of small relative motions through acos near 1:
//  kMatrix:    [R^-1 | -R^-1 t] with the general matrix inverse of R, as the
//              KITTI devkit (Matrix::inv) and kitti-odom-eval (np.linalg.inv)
//              invert. inverse(P) P = I whatever R's orthonormality.
//  kTranspose: [R^T | -R^T t], as evo (lie.se3_inverse) and Rigid3d::Inverse.
enum class PoseInverse { kMatrix, kTranspose };
std::string ToString(PoseInverse inverse);  // "matrix", "transpose"
std::optional<PoseInverse> ParsePoseInverse(std::string_view name);
Rigid3d Inverse(const Rigid3d& pose, PoseInverse inverse);
// inverse(a) b under the given convention.
Rigid3d RelativePose(const Rigid3d& a, const Rigid3d& b, PoseInverse inverse);

// How the angle of a rotation matrix is measured. Equal for an exact rotation.
//  kTrace:      acos(clamp((trace R - 1) / 2)), the devkit and kitti-odom-eval
//               form. A non-orthonormal R (R^T R = I + S) moves the trace by
//               ~trace(S) and the angle of a small rotation by far more.
//  kQuaternion: 2 atan2(|v|, |w|) of the unit quaternion (v, w) built from R
//               by choosing the largest of trace and diagonal (Markley 2008),
//               the norm of the SO(3) log evo takes through scipy's
//               Rotation.from_matrix(...).as_rotvec(). A small rotation's angle
//               then comes from the antisymmetric part of R, which
//               non-orthonormality leaves alone to first order.
enum class RotationAngleMethod { kTrace, kQuaternion };
std::string ToString(RotationAngleMethod method);  // "trace", "quaternion"
std::optional<RotationAngleMethod> ParseRotationAngleMethod(std::string_view name);
double RotationAngle(const Eigen::Matrix3d& rotation, RotationAngleMethod method);

// The unit quaternion of a 3x3 matrix as scipy's Rotation.from_matrix built
// it up to 1.17 (Markley's choice among trace and diagonal, then normalised;
// scipy 1.18 first orthogonalises, which moves a ~1e-7-non-orthonormal input's
// quaternion by ~1e-7). w >= 0.
Eigen::Quaterniond QuaternionFromMatrix(const Eigen::Matrix3d& m);

// The rotation nearest to m in the Frobenius norm (the orthogonal polar
// factor), by Newton-Schulz steps X <- X (3I - X^T X) / 2, which converge
// quadratically when m is within ~0.5 of orthonormal (the files and backends
// vo-bench accepts are within 1e-3, kRotationTolerance). Used before
// composing rotations that were printed or computed in single precision, so
// that their non-orthonormality does not accumulate along a chain.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);

// Largest |(R^T R - I)_ij| and the determinant; a rotation passes when the
// first is at most `tolerance` and the determinant is positive.
double OrthonormalityError(const Eigen::Matrix3d& rotation);
bool IsRotation(const Eigen::Matrix3d& rotation, double tolerance);

}  // namespace vo
