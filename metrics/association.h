#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "metrics/trajectory.h"

namespace vo {

// Which reference pose goes with which estimated pose. Both index lists increase strictly and
// have one entry per matched pair.
struct Association {
  std::vector<std::size_t> reference_indices;
  std::vector<std::size_t> estimate_indices;
  std::size_t matched() const { return reference_indices.size(); }
  std::int64_t largest_gap_ns = 0;  // largest |t_ref - (t_est + offset)| among matched pairs
  std::size_t reference_size = 0, estimate_size = 0;
};

// One-to-one association of two strictly increasing stamp lists: (r, e) is kept when r is the
// reference stamp nearest to t_est[e] + offset_ns AND e is the estimate whose shifted stamp is
// nearest to t_ref[r] (mutual nearest neighbours; an exact tie goes to the lower index), and
// |t_ref[r] - (t_est[e] + offset_ns)| <= max_difference_ns. Linear time.
// Unlike the TUM tool's greedy matching this never depends on processing order, and unlike evo's
// per-estimate nearest match no reference pose is used twice.
// Throws InputError when a list is not strictly increasing (naming the index) or max_difference_ns < 0.
Association AssociateByTimestamp(const std::vector<std::int64_t>& reference_t_ns,
                                 const std::vector<std::int64_t>& estimate_t_ns, std::int64_t max_difference_ns,
                                 std::int64_t offset_ns = 0);

// Pairs with equal frame id, for the 13-column KITTI form. Both lists strictly increasing;
// throws InputError otherwise.
Association AssociateByFrameId(const std::vector<std::int64_t>& reference_ids,
                               const std::vector<std::int64_t>& estimate_ids);

// The trajectory's frame ids, or 0..N-1 when it has none (a 12-column KITTI file's row index is its
// frame id).
std::vector<std::int64_t> FrameIdsOrRowIndices(const Trajectory& trajectory);

}  // namespace vo
