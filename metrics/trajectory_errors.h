#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "metrics/pose.h"
#include "metrics/statistics.h"
#include "metrics/trajectory.h"

namespace vo {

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

// APE per frame as evo computes it with the pose relations trans_part and
// angle_deg: translation |p(G_i) - p(E_i)| in m and rotation
// angle(inverse(R_E) R_G) in deg (evo: E = inverse(P_est) P_ref), on the
// estimate after alignment. `ate` is the translation RMSE.
struct ApeResult {
  Statistics translation_m;
  Statistics rotation_deg;
};
// The per-frame errors an ApeResult summarises (plots, the Python module's arrays).
struct ApeSeries {
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;
};
// When `series` is given it receives the per-frame errors (one copy).
ApeResult AbsolutePoseError(const Trajectory& gt, const Trajectory& est, PoseInverse inverse,
                            RotationAngleMethod angle, ApeSeries* series = nullptr);

}  // namespace vo
