#include "gta_capture_format/synth/camera_path.h"

#include <algorithm>
#include <cmath>
#include <Eigen/Geometry>

namespace vo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 1e-3;  // integration step, s
constexpr double kMaxSpeed = 15.0;

// A planar path of straight lines and circular arcs, by arc length.
struct Segment {
  bool arc = false;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d dir = Eigen::Vector2d::UnitX();  // line
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // arc
  double radius = 0, angle0 = 0, turn = 0;           // turn +1 left (ccw), -1 right
  double length = 0;
  double s0 = 0;  // arc length at the segment start
};

struct Planar {
  std::vector<Segment> segments;
  // Position and heading (radians from +x) at arc length s.
  void At(double s, Eigen::Vector2d* p, double* heading) const {
    std::size_t k = 0;
    while (k + 1 < segments.size() && s > segments[k].s0 + segments[k].length) ++k;
    const Segment& g = segments[k];
    const double u = s - g.s0;
    if (!g.arc) {
      *p = g.start + u * g.dir;
      *heading = std::atan2(g.dir.y(), g.dir.x());
    } else {
      const double a = g.angle0 + g.turn * u / g.radius;
      *p = g.centre + g.radius * Eigen::Vector2d(std::cos(a), std::sin(a));
      *heading = a + g.turn * kPi / 2;
    }
  }
  // Distance along the path from s to the start of the next arc (0 inside an arc), and that arc's radius.
  double DistanceToTurn(double s, double* radius) const {
    for (const Segment& g : segments) {
      if (!g.arc || g.s0 + g.length < s) continue;
      *radius = g.radius;
      return std::max(0.0, g.s0 - s);
    }
    *radius = 0;
    return 1e9;
  }
};

Eigen::Vector2d Right(const Eigen::Vector2d& h) { return {h.y(), -h.x()}; }

