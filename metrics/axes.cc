#include "metrics/axes.h"

#include <algorithm>
#include <cctype>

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

}  // namespace vo
