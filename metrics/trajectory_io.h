#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "metrics/trajectory.h"

namespace vo {

// The trajectory text formats evo, the KITTI devkit and the TUM tools exchange.
//  kKitti: 12 numbers a line, the row-major 3x4 [R|t] of T_world_cam; or 13 with a leading
//          integer frame index (kitti-odom-eval), stored in Trajectory::frame_ids.
//  kTum:   "timestamp tx ty tz qx qy qz qw" (seconds, quaternion scalar last); also the
//          7-column unstamped "tx ty tz qx qy qz qw" form TartanVO writes.
//  kEuroc: CSV "timestamp_ns, px, py, pz, qw, qx, qy, qz, ..." (quaternion scalar first).
enum class TrajectoryFormat { kAuto, kKitti, kTum, kEuroc };

std::string ToString(TrajectoryFormat format);  // "auto", "kitti", "tum", "euroc"
// Case-insensitive inverse of ToString; std::nullopt for any other name.
std::optional<TrajectoryFormat> ParseTrajectoryFormat(std::string_view name);
// ParseTrajectoryFormat of a value the user gave for `option`: OptionError
// "OPTION NAME: unknown format; expected auto, kitti, tum or euroc; did you mean ...".
TrajectoryFormat TrajectoryFormatOption(const std::string& name, const std::string& option);

// What to do with a TUM/EuRoC line whose stamp equals the previous pose's. Published files have a
// few: TUM fr2_desk ground truth repeats 1311868229.5760 (line 10863), evo's EuRoC V102 estimate
// repeats four stamps. kError keeps the strict rule; kKeepFirst validates the repeat fully and then
// drops it, recording its line. A stamp that goes backwards is an error either way.
enum class DuplicateStamps { kError, kKeepFirst };

struct TrajectoryReadOptions {
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  DuplicateStamps duplicate_stamps = DuplicateStamps::kError;
};

struct TrajectoryReadInfo {
  TrajectoryFormat format = TrajectoryFormat::kAuto;  // the format actually read (never kAuto)
  int columns = 0;                                    // numbers per data line
  std::size_t lines = 0;                              // lines in the file, comments and blanks included
  std::vector<std::size_t> dropped_duplicate_lines;   // 1-based; only with DuplicateStamps::kKeepFirst
};

// Reads a trajectory file. kAuto picks EuRoC for a ".csv" file or a "p_RS_R_x" header, otherwise
// goes by the column count of the first data line (12/13 KITTI, 8 TUM, 7 unstamped TUM).
// Blank lines and lines starting with '#' are skipped; numbers are separated by spaces, tabs or
// commas. KITTI rotations are kept exactly as written (checked with IsRotation against
// kRotationTolerance); quaternions are normalised after a kQuaternionNormTolerance check. Stamps
// must increase strictly (see DuplicateStamps; the first overload uses kError). Frame indices of the
// 13-column form must be non-negative integers, strictly increasing. Throws InputError
// "FILE:LINE: found ...; expected ..." on anything else.
Trajectory ReadTrajectory(const std::filesystem::path& path, TrajectoryFormat format = TrajectoryFormat::kAuto,
                          TrajectoryReadInfo* info = nullptr);
Trajectory ReadTrajectory(const std::filesystem::path& path, const TrajectoryReadOptions& options,
                          TrajectoryReadInfo* info = nullptr);

// Writes `trajectory` so that ReadTrajectory gives the same poses and stamps back: numbers with 17
// significant digits (KITTI bit-exact; TUM/EuRoC rotations pass through a double quaternion, which
// costs up to ~5 ulp), TUM seconds with 9 decimals from the integer nanoseconds. KITTI writes 13
// columns when the trajectory has frame ids; TUM writes the 7-column form when it has no stamps;
// EuRoC needs stamps. kAuto: EuRoC for ".csv", else TUM when stamped, else KITTI.
// Throws InputError when the file cannot be written or the trajectory lacks what the format needs.
void WriteTrajectory(const std::filesystem::path& path, const Trajectory& trajectory, TrajectoryFormat format);

// The checks ReadTrajectory makes on every pose, stamp and frame id, for a trajectory built in
// memory (the Python module's arrays): finite numbers, a rotation within kRotationTolerance with a
// positive determinant (the same message as for a file line), strictly increasing stamps and
// non-negative, strictly increasing frame ids, one of each per pose when present. `name` names the
// source in the message, "NAME pose I: found ...; expected ..." (I 0-based, as the array index).
// check_poses = false skips the pose checks, for poses already checked one by one with
// ValidatePose as they were made (while in cache).
void ValidateTrajectory(const Trajectory& trajectory, const std::string& name, bool check_poses = true);
// The pose checks of ValidateTrajectory for pose `index` of the source `name`.
void ValidatePose(const Rigid3d& pose, const std::string& name, std::size_t index);

// KITTI odometry times.txt: one seconds value a line, converted to int64 nanoseconds with
// exact decimal rounding. Stamps must increase strictly. Throws InputError.
std::vector<std::int64_t> ReadKittiTimes(const std::filesystem::path& path);
// Writes `t_ns` as a KITTI times.txt (9 decimals, exact from the integers), what ReadKittiTimes
// reads back bit for bit. Throws InputError when the file cannot be written or stamps do not increase.
void WriteKittiTimes(const std::filesystem::path& path, const std::vector<std::int64_t>& t_ns);

// Exact decimal seconds ("1311868164.363181", "1.403715529112143517e+09") to nanoseconds, rounded
// half away from zero; std::nullopt when `text` is not a finite decimal number or overflows int64.
std::optional<std::int64_t> ParseSecondsToNanoseconds(std::string_view text);
// Nanoseconds as seconds with exactly 9 decimals, computed with integers ("-0.000000001").
std::string FormatNanosecondsAsSeconds(std::int64_t t_ns);

inline constexpr double kRotationTolerance = 1e-3;        // max |R^T R - I| entry accepted in files
inline constexpr double kQuaternionNormTolerance = 1e-2;  // | |q| - 1 | accepted; then normalised

}  // namespace vo
