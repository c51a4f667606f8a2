#include "metrics/rpe.h"

#include <cmath>
#include <numbers>
#include <utility>

#include "util/did_you_mean.h"
#include "util/number_format.h"
#include "util/input_error.h"

namespace vo {
namespace {

constexpr double kDegPerRad = 180.0 / std::numbers::pi;

bool IsAngle(RpeUnit unit) { return unit == RpeUnit::kDegrees || unit == RpeUnit::kRadians; }

IndexPairs ChainIds(const std::vector<std::size_t>& ids) {
  IndexPairs pairs;
  if (ids.size() < 2) return pairs;
  pairs.reserve(ids.size() - 1);
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

IndexPairs ByFrames(std::size_t n, std::size_t delta, RpePairs mode) {
  IndexPairs pairs;
  if (mode == RpePairs::kAll) {
    if (n > delta) {
      pairs.reserve(n - delta);
      for (std::size_t i = 0; i + delta < n; ++i) pairs.emplace_back(i, i + delta);
    }
    return pairs;
  }
  std::vector<std::size_t> ids;
  for (std::size_t i = 0; i < n; i += delta) ids.push_back(i);
  return ChainIds(ids);
}

// evo restarts the path count at every pair end and, because the count starts
// at pose 0 without recording it, the first pair starts delta metres in.
IndexPairs ByPathConsecutive(const Trajectory& t, double delta) {
  std::vector<std::size_t> ids;
  double path = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i > 0) path += (t.poses[i].translation - t.poses[i - 1].translation).norm();
    if (path >= delta) {
      ids.push_back(i);
      path = 0.0;
    }
  }
  return ChainIds(ids);
}

// For start i the candidate is the j > i minimising |f(j)|, f(j) = (d_j - d_i)
// - delta, evaluated exactly as evo does, the first such j on a tie. Rounding
// is monotone, so f is non-decreasing in j and the minimum sits on either side
// of the first j with f(j) >= 0; that index only moves forward as i grows
// (f decreases with d_i), so one sweep finds every start's candidate. A tie
// on the negative side is a run of equal f, i.e. (almost always) of equal d
// during a stop; run_start jumps to its first index in O(1).
IndexPairs ByPathAll(const std::vector<double>& d, double delta, double tolerance) {
  const std::size_t n = d.size();
  IndexPairs pairs;
  if (n < 2) return pairs;
  pairs.reserve(n);
  std::vector<std::size_t> run_start(n);
  for (std::size_t k = 0; k < n; ++k) run_start[k] = (k > 0 && d[k] == d[k - 1]) ? run_start[k - 1] : k;
  std::size_t upper = 1;  // first index > i with f >= 0, or n
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto f = [&](std::size_t k) { return (d[k] - d[i]) - delta; };
    if (upper <= i) upper = i + 1;
    while (upper < n && f(upper) < 0.0) ++upper;
    std::size_t best = n;
    double best_error = 0.0;
    if (upper > i + 1) {  // the closest from below: upper - 1, moved to the start of its run of equal f
      const std::size_t last_below = upper - 1;
      const double value = f(last_below);
      std::size_t k = last_below;
      while (k > i + 1) {
        const std::size_t jump = std::max(run_start[k], i + 1);
        if (jump < k) {
          k = jump;
          continue;
        }
        if (f(k - 1) != value) break;
        --k;
      }
      best = k;
      best_error = std::abs(value);
    }
    if (upper < n) {
      const double error = std::abs(f(upper));
      if (best == n || error < best_error) {
        best = upper;
        best_error = error;
      }
    }
    if (best_error > tolerance) continue;
    pairs.emplace_back(i, best);
  }
  return pairs;
}

double StepAngle(const Trajectory& t, std::size_t a, std::size_t b, PoseInverse inverse, RotationAngleMethod angle) {
  return RotationAngle(Inverse(t.poses[a], inverse).rotation * t.poses[b].rotation, angle);
}

