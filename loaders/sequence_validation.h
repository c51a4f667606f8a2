#pragma once

// Format-independent checks of a loaded Sequence (`vo-bench validate`): the
// checks a dataset builder needs whatever the source format. Format-specific
// checks (a GTA clip's frames.csv, ...) live with their format and report
// the same issue type (gta_capture_format/validator.h).
//
// Note: gta_capture_format/validator.h and loaders/kitti_odometry.h both
// define vo::ImageSize; do not include this header and kitti_odometry.h in one
// translation unit.

#include <cstddef>
#include <cstdint>

#include "gta_capture_format/validator.h"
#include "loaders/loader.h"
#include "loaders/sequence.h"

namespace vo {

// Timing. A median frame rate outside [kMinPlausibleRateHz, kMaxPlausibleRateHz]
// is a warning (driving cameras run at 10-30 Hz); so is a step longer than
// kMaxGapInMedianPeriods median periods (dropped frames). A step <= 0 (a
// repeated or backwards stamp) is an error.
inline constexpr double kMinPlausibleRateHz = 1.0;
inline constexpr double kMaxPlausibleRateHz = 100.0;
inline constexpr double kMaxGapInMedianPeriods = 3.0;

// Motion, from consecutive GT poses and t_ns (finite differences over the
// frame times). Above these a road vehicle does not go: a jump is a teleport,
// a GT glitch or a wrong timestamp. Warnings (the data may still be usable).
//   speed_i = |p_i - p_(i-1)| / (t_i - t_(i-1))                  > 70 m/s (252 km/h)
//   accel_i = |v_i - v_(i-1)| / ((t_i - t_(i-2)) / 2)            > 20 m/s^2 (~2 g)
//   yaw_i   = |atan2(R(0,2), R(2,2))| / (t_i - t_(i-1)),
//             R = R_(i-1)^T R_i, the heading change about the camera's
//             y (down) axis                                      > 120 deg/s
inline constexpr double kMaxPlausibleSpeedMps = 70.0;
inline constexpr double kMaxPlausibleAccelerationMps2 = 20.0;
inline constexpr double kMaxPlausibleYawRateDegPerS = 120.0;
// A rotation is valid when max |(R^T R - I)_ij| <= this and det R > 0 (KITTI
// poses files print 7 significant digits, so ~1e-6 is normal).
inline constexpr double kValidPoseRotationTolerance = 1e-4;

// Intrinsics (checked when fx or fy is non-zero, or provenance is not
// unknown): fx, fy > 0, width, height > 0 and the principal point inside the
// image are errors; fx/fy outside [kMinAspect, kMaxAspect] and a horizontal
// field of view 2 atan(W / 2 fx) outside [kMinFovDeg, kMaxFovDeg] warnings.
inline constexpr double kMinFocalAspect = 0.5;
inline constexpr double kMaxFocalAspect = 2.0;
inline constexpr double kMinFovDeg = 10.0;
inline constexpr double kMaxFovDeg = 170.0;

// More issues of one kind in one sequence than this are summarised in one
// extra issue ("... N more frames"), so a systematic problem does not flood the report.
inline constexpr std::size_t kMaxIssuesPerCheck = 10;

struct SequenceValidationOptions {
  bool check_images = true;      // existence and header size of every image
  bool decode_all = false;       // decode every image, not just the sample
  std::size_t decode_every = 100;  // sample: first, last and every N-th image
};

// Appends the issues of `sequence` to `report` (never throws for bad data).
// Image issues name the image file; the other checks name `origin` (e.g. the
// dataset root) as file, with the frame index.
void ValidateTimestamps(const Sequence& sequence, const std::string& origin, ValidationReport& report);
void ValidatePoses(const Sequence& sequence, const std::string& origin, ValidationReport& report);
void ValidateCamera(const Camera& camera, const std::string& origin, std::int64_t frame, ValidationReport& report);
void ValidateImages(const Sequence& sequence, const SequenceValidationOptions& options, ValidationReport& report);
void ValidateTags(const Sequence& sequence, const std::string& origin, ValidationReport& report);

// Every check above.
ValidationReport ValidateSequence(const Sequence& sequence, const SequenceValidationOptions& options = {},
                                  const std::string& origin = "");

// What `vo-bench validate` checks for one loaded sequence of `loader`'s
// dataset: ValidateSequence, and for a GTA capture its clip's own files
// (ValidateGtaClip: clip.json, frames.csv rows, camera jumps, images).
// `vo-bench run` refuses a sequence with an error here (unless --no-validate).
ValidationReport ValidateLoadedSequence(const DatasetLoader& loader, const Sequence& sequence,
                                        const SequenceValidationOptions& options = {});

// One issue as one line: "FILE:LINE: frame N: message" (the parts it has).
std::string IssueText(const ValidationIssue& issue);

}  // namespace vo
