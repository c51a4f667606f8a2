#include "metrics/trajectory_edit.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <utility>

#include "metrics/statistics.h"
#include "metrics/trajectory_io.h"
#include "util/finite_number.h"

namespace vo {

Trajectory TransformPoses(Trajectory trajectory, const Rigid3d& left, const Rigid3d& right) {
  for (Rigid3d& pose : trajectory.poses) pose = left * pose * right;
  return trajectory;
}

std::optional<Rigid3d> ParseRigidTransform(std::string_view text, std::string* error) {
  std::vector<double> numbers;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n') ++i;
      continue;
    }
    if (c == ' ' || c == '\t' || c == ',' || c == '\n' || c == '\r' || c == '[' || c == ']') {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < text.size() && std::string_view(" \t,\n\r[]#").find(text[end]) == std::string_view::npos) ++end;
    const std::string_view token = text.substr(i, end - i);
    double value = 0;
    const char* first = token.data() + (token.front() == '+' ? 1 : 0);
    const auto [ptr, ec] = std::from_chars(first, token.data() + token.size(), value);
    if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
      if (error != nullptr) *error = "found '" + std::string(token) + "'; expected a finite number";
      return std::nullopt;
    }
    numbers.push_back(value);
    i = end;
  }
  if (numbers.size() != 12 && numbers.size() != 16) {
    if (error != nullptr) {
      *error = "found " + std::to_string(numbers.size()) +
               " numbers; expected 12 (a row-major 3x4 [R|t]) or 16 (a 4x4 with last row 0 0 0 1)";
    }
    return std::nullopt;
  }
  if (numbers.size() == 16) {
    const double last[4] = {0, 0, 0, 1};
    for (int k = 0; k < 4; ++k) {
      if (std::abs(numbers[12 + k] - last[k]) > 1e-9) {
        if (error != nullptr) *error = "the 4x4 matrix's last row is not 0 0 0 1";
        return std::nullopt;
      }
    }
  }
  Eigen::Matrix<double, 3, 4> m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = numbers[static_cast<std::size_t>(4 * r + c)];
  }
  const Rigid3d pose = Rigid3d::FromMatrix(m);
  for (int k = 0; k < 3; ++k) {
    // The finite-number rule for positions (util/finite_number.h).
    if (!IsFiniteWithin(pose.translation[k], kMaxAbsPositionM)) {
      if (error != nullptr) *error = std::string("translation ") + "xyz"[k] + ": " + PositionViolation(pose.translation[k]);
      return std::nullopt;
    }
  }
  if (!IsRotation(pose.rotation, kRotationTolerance)) {
    if (error != nullptr) *error = "the 3x3 block is not a rotation (orthonormal with determinant +1)";
    return std::nullopt;
  }
  return pose;
}

std::vector<std::size_t> IndicesInTimeRange(const std::vector<std::int64_t>& t_ns,
                                            const std::optional<std::int64_t>& t_start_ns,
                                            const std::optional<std::int64_t>& t_end_ns) {
  std::vector<std::size_t> keep;
  keep.reserve(t_ns.size());
  for (std::size_t i = 0; i < t_ns.size(); ++i) {
    if (t_start_ns && t_ns[i] < *t_start_ns) continue;
    if (t_end_ns && t_ns[i] > *t_end_ns) continue;
    keep.push_back(i);
  }
  return keep;
}

TrajectorySummary SummarizeTrajectory(const Trajectory& trajectory, double gap_factor) {
  TrajectorySummary s;
  s.poses = trajectory.size();
  const std::vector<double> d = PathDistances(trajectory);
  if (!d.empty()) s.path_length_m = d.back();
  if (trajectory.has_frame_ids()) {
    s.first_frame_id = trajectory.frame_ids.front();
    s.last_frame_id = trajectory.frame_ids.back();
    for (std::size_t i = 1; i < trajectory.frame_ids.size(); ++i) {
      const std::int64_t step = trajectory.frame_ids[i] - trajectory.frame_ids[i - 1];
      if (step > 1) s.skipped_frame_ids += static_cast<std::size_t>(step - 1);
    }
  }
  if (!trajectory.has_stamps()) return s;
  s.stamped = true;
  const std::vector<std::int64_t>& t = trajectory.t_ns;
  s.first_ns = t.front();
  s.last_ns = t.back();
  s.duration_s = static_cast<double>(s.last_ns - s.first_ns) * 1e-9;
  if (t.size() < 2) return s;
  std::vector<std::int64_t> steps(t.size() - 1);
  std::vector<double> steps_s(steps.size());
  for (std::size_t i = 1; i < t.size(); ++i) {
    steps[i - 1] = t[i] - t[i - 1];
    steps_s[i - 1] = static_cast<double>(steps[i - 1]) * 1e-9;
  }
  s.shortest_step_ns = *std::min_element(steps.begin(), steps.end());
  s.longest_step_ns = *std::max_element(steps.begin(), steps.end());
  const double median = ComputeStatistics(std::move(steps_s)).median;
  s.median_step_s = median;
  s.rate_hz = median > 0 ? 1 / median : 0;
  s.gap_threshold_s = gap_factor * median;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (static_cast<double>(steps[i]) * 1e-9 > s.gap_threshold_s) s.gaps.push_back({i, t[i], steps[i]});
  }
  return s;
}

}  // namespace vo