// City: start kLaneOffset right of a street's centre line, 15..30 m before
// the intersection at the origin; turn at the first intersection, then
// straight / left / right at random.
Planar PlanCity(std::uint64_t seed) {
  const int dir_index = static_cast<int>(Hash01(HashCombine(seed, 1)) * 4.0) % 4;
  const Eigen::Vector2d dirs[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  Eigen::Vector2d h = dirs[dir_index];
  Eigen::Vector2d node = Eigen::Vector2d::Zero();
  const double d0 = 15.0 + 15.0 * Hash01(HashCombine(seed, 2));
  Eigen::Vector2d cursor = node - d0 * h + kLaneOffset * Right(h);  // where the next line starts
  Planar path;
  double s = 0;
  for (int n = 0; n < 6; ++n) {
    const double r = Hash01(HashCombine(seed, 10 + static_cast<std::uint64_t>(n)));
    const int action = n == 0 ? (r < 0.5 ? 1 : -1) : (r < 0.5 ? 0 : (r < 0.75 ? 1 : -1));  // 1 left, -1 right
    if (action != 0) {
      const Eigen::Vector2d h2 = action > 0 ? Eigen::Vector2d(-h.y(), h.x()) : Right(h);
      const Eigen::Vector2d corner = node + kLaneOffset * Right(h) + kLaneOffset * Right(h2);
      const double radius = action > 0 ? 9.0 : 4.0;
      const Eigen::Vector2d arc_start = corner - radius * h;
      Segment line;
      line.start = cursor;
      line.dir = h;
      line.length = (arc_start - cursor).dot(h);
      line.s0 = s;
      s += line.length;
      path.segments.push_back(line);
      Segment arc;
      arc.arc = true;
      arc.radius = radius;
      arc.turn = action;
      const Eigen::Vector2d to_centre = action > 0 ? Eigen::Vector2d(-h.y(), h.x()) : Right(h);
      arc.centre = arc_start + radius * to_centre;
      const Eigen::Vector2d from_centre = arc_start - arc.centre;
      arc.angle0 = std::atan2(from_centre.y(), from_centre.x());
      arc.length = radius * kPi / 2;
      arc.s0 = s;
      s += arc.length;
      path.segments.push_back(arc);
      cursor = corner + radius * h2;
      h = h2;
    }
    node += kBlock * h;
  }
  Segment tail;
  tail.start = cursor;
  tail.dir = h;
  tail.length = 1e4;
  tail.s0 = s;
  path.segments.push_back(tail);
  return path;
}

// Body (x forward, y left, z up) -> OpenCV camera axes.
Eigen::Matrix3d BodyToCamera() {
  Eigen::Matrix3d b;
  b.col(0) = Eigen::Vector3d(0, -1, 0);  // x_cv = right = -y_body
  b.col(1) = Eigen::Vector3d(0, 0, -1);  // y_cv = down
  b.col(2) = Eigen::Vector3d(1, 0, 0);   // z_cv = forward
  return b;
}

Rigid3d CameraPose(const Eigen::Vector3d& ground, double heading, double pitch, double roll) {
  const Eigen::Matrix3d r_body = (Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                     .toRotationMatrix();
  return Rigid3d(r_body * BodyToCamera(), ground + kCameraHeight * r_body.col(2));
}

}  // namespace

void PathBounds(SceneKind kind, double duration_s, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  const double reach = kMaxSpeed * duration_s + 40.0;
  if (kind == SceneKind::kCity) {
    *lo = Eigen::Vector2d(-reach, -reach);
    *hi = Eigen::Vector2d(reach, reach);
  } else {
    *lo = Eigen::Vector2d(-10.0, -30.0);
    *hi = Eigen::Vector2d(reach, 30.0);
  }
}

CameraPath PlanCameraPath(const Scene& scene, std::uint64_t seed, int frames, double rate_hz) {
  CameraPath out;
  const double period = 1.0 / rate_hz;
  const double duration = period * std::max(0, frames - 1);
  const bool city = scene.kind() == SceneKind::kCity;
  const Planar planar = city ? PlanCity(seed) : Planar{};
  const double cruise = city ? 8.0 + 4.0 * Hash01(HashCombine(seed, 3)) : 6.0 + 1.5 * Hash01(HashCombine(seed, 3));
  const double swing = city ? 2.5 : 1.2, swing_period = 5.0 + 3.0 * Hash01(HashCombine(seed, 4));
  const double swing_phase = 2 * kPi * Hash01(HashCombine(seed, 5));
  double s = 0, v = cruise, x = 0;  // x: off-road track abscissa
  double pitch = 0, roll = 0, lift = 0;
  double v_prev = v, heading_prev = 0;
  bool first = true;
  int next_frame = 0;
  const long steps = static_cast<long>(std::llround(duration / kDt));
  for (long k = 0; k <= steps && next_frame < frames; ++k) {
    const double t = static_cast<double>(k) * kDt;
    double target = cruise + swing * std::sin(2 * kPi * t / swing_period + swing_phase);
    Eigen::Vector2d p;
    double heading = 0, ground_z = 0, terrain_pitch = 0, terrain_roll = 0;
    if (city) {
      double radius = 0;
      const double to_turn = planar.DistanceToTurn(s, &radius);
      const double v_turn = radius > 5 ? 5.5 : 4.5;
      target = std::min(target, std::sqrt(v_turn * v_turn + 2.0 * 2.0 * to_turn));
      planar.At(s, &p, &heading);
    } else {
      const double slope = scene.TrackSlope(x);
      p = Eigen::Vector2d(x, scene.TrackY(x));
      heading = std::atan(slope);
      // Terrain under the four wheels.
      const Eigen::Vector2d f(std::cos(heading), std::sin(heading)), l(-f.y(), f.x());
      auto height = [&](double a, double b) {
        const Eigen::Vector2d w = p + a * f + b * l;
        return scene.GroundHeight(w.x(), w.y());
      };
      const double fl = height(1.3, 0.8), fr = height(1.3, -0.8), rl = height(-1.3, 0.8), rr = height(-1.3, -0.8);
      ground_z = 0.25 * (fl + fr + rl + rr);
      terrain_pitch = std::atan(((fl + fr) - (rl + rr)) / (2.0 * 2.6));
      terrain_roll = std::atan(((rl + fl) - (rr + fr)) / (2.0 * 1.6));  // left side up: rolls right side down
    }
    v = std::clamp(v + std::clamp(target - v, -3.0 * kDt, 2.0 * kDt), 3.0, kMaxSpeed);
    const double accel = first ? 0.0 : (v - v_prev) / kDt;
    double yaw_rate = first ? 0.0 : std::remainder(heading - heading_prev, 2 * kPi) / kDt;
    // Suspension: first-order low pass (tau 0.12 s) towards the terrain / inertial attitude.
    const double want_pitch = terrain_pitch + 0.004 * accel;            // nose dips when braking
    const double want_roll = terrain_roll + 0.003 * v * yaw_rate;        // leans out of the turn
    const double alpha = first ? 1.0 : kDt / 0.12;
    pitch += alpha * (want_pitch - pitch);
    roll += alpha * (want_roll - roll);
    lift += alpha * (ground_z - lift);
    first = false;
    v_prev = v;
    heading_prev = heading;
    if (k == std::llround(static_cast<double>(next_frame) * period / kDt)) {
      out.T_world_cam.push_back(CameraPose(Eigen::Vector3d(p.x(), p.y(), lift), heading, pitch, roll));
      out.speed_mps.push_back(v);
      ++next_frame;
    }
    if (city) {
      s += v * kDt;
    } else {
      const double slope = scene.TrackSlope(x);
      x += v * kDt / std::sqrt(1.0 + slope * slope);
    }
  }
  return out;
}

}  // namespace vo::synth
