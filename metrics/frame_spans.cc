#include "metrics/frame_spans.h"

#include "metrics/trajectory_errors.h"
#include "util/input_error.h"

namespace vo {

std::vector<RowSpan> MaskSpans(const std::vector<bool>& mask, std::size_t min_rows) {
  std::vector<RowSpan> spans;
  std::size_t i = 0;
  while (i < mask.size()) {
    if (!mask[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < mask.size() && mask[j + 1]) ++j;
    if (j - i + 1 >= min_rows) spans.push_back({i, j});
    i = j + 1;
  }
  return spans;
}

double SpanAte(const Trajectory& gt, const Trajectory& est, const RowSpan& span) {
  if (gt.size() != est.size() || span.first > span.last || span.last >= gt.size()) {
    throw InputError("span ATE: rows " + std::to_string(span.first) + ".." + std::to_string(span.last) +
                     " of a pair of " + std::to_string(gt.size()) + " and " + std::to_string(est.size()) +
                     " poses; expected a span inside an associated pair");
  }
  std::vector<std::size_t> rows;
  rows.reserve(span.rows());
  for (std::size_t i = span.first; i <= span.last; ++i) rows.push_back(i);
  return AbsoluteTrajectoryError(RebasedOnFirstFrame(SelectPoses(gt, rows)),
                                 RebasedOnFirstFrame(SelectPoses(est, rows)));
}

std::vector<double> SegmentShares(const std::vector<SegmentError>& segments, const std::vector<bool>& mask) {
  std::vector<std::size_t> prefix(mask.size() + 1, 0);  // prefix[i]: rows < i in the mask
  for (std::size_t i = 0; i < mask.size(); ++i) prefix[i + 1] = prefix[i] + (mask[i] ? 1 : 0);
  std::vector<double> shares;
  shares.reserve(segments.size());
  for (const SegmentError& s : segments) {
    if (s.last >= mask.size() || s.first > s.last) {
      throw InputError("segment rows " + std::to_string(s.first) + ".." + std::to_string(s.last) + " outside the " +
                       std::to_string(mask.size()) + " rows of the pair; expected segments of this pair");
    }
    shares.push_back(static_cast<double>(prefix[s.last + 1] - prefix[s.first]) /
                     static_cast<double>(s.last - s.first + 1));
  }
  return shares;
}

}  // namespace vo