IndexPairs ByAngleConsecutive(const Trajectory& t, double delta_rad, PoseInverse inverse, RotationAngleMethod angle) {
  IndexPairs pairs;
  double accumulated = 0.0;
  std::size_t start = 0;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    accumulated += StepAngle(t, i, i + 1, inverse, angle);
    if (accumulated >= delta_rad) {
      pairs.emplace_back(start, i + 1);
      accumulated = 0.0;
      start = i + 1;
    }
  }
  return pairs;
}

IndexPairs ByAngleAll(const Trajectory& t, double delta_rad, double tolerance_rad, PoseInverse inverse,
                      RotationAngleMethod angle) {
  IndexPairs pairs;
  const double lower = delta_rad - tolerance_rad, upper = delta_rad + tolerance_rad;
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    const Eigen::Matrix3d inverse_i = Inverse(t.poses[i], inverse).rotation;
    for (std::size_t j = i + 1; j < t.size(); ++j) {
      const double a = RotationAngle(inverse_i * t.poses[j].rotation, angle);
      if (lower <= a && a <= upper) pairs.emplace_back(i, j);
    }
  }
  return pairs;
}

}  // namespace

std::string ToString(RpeUnit unit) {
  switch (unit) {
    case RpeUnit::kFrames: return "frames";
    case RpeUnit::kMeters: return "m";
    case RpeUnit::kDegrees: return "deg";
    case RpeUnit::kRadians: return "rad";
  }
  return "frames";
}

std::optional<RpeUnit> ParseRpeUnit(std::string_view typed) {
  const std::string name = CanonicalName(typed);
  if (name == "frames" || name == "f") return RpeUnit::kFrames;
  if (name == "m") return RpeUnit::kMeters;
  if (name == "deg" || name == "d") return RpeUnit::kDegrees;
  if (name == "rad" || name == "r") return RpeUnit::kRadians;
  return std::nullopt;
}

std::string ToString(RpePairs pairs) { return pairs == RpePairs::kConsecutive ? "consecutive" : "all"; }

std::optional<RpePairs> ParseRpePairs(std::string_view typed) {
  const std::string name = CanonicalName(typed);
  if (name == "consecutive") return RpePairs::kConsecutive;
  if (name == "all") return RpePairs::kAll;
  return std::nullopt;
}

std::string ToString(RpePairsFrom from) { return from == RpePairsFrom::kEstimate ? "est" : "gt"; }

std::optional<RpePairsFrom> ParseRpePairsFrom(std::string_view typed) {
  const std::string name = CanonicalName(typed);
  if (name == "est") return RpePairsFrom::kEstimate;
  if (name == "gt") return RpePairsFrom::kGroundTruth;
  return std::nullopt;
}

std::string DescribeRpeOptions(const RpeOptions& o) {
  return "delta " + FormatShort(o.delta) + " (" + ToString(o.unit) + "), " + ToString(o.pairs) + " pairs from " +
         (o.pairs_from == RpePairsFrom::kGroundTruth ? "GT" : "the estimate") +
         (o.pairs == RpePairs::kAll && o.unit != RpeUnit::kFrames ? ", tolerance " + FormatShort(o.tolerance) : "");
}

void ValidateRpeOptions(const RpeOptions& o) {
  const std::string value = FormatShort(o.delta);
  if (!std::isfinite(o.delta) || o.delta <= 0.0) {
    throw OptionError("--rpe-delta", value, "expected a positive number (" + ToString(o.unit) + ")");
  }
  if (o.unit == RpeUnit::kFrames && o.delta != std::floor(o.delta)) {
    throw OptionError("--rpe-delta", value, "expected a whole number of frames with --rpe-unit frames");
  }
  const double max_angle = o.unit == RpeUnit::kDegrees ? 180.0 : std::numbers::pi;
  if (IsAngle(o.unit) && o.delta > max_angle) {
    throw OptionError("--rpe-delta", value,
                      "expected at most " + FormatShort(max_angle) + " " + ToString(o.unit) +
                          " (a rotation angle lies in [0, 180] deg)");
  }
  if (!std::isfinite(o.tolerance) || o.tolerance < 0.0) {
    throw OptionError("--rpe-delta-tol", FormatShort(o.tolerance), "expected a non-negative fraction of the delta");
  }
}

