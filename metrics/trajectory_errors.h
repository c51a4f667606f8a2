#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "metrics/trajectory.h"

namespace vo {

// Summary statistics of one error array (evo's set; std is the population
// standard deviation, as numpy computes it).
struct ErrorStatistics {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0;
};
// Empty input gives count 0 (callers report the statistics as undefined).
ErrorStatistics ComputeStatistics(std::vector<double> values);

// ATE: RMSE over all frames of |p(G_i) - p(E_i)| (m). gt and est are
// associated and already aligned as the protocol says.
double AbsoluteTrajectoryError(const Trajectory& gt, const Trajectory& est);
std::vector<double> PositionErrors(const Trajectory& gt, const Trajectory& est);

// s_err in the form the ZeroVO/XVO reference evaluation computes (the one
// that produced the paper's tables): for each consecutive pair with GT step
// a > min_step_m, e = 1 - min((a+eps)/(b+eps), (b+eps)/(a+eps)); mean of e.
// A sequence without a moving step scores 0, as the reference code does.
struct ScaleErrorOptions {
  double eps = 1e-4;
  double min_step_m = 0.01;
};
double ScaleErrorReference(const Trajectory& gt, const Trajectory& est, const ScaleErrorOptions& options = {});

// Both forms in one pass over the steps.
struct ScaleErrors {
  double reference = 0;
  std::optional<double> printed;
};
ScaleErrors ComputeScaleErrors(const Trajectory& gt, const Trajectory& est, const ScaleErrorOptions& options = {});

// s_err as the paper's formula is printed: e = 1 - min(b / max(a, eps),
// a / max(b, eps)) over every consecutive pair, nothing skipped, mean over
// N - 1 pairs. Undefined (nullopt) for fewer than two poses.
std::optional<double> ScaleErrorPrinted(const Trajectory& gt, const Trajectory& est, double eps = 1e-4);

// Relative pose error over pairs chosen on the GT (evo's
// --pairs_from_reference): E = (G_i^-1 G_j)^-1 (E_i^-1 E_j) as evo writes it
// with reference Q = GT and estimate P: translation |t(E)| in m, rotation
// angle(E) in deg.
enum class RpeDeltaUnit { kFrames, kMeters };
std::string ToString(RpeDeltaUnit unit);  // "frames", "m"

struct RpeResult {
  RpeDeltaUnit delta_unit = RpeDeltaUnit::kFrames;
  double delta = 0;
  ErrorStatistics translation_m;
  ErrorStatistics rotation_deg;
};

// evo's --delta_tol default: a distance pair is kept within 10 % of delta.
inline constexpr double kRpeDistanceTolerance = 0.1;

// The (i, j) index pairs an RPE is computed on, in increasing i.
using IndexPairs = std::vector<std::pair<std::size_t, std::size_t>>;
// (i, i + delta) for every i; none when delta is 0 or not shorter than the trajectory.
IndexPairs RpePairsByFrames(std::size_t poses, std::size_t delta_frames);
// For every i, the j > i whose GT path distance is closest to d_i + delta, kept
// when within delta * tolerance; one monotone sweep (later j on a tie).
IndexPairs RpePairsByDistance(const std::vector<double>& gt_distances, double delta_m, double tolerance = kRpeDistanceTolerance);
// The translation (m) and rotation (deg) error of each pair, in pair order.
void RelativePoseErrors(const Trajectory& gt, const Trajectory& est, const IndexPairs& pairs,
                        std::vector<double>& translation_m, std::vector<double>& rotation_deg);

// The per-pair errors an RpeResult summarises, for plots and arrays.
struct RpeSeries {
  IndexPairs pairs;
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;
};

// Pairs (i, i + delta) for every i (evo --delta_unit f --all_pairs). When
// `series` is given it receives the pairs and their errors.
RpeResult RelativePoseErrorFrames(const Trajectory& gt, const Trajectory& est, std::size_t delta_frames,
                                  RpeSeries* series = nullptr);

// For every i, the j > i whose GT path distance is closest to d_i + delta,
// kept when within delta * tolerance (evo --delta_unit m --all_pairs,
// --delta_tol 0.1). Found with one monotone sweep.
RpeResult RelativePoseErrorDistance(const Trajectory& gt, const Trajectory& est, double delta_m,
                                    double tolerance = kRpeDistanceTolerance);
RpeResult RelativePoseErrorDistance(const Trajectory& gt, const Trajectory& est, const std::vector<double>& gt_distances,
                                    double delta_m, double tolerance = kRpeDistanceTolerance,
                                    RpeSeries* series = nullptr);

}  // namespace vo
