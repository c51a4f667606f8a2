#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "metrics/pose.h"
#include "metrics/statistics.h"
#include "metrics/trajectory.h"

namespace vo {

// Relative pose error, the way evo_rpe defines it (evo.core.metrics.RPE with
// evo.core.filters for the pairs). For each index pair (i, j):
//   E = inverse(inverse(G_i) G_j) inverse(P_i) P_j
// (G = ground truth, P = estimate after the run's alignment), translation
// error |t(E)| in m and rotation error angle(R_E) in deg. Which inverse and
// which angle formula is a protocol field (PoseInverse, RotationAngleMethod):
// evo uses R^T and the quaternion angle, kitti-odom-eval np.linalg.inv and the
// trace angle; on files printed in single precision the two differ by percents
// for 1-frame rotations.

// How the distance between the two poses of a pair is measured.
enum class RpeUnit {
  kFrames,   // index difference (evo -u f)
  kMeters,   // travelled path length (evo -u m)
  kDegrees,  // rotation angle (evo -u d); accumulated along the path for
  kRadians,  // consecutive pairs, direct between the two poses for all pairs
};
std::string ToString(RpeUnit unit);                      // frames, m, deg, rad
std::optional<RpeUnit> ParseRpeUnit(std::string_view name);  // also evo's f, d, r

enum class RpePairs {
  // Non-overlapping: the end of one pair starts the next (evo's default).
  // frames: 0, d, 2d, ...; m: a pair ends at the first pose whose accumulated
  // path since the pair's start reaches delta, and, as evo does, the first
  // start is the first pose whose path from pose 0 reaches delta; deg/rad:
  // the same with the accumulated rotation angle, starting at pose 0.
  kConsecutive,
  // Every pose starts a pair (evo --all_pairs). frames: (i, i + d); m: the j > i
  // whose path distance from i is closest to delta, the earliest on a tie,
  // kept when within tolerance x delta; deg/rad: every j > i whose direct
  // angle to i lies within delta +- tolerance x delta (quadratic in N, as evo).
  kAll,
};
std::string ToString(RpePairs pairs);  // consecutive, all
std::optional<RpePairs> ParseRpePairs(std::string_view name);

// Which trajectory the distances (m, deg, rad) are measured on. evo measures on
// the estimate unless --pairs_from_reference, so two methods are scored on
// different pairs; on GT every method gets the same pairs.
enum class RpePairsFrom { kEstimate, kGroundTruth };
std::string ToString(RpePairsFrom from);  // est, gt
std::optional<RpePairsFrom> ParseRpePairsFrom(std::string_view name);

struct RpeOptions {
  double delta = 1.0;
  RpeUnit unit = RpeUnit::kFrames;
  RpePairs pairs = RpePairs::kConsecutive;
  RpePairsFrom pairs_from = RpePairsFrom::kGroundTruth;
  // Relative to delta, all-pairs only (evo --delta_tol, default 0.1).
  double tolerance = 0.1;
};

// Throws OptionError naming the option and value for a delta that is not
// positive and finite, a frame delta that is not an integer, an angle delta
// beyond 180 deg (pi rad, the largest rotation angle) or a negative tolerance.
void ValidateRpeOptions(const RpeOptions& options);

// "delta 10 (m), all pairs from GT, tolerance 0.1": the pairs an RPE was
// computed on, as tables and reports print it next to the numbers.
std::string DescribeRpeOptions(const RpeOptions& options);

using IndexPairs = std::vector<std::pair<std::size_t, std::size_t>>;

// The pairs on `poses` (GT or the aligned estimate). Linear in the number of
// poses for every mode but all pairs by angle (quadratic, like evo's).
// Conventions give the relative rotations of the angle modes.
IndexPairs RpePairIndices(const Trajectory& poses, const RpeOptions& options, PoseInverse inverse,
                          RotationAngleMethod angle);

// All pairs by distance as evo's filter_pairs_by_path writes it: for each
// start a search over every later pose, O(N^2). Kept as the reference the
// two-pointer sweep of RpePairIndices is tested against.
IndexPairs RpePairsByDistanceReference(const std::vector<double>& distances, double delta_m, double tolerance_m);

struct RpeResult {
  RpeOptions options;
  Statistics translation_m;
  Statistics rotation_deg;
  std::size_t pairs() const { return translation_m.count; }
};

// The pairs and per-pair errors an RpeResult summarises (plots, the Python
// module's arrays), in pair order.
struct RpeSeries {
  IndexPairs pairs;
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;
};

// The RPE of `est` against `gt` (associated, equal length, already aligned).
// No pair (delta longer than the trajectory) gives count 0, undefined
// statistics; the caller decides whether that is an error. When `series` is
// given it receives the pairs and their errors (one copy of the errors).
RpeResult RelativePoseError(const Trajectory& gt, const Trajectory& est, const RpeOptions& options,
                            PoseInverse inverse, RotationAngleMethod angle, RpeSeries* series = nullptr);

// The errors of given pairs, translation (m) and rotation (deg), in pair order.
void RelativePoseErrors(const Trajectory& gt, const Trajectory& est, const IndexPairs& pairs, PoseInverse inverse,
                        RotationAngleMethod angle, std::vector<double>& translation_m,
                        std::vector<double>& rotation_deg);

}  // namespace vo
