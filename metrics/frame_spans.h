#pragma once

// Errors over the frames that carry a condition, for frame-level condition
// breakdowns (docs/conditions.md, "Frame-level breakdowns"). Knows nothing
// of tags: a condition is a mask over the rows of an associated pair.

#include <cstddef>
#include <vector>

#include "metrics/segment_errors.h"
#include "metrics/trajectory.h"

namespace vo {

// Rows first..last of an associated pair, inclusive.
struct RowSpan {
  std::size_t first = 0;
  std::size_t last = 0;
  std::size_t rows() const { return last - first + 1; }
  bool operator==(const RowSpan&) const = default;
};

// The maximal runs of consecutive rows where `mask` is true, in order, of at
// least `min_rows` rows (a single row has no motion to be wrong about).
std::vector<RowSpan> MaskSpans(const std::vector<bool>& mask, std::size_t min_rows = 2);

// The ATE of the error made within a span: the RMSE over its rows of
// |p(G_f^-1 G_i) - p(E_f^-1 E_i)|, f = span.first, with gt and est as the
// protocol scores them (re-based, the estimate aligned: PrepareForScoring).
// Re-basing on the span's first row keeps the drift of the frames before it
// out: a night span late in a day drive is charged only what went wrong at
// night. A span covering the whole pair is the sequence's ATE exactly.
double SpanAte(const Trajectory& gt, const Trajectory& est, const RowSpan& span);

// For every segment, the share of its rows first..last (inclusive) where
// `mask` is true; prefix sums, O(rows + segments). Throws InputError when a
// segment reaches beyond the mask.
std::vector<double> SegmentShares(const std::vector<SegmentError>& segments, const std::vector<bool>& mask);

}  // namespace vo
