#include "metrics/association.h"

#include <string>

#include "util/input_error.h"

namespace vo {
namespace {

// Stamps near the int64 limits plus an offset overflow int64; 128 bits hold every sum and difference.
__extension__ typedef __int128 Wide;

Wide Distance(Wide a, Wide b) { return a > b ? a - b : b - a; }

void CheckIncreasing(const std::vector<std::int64_t>& values, const char* what) {
  for (std::size_t i = 1; i < values.size(); ++i) {
    if (values[i] <= values[i - 1]) {
      throw InputError(std::string(what) + " at index " + std::to_string(i) + " is " + std::to_string(values[i]) +
                       " after " + std::to_string(values[i - 1]) + " at index " + std::to_string(i - 1) +
                       "; expected strictly increasing values");
    }
  }
}

// nearest[i] = index j of `targets` minimising |targets[j] - queries[i]|, lowest j on a tie. Both
// lists increase, so the answer never moves backwards: one pass.
template <typename QueryAt, typename TargetAt>
std::vector<std::size_t> NearestIndices(std::size_t queries, QueryAt query_at, std::size_t targets,
                                        TargetAt target_at) {
  std::vector<std::size_t> nearest(queries, 0);
  std::size_t j = 0;
  for (std::size_t i = 0; i < queries; ++i) {
    const Wide q = query_at(i);
    while (j + 1 < targets && Distance(target_at(j + 1), q) < Distance(target_at(j), q)) ++j;
    nearest[i] = j;
  }
  return nearest;
}

}  // namespace

Association AssociateByTimestamp(const std::vector<std::int64_t>& reference_t_ns,
                                 const std::vector<std::int64_t>& estimate_t_ns, std::int64_t max_difference_ns,
                                 std::int64_t offset_ns) {
  if (max_difference_ns < 0) {
    throw InputError("maximum stamp difference is " + std::to_string(max_difference_ns) +
                     " ns; expected a non-negative value");
  }
  CheckIncreasing(reference_t_ns, "reference timestamp");
  CheckIncreasing(estimate_t_ns, "estimate timestamp");

  Association association;
  association.reference_size = reference_t_ns.size();
  association.estimate_size = estimate_t_ns.size();
  if (reference_t_ns.empty() || estimate_t_ns.empty()) return association;

  auto ref_at = [&](std::size_t i) { return static_cast<Wide>(reference_t_ns[i]); };
  auto est_at = [&](std::size_t i) { return static_cast<Wide>(estimate_t_ns[i]) + offset_ns; };
  const std::vector<std::size_t> ref_of_est = NearestIndices(estimate_t_ns.size(), est_at, reference_t_ns.size(), ref_at);
  const std::vector<std::size_t> est_of_ref = NearestIndices(reference_t_ns.size(), ref_at, estimate_t_ns.size(), est_at);

  for (std::size_t e = 0; e < estimate_t_ns.size(); ++e) {
    const std::size_t r = ref_of_est[e];
    if (est_of_ref[r] != e) continue;
    const Wide gap = Distance(ref_at(r), est_at(e));
    if (gap > max_difference_ns) continue;
    association.reference_indices.push_back(r);
    association.estimate_indices.push_back(e);
    const auto gap_ns = static_cast<std::int64_t>(gap);  // <= max_difference_ns, so it fits
    if (gap_ns > association.largest_gap_ns) association.largest_gap_ns = gap_ns;
  }
  return association;
}

Association AssociateByFrameId(const std::vector<std::int64_t>& reference_ids,
                               const std::vector<std::int64_t>& estimate_ids) {
  CheckIncreasing(reference_ids, "reference frame id");
  CheckIncreasing(estimate_ids, "estimate frame id");
  Association association;
  association.reference_size = reference_ids.size();
  association.estimate_size = estimate_ids.size();
  std::size_t r = 0;
  std::size_t e = 0;
  while (r < reference_ids.size() && e < estimate_ids.size()) {
    if (reference_ids[r] < estimate_ids[e]) {
      ++r;
    } else if (estimate_ids[e] < reference_ids[r]) {
      ++e;
    } else {
      association.reference_indices.push_back(r++);
      association.estimate_indices.push_back(e++);
    }
  }
  return association;
}

std::vector<std::int64_t> FrameIdsOrRowIndices(const Trajectory& trajectory) {
  if (trajectory.has_frame_ids()) return trajectory.frame_ids;
  std::vector<std::int64_t> ids(trajectory.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::int64_t>(i);
  return ids;
}

}  // namespace vo
