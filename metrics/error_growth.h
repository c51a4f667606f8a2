#pragma once

// Failure localisation: where along a sequence the error grows fastest.
// docs/conditions.md, "Failure localisation", gives the definitions.
//
// The error growth at frame i is the translation error of a short segment
// centred on i per metre of its ground-truth path: a local t_err. The window
// [a, b] extends from i backwards until the GT path from a to i is at least
// half the window length and forwards until the path from i to b is (both
// clamped to the sequence); the segment error is the devkit's,
// X = (E_a^-1 E_b)^-1 (G_a^-1 G_b), and the growth |t(X)| / (d_b - d_a), in
// m/m. Where a segment's error grows fastest is where this is largest: the
// segment error of a long segment is, to first order, the sum of the local
// errors along it.

#include <cstddef>
#include <optional>
#include <vector>

#include "metrics/trajectory.h"

namespace vo {

// 10 m: a tenth of the protocol's shortest segment (100 m), so that the
// local rate resolves the segment error at ten times the resolution the
// protocol averages over; at 10 Hz and urban speeds (~10 m/s) it is about
// one second, the duration of a glare burst or a passing truck, and the
// spacing of the protocol's segment starts (every 10th frame).
inline constexpr double kErrorGrowthWindowM = 10.0;

struct ErrorGrowth {
  double window_m = kErrorGrowthWindowM;
  std::vector<std::size_t> first;  // the window of each row
  std::vector<std::size_t> last;
  // m/m; nullopt where the window's GT path is at most min_path_m (the
  // vehicle stands: there is no path to divide by).
  std::vector<std::optional<double>> rate;
  std::optional<double> median;  // of the defined rates
};

// gt and est are associated and prepared as the protocol scores them
// (PrepareForScoring: re-based, the estimate aligned). Linear in the number
// of poses (two monotone sweeps over the GT path distances).
ErrorGrowth ComputeErrorGrowth(const Trajectory& gt, const Trajectory& est, double window_m = kErrorGrowthWindowM,
                               double min_path_m = 0.01);

// A stretch of frames where the error grows fast: the window of a local
// maximum of the growth.
struct ErrorSpan {
  std::size_t first = 0;  // rows of the pair
  std::size_t last = 0;
  std::size_t peak = 0;   // the row whose window this is
  double rate = 0;        // m/m at the peak
  double path_m = 0;      // GT path of the window
};

// Below this a growth is rounding, not error (m/m): chaining double-precision
// poses leaves ~1e-15 per metre; 1e-9 is a micrometre per kilometre.
inline constexpr double kGrowthFloor = 1e-9;

// The worst spans, worst first: the window of the row with the largest
// growth, then of the largest among rows whose windows do not overlap any
// span taken, and so on, up to `max_spans`. Only rates above the sequence's
// median growth by more than kGrowthFloor count: an error-free estimate, or an
// error-free stretch, has no worst span, and neither has an error that
// grows everywhere alike (a pure scale bias on a straight drive).
std::vector<ErrorSpan> WorstSpans(const Trajectory& gt, const ErrorGrowth& growth, std::size_t max_spans);

}  // namespace vo
