#include "metrics/axes.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <vector>

#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo {
namespace {

// Rows: the rdf axes (right, down, forward) written in `axes` coordinates,
// i.e. v_rdf = RdfFrom(axes) v_axes.
Eigen::Matrix3d RdfFrom(Axes axes) {
  Eigen::Matrix3d c;
  switch (axes) {
    case Axes::kRdf:
      c.setIdentity();
      break;
    case Axes::kNed:  // right = east (y), down = z, forward = north (x)
      c << 0, 1, 0, 0, 0, 1, 1, 0, 0;
      break;
    case Axes::kFlu:  // right = -left (y), down = -up (z), forward = x
      c << 0, -1, 0, 0, 0, -1, 1, 0, 0;
      break;
    case Axes::kEnu:  // right = east (x), down = -up (z), forward = north (y)
      c << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      break;
  }
  return c;
}

}  // namespace

std::string ToString(Axes axes) {
  switch (axes) {
    case Axes::kRdf:
      return "rdf";
    case Axes::kNed:
      return "ned";
    case Axes::kFlu:
      return "flu";
    case Axes::kEnu:
      return "enu";
  }
  return "rdf";
}

std::optional<Axes> ParseAxes(std::string_view name) {
  std::string lower(name);
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  for (Axes axes : {Axes::kRdf, Axes::kNed, Axes::kFlu, Axes::kEnu}) {
    if (lower == ToString(axes)) return axes;
  }
  return std::nullopt;
}

std::string AxesNames() { return "rdf, ned, flu or enu"; }

Axes AxesOption(const std::string& name, const std::string& option) {
  const std::optional<Axes> axes = ParseAxes(name);
  if (!axes) throw OptionError(option, name, "unknown axes; " + ExpectedNames(name, {"rdf", "ned", "flu", "enu"}));
  return *axes;
}

Eigen::Matrix3d AxesChange(Axes from, Axes to) { return RdfFrom(to).transpose() * RdfFrom(from); }

Rigid3d ChangeAxes(const Rigid3d& pose, Axes from, Axes to) {
  if (from == to) return pose;
  const Eigen::Matrix3d c = AxesChange(from, to);
  return Rigid3d(c * pose.rotation * c.transpose(), c * pose.translation);
}

Trajectory ChangeAxes(const Trajectory& trajectory, Axes from, Axes to) {
  Trajectory out = trajectory;
  for (Rigid3d& pose : out.poses) pose = ChangeAxes(pose, from, to);
  return out;
}

std::optional<int> DominantMotionAxis(const Trajectory& trajectory) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t i = 1; i < trajectory.size(); ++i) {
    sum += RelativePose(trajectory.poses[i - 1], trajectory.poses[i]).translation.cwiseAbs();
  }
  const double total = sum.sum();
  if (!(total > 1e-9) || !std::isfinite(total)) return std::nullopt;
  int axis = 0;
  sum.maxCoeff(&axis);
  if (sum[axis] < 0.5 * total) return std::nullopt;
  return axis;
}

std::string AxesMismatchWarning(const Trajectory& gt, const Trajectory& estimate, Axes estimate_axes) {
  const std::optional<int> g = DominantMotionAxis(gt);
  const std::optional<int> e = DominantMotionAxis(estimate);
  if (!g || !e || *g == *e) return "";
  const char* names[] = {"x", "y", "z"};
  std::vector<std::string> fits;
  // The conventions under which the estimate's axis would be GT's.
  for (Axes candidate : {Axes::kRdf, Axes::kNed, Axes::kFlu, Axes::kEnu}) {
    if (candidate == estimate_axes) continue;
    // The file's own numbers, read in the candidate convention instead.
    const Trajectory changed = ChangeAxes(ChangeAxes(estimate, Axes::kRdf, estimate_axes), candidate, Axes::kRdf);
    if (DominantMotionAxis(changed) == g) fits.push_back(ToString(candidate));
  }
  std::string message = std::string("the estimate moves mostly along its ") + names[*e] +
                        " axis and the ground truth along its " + names[*g] + " axis, read as " +
                        ToString(estimate_axes) + ": the estimate's file is likely in other axes (its t_err, r_err "
                        "and RPE mean little)";
  if (!fits.empty()) {
    message += "; expected its axes as --est-axes (or \"axes\" in a predictions manifest): " +
               JoinAlternatives(fits) + " would make them agree";
  }
  return message;
}

}  // namespace vo
