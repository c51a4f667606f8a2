#pragma once

// KITTI calibration files: the odometry benchmark's per-sequence calib.txt
// (P0..P3, Tr) and the raw recordings' per-date calib_*.txt files. Both are
// "KEY: v1 v2 ..." text, one matrix per line, row-major.

#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "loaders/sequence.h"
#include "metrics/pose.h"

namespace vo {

using Matrix34d = Eigen::Matrix<double, 3, 4>;

// One "KEY: tokens..." line. Unlabeled lines (the two-line P0/P1 form some
// KITTI copies use) get the key "P<n>" from their position.
struct CalibEntry {
  std::string key;
  std::size_t line = 0;  // 1-based
  std::vector<std::string> tokens;
};

// A parsed KITTI calibration file. Values stay text until asked for, because
// raw files mix numbers with dates (calib_time: 09-Jan-2012 13:57:47).
struct KittiCalibFile {
  std::string path;
  std::vector<CalibEntry> entries;

  const CalibEntry* Find(const std::string& key) const;
  // Exactly `count` numbers of entry `key`; `shape` names the expected layout
  // in the error ("3x4 row-major"). Throws InputError "FILE:LINE: found N
  // numbers; expected COUNT (SHAPE)", or "FILE: no KEY line" when absent.
  std::vector<double> Numbers(const std::string& key, std::size_t count, const std::string& shape) const;
  Matrix34d Matrix3x4(const std::string& key) const;
  Eigen::Matrix3d Matrix3x3(const std::string& key) const;
  Eigen::Vector3d Vector3(const std::string& key) const;
};

// Reads a calibration file (bounded: at most 1 MiB). Lines with a "KEY:"
// prefix are labeled; a file of lines without labels is the unlabeled form
// (line n is "P<n-1>"). Mixing both forms is an InputError.
KittiCalibFile ReadKittiCalibFile(const std::filesystem::path& path);

// The odometry benchmark's calib.txt: P0..P3 (rectified projections; P0 is
// required, the others as present) and Tr (Velodyne -> rectified cam0, when
// present). Every P/Tr line must hold 12 numbers and every P must be
// K [I | t] with K upper triangular, fx, fy > 0, K(2,2) = 1.
struct KittiOdometryCalib {
  std::string path;
  std::array<std::optional<Matrix34d>, 4> P;
  std::optional<Matrix34d> Tr;
};
KittiOdometryCalib ReadKittiOdometryCalib(const std::filesystem::path& path);

// Pinhole intrinsics K = P[:, 0:3] of a rectified projection, provenance calibrated.
Camera CameraFromProjection(const Matrix34d& P, int width, int height);

// The translation-only transform between rectified camera i and rectified
// cam0: P_i = K [I | t_i] gives T_cami_cam0 = [I | t_i], t_i = K^-1 P_i[:, 3]
// (exact; pykitti's t ~ (P[0,3]/fx, 0, 0) drops the y and z parts).
Rigid3d CamiFromCam0(const Matrix34d& P);

// Throws InputError naming `origin` when P is not K [I | t] with a usable K.
void CheckRectifiedProjection(const Matrix34d& P, const std::string& origin);

// KITTI raw calib_cam_to_cam.txt: the rectified projections P_rect_0X and the
// rectifying rotations R_rect_0X, X = 0..3 (as present; P_rect_00 and
// R_rect_00 are required).
struct KittiRawCamToCam {
  std::string path;
  std::array<std::optional<Matrix34d>, 4> P_rect;
  std::array<std::optional<Eigen::Matrix3d>, 4> R_rect;
};
KittiRawCamToCam ReadKittiRawCamToCam(const std::filesystem::path& path);

// KITTI raw calib_imu_to_velo.txt / calib_velo_to_cam.txt: "R:" (9 numbers,
// row-major) and "T:" (3 numbers, metres) of the rigid transform T_to_from
// (imu_to_velo gives T_velo_imu; velo_to_cam gives T_cam0unrect_velo). R must
// be a rotation to 1e-3.
Rigid3d ReadKittiRawRigid(const std::filesystem::path& path);

}  // namespace vo