IndexPairs RpePairIndices(const Trajectory& poses, const RpeOptions& o, PoseInverse inverse, RotationAngleMethod angle) {
  ValidateRpeOptions(o);
  switch (o.unit) {
    case RpeUnit::kFrames:
      // A delta of more frames than the trajectory has gives no pair; the
      // cast of a double beyond size_t would be undefined.
      return ByFrames(poses.size(),
                      o.delta >= static_cast<double>(poses.size()) ? poses.size() : static_cast<std::size_t>(o.delta),
                      o.pairs);
    case RpeUnit::kMeters:
      if (o.pairs == RpePairs::kConsecutive) return ByPathConsecutive(poses, o.delta);
      return ByPathAll(PathDistances(poses), o.delta, o.delta * o.tolerance);
    case RpeUnit::kDegrees:
    case RpeUnit::kRadians: {
      const double scale = o.unit == RpeUnit::kDegrees ? 1.0 / kDegPerRad : 1.0;
      if (o.pairs == RpePairs::kConsecutive) return ByAngleConsecutive(poses, o.delta * scale, inverse, angle);
      return ByAngleAll(poses, o.delta * scale, o.delta * o.tolerance * scale, inverse, angle);
    }
  }
  return {};
}

IndexPairs RpePairsByDistanceReference(const std::vector<double>& d, double delta_m, double tolerance_m) {
  IndexPairs pairs;
  for (std::size_t i = 0; i + 1 < d.size(); ++i) {
    std::size_t best = i + 1;
    for (std::size_t k = i + 1; k < d.size(); ++k) {
      if (std::abs((d[k] - d[i]) - delta_m) < std::abs((d[best] - d[i]) - delta_m)) best = k;
    }
    if (std::abs((d[best] - d[i]) - delta_m) > tolerance_m) continue;
    pairs.emplace_back(i, best);
  }
  return pairs;
}

void RelativePoseErrors(const Trajectory& gt, const Trajectory& est, const IndexPairs& pairs, PoseInverse inverse,
                        RotationAngleMethod angle, std::vector<double>& translation_m,
                        std::vector<double>& rotation_deg) {
  translation_m.reserve(translation_m.size() + pairs.size());
  rotation_deg.reserve(rotation_deg.size() + pairs.size());
  for (const auto& [i, j] : pairs) {
    const Rigid3d gt_motion = RelativePose(gt.poses[i], gt.poses[j], inverse);
    const Rigid3d est_motion = RelativePose(est.poses[i], est.poses[j], inverse);
    const Rigid3d error = RelativePose(gt_motion, est_motion, inverse);
    translation_m.push_back(error.translation.norm());
    rotation_deg.push_back(RotationAngle(error.rotation, angle) * kDegPerRad);
  }
}

RpeResult RelativePoseError(const Trajectory& gt, const Trajectory& est, const RpeOptions& options,
                            PoseInverse inverse, RotationAngleMethod angle, RpeSeries* series) {
  if (gt.size() != est.size()) {
    throw InputError("RPE: GT has " + std::to_string(gt.size()) + " poses, the estimate " +
                     std::to_string(est.size()) + "; expected associated trajectories of equal length");
  }
  RpeResult result;
  result.options = options;
  const Trajectory& on = options.pairs_from == RpePairsFrom::kGroundTruth ? gt : est;
  IndexPairs pairs = RpePairIndices(on, options, inverse, angle);
  std::vector<double> translation, rotation;
  RelativePoseErrors(gt, est, pairs, inverse, angle, translation, rotation);
  if (series != nullptr) {
    // The statistics consume their vectors (the median reorders them).
    series->pairs = std::move(pairs);
    series->translation_m = translation;
    series->rotation_deg = rotation;
  }
  result.translation_m = ComputeStatistics(std::move(translation));
  result.rotation_deg = ComputeStatistics(std::move(rotation));
  return result;
}

}  // namespace vo
