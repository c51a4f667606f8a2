#include "gta_capture_format/synth/render.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vo::synth {
namespace {

using V3 = Eigen::Vector3d;

constexpr double kFarM = 420.0;  // the far end of the rendered geometry

double Clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
double SmoothStep(double a, double b, double x) {
  const double t = Clamp01((x - a) / (b - a));
  return t * t * (3 - 2 * t);
}

// Coverage of the interval [a, b] by a pixel of width w centred at x (box filter).
double Band(double x, double a, double b, double w) {
  return std::max(0.0, Clamp01((x - a) / w + 0.5) - Clamp01((x - b) / w + 0.5));
}

// Coverage of lines of width lw repeating with period p, fading to the mean
// coverage lw / p as the pixel approaches half a period.
double Lines(double x, double p, double lw, double w) {
  const double mean = lw / p;
  if (w >= 0.5 * p) return mean;
  const double f = x - std::floor(x / p) * p;
  const double cov = Band(f, 0, lw, w) + Band(f, p, p + lw, w) + Band(f, -p, -p + lw, w);
  const double t = Clamp01((w - 0.25 * p) / (0.25 * p));
  return (1 - t) * std::min(1.0, cov) + t * mean;
}

double H(std::uint64_t id, std::uint64_t k) { return Hash01(HashCombine(id, k)); }

struct Shade {
  V3 albedo = V3::Constant(0.3);
  V3 emissive = V3::Zero();
  double specular = 0;  // mirror-like reflection of the sky (wet road, glass)
};

V3 Palette(double h) {
  static const V3 colours[] = {{0.45, 0.20, 0.14}, {0.62, 0.55, 0.45}, {0.50, 0.50, 0.50}, {0.70, 0.68, 0.62},
                               {0.40, 0.30, 0.22}, {0.55, 0.42, 0.30}, {0.30, 0.33, 0.36}, {0.66, 0.60, 0.52}};
  return colours[static_cast<int>(h * 8.0) % 8];
}

Shade Facade(const Hit& hit, double w, const Condition& c) {
  const std::uint64_t id = hit.id;
  const V3& p = hit.point;
  const double u = std::abs(hit.normal.x()) > 0.5 ? p.y() : p.x();
  const double v = p.z();
  const double floor_h = 3.0 + 0.7 * H(id, 0), spacing = 2.3 + 1.4 * H(id, 1);
  const double win_w = spacing * (0.42 + 0.25 * H(id, 2)), win_h = floor_h * (0.42 + 0.18 * H(id, 3));
  const double sill = 0.85;
  V3 wall = Palette(H(id, 5)) * (0.85 + 0.3 * H(id, 6));
  wall *= 1.0 + 0.25 * FilteredNoise(u, v * 1.7, 3.0, 3, w, id * 7 + 1);
  if (H(id, 4) < 0.5) {  // brick
    const double row = std::floor(v / 0.075);
    const double offset = std::fmod(row, 2.0) * 0.11;
    const double mortar = std::max(Lines(v, 0.075, 0.012, w), Lines(u + offset, 0.22, 0.014, w));
    wall = (1 - 0.8 * mortar) * wall + 0.8 * mortar * V3(0.55, 0.54, 0.5);
  } else {  // panels
    const double seam = std::max(Lines(u, 1.5, 0.035, w), Lines(v, floor_h, 0.06, w));
    wall *= 1.0 - 0.45 * seam;
  }
  const double fi = std::floor(v / floor_h), lv = v - fi * floor_h;
  const double ci = std::floor(u / spacing), lu = u - ci * spacing;
  double glass = 0, frame = 0;
  const std::uint64_t wh = HashCombine(id, static_cast<std::uint64_t>(static_cast<std::int64_t>(ci) * 1000 + static_cast<std::int64_t>(fi)));
  if (fi == 0) {
    const bool door = Hash01(wh) < 0.25;
    const double a = door ? 0.3 * spacing : 0.08 * spacing, b = door ? 0.7 * spacing : 0.92 * spacing;
    const double top = door ? 2.3 : 2.6, bottom = door ? 0.0 : 0.4;
    glass = Band(lu, a, b, w) * Band(lv, bottom, top, w);
    frame = std::max(0.0, Band(lu, a - 0.12, b + 0.12, w) * Band(lv, bottom - 0.12, top + 0.12, w) - glass);
  } else {
    const double a = 0.5 * (spacing - win_w), b = 0.5 * (spacing + win_w);
    glass = Band(lu, a, b, w) * Band(lv, sill, sill + win_h, w);
    frame = std::max(0.0, Band(lu, a - 0.1, b + 0.1, w) * Band(lv, sill - 0.15, sill + win_h + 0.08, w) - glass);
    // Mullion.
    glass *= 1.0 - 0.9 * Band(lu, 0.5 * spacing - 0.04, 0.5 * spacing + 0.04, w);
  }
  const double gh = Hash01(wh + 1);
  const V3 glass_col = gh > 0.75 ? V3(0.45, 0.40, 0.32) * (0.7 + 0.6 * Hash01(wh + 2))   // blinds
                                 : V3(0.05, 0.07, 0.09) * (0.6 + 1.2 * gh);
  const V3 frame_col = H(id, 7) < 0.5 ? V3(0.75, 0.74, 0.7) : V3(0.12, 0.12, 0.12);
  Shade s;
  s.albedo = (1 - glass - frame) * wall + frame * frame_col + glass * glass_col;
  s.albedo *= 0.6 + 0.4 * Clamp01(v / 1.2);  // dirt and occlusion at the base
  s.specular = 0.25 * glass;
  if (c.night && Hash01(wh + 3) < (fi == 0 ? 0.55 : 0.3)) {
    s.emissive = glass * V3(0.95, 0.75, 0.45) * (0.08 + 0.3 * Hash01(wh + 4));
  }
  return s;
}

V3 Asphalt(double x, double y, double w, std::uint64_t seed) {
  double g = 0.15 * (1.0 + 0.45 * FilteredNoise(x, y, 2.5, 4, w, seed + 31));
  // The aggregate's grain, a flat spectrum from 25 cm down to 3 cm (coarse
  // mottling alone has no corners): what a camera tracks on a real road, and
  // what a ground-plane fit needs. Each band fades with distance like every
  // texture here.
  const double grain = FilteredNoise(x, y, 0.25, 1, w, seed + 33) + FilteredNoise(x, y, 0.12, 1, w, seed + 34) +
                       FilteredNoise(x, y, 0.06, 1, w, seed + 35) + 0.7 * FilteredNoise(x, y, 0.03, 1, w, seed + 36);
  g *= 1.0 + 0.5 * grain;
  const double patch = ValueNoise2(x / 9.0, y / 9.0, seed + 32);
  g *= 1.0 - 0.25 * SmoothStep(0.68, 0.72, patch);
  return V3(g, g, g * 1.04);
}

Shade CityGround(const Hit& hit, double w, const Condition& c, std::uint64_t seed) {
  const double x = hit.point.x(), y = hit.point.y();
  const double dx = x - std::round(x / kBlock) * kBlock, dy = y - std::round(y / kBlock) * kBlock;
  const double ax = std::abs(dx), ay = std::abs(dy);
  const bool road_x = ax < kRoadHalfWidth, road_y = ay < kRoadHalfWidth;  // road_x: runs along y at x = i B
  Shade s;
  const V3 paint(0.75, 0.75, 0.72), yellow(0.75, 0.6, 0.2);
  if (road_x || road_y) {
    V3 col = Asphalt(x, y, w, seed);
    double white = 0, centre = 0;
    if (!(road_x && road_y)) {
      const double lateral = road_x ? dx : dy, along = road_x ? y : x, to_node = road_x ? ay : ax;
      const double lat_abs = std::abs(lateral);
      if (to_node > 11.0) {
        const double f = along - std::floor(along / 9.0) * 9.0;
        centre = Band(lateral, -0.08, 0.08, w) * (Band(f, 0, 3.0, w) + Band(f, 9.0, 12.0, w));
        white = Band(lat_abs, 5.2, 5.35, w);
      } else if (to_node > 10.0) {
        white = Band(to_node, 10.1, 10.5, w) * Band(lat_abs, 0, 5.3, w);  // stop line
      } else if (to_node > 6.5) {
        white = Band(to_node, 6.8, 9.6, w) * Lines(lateral + 0.25, 1.0, 0.5, w) * Band(lat_abs, 0, 5.3, w);  // zebra
      }
    }
    if (c.snow_ground) {
      const double lateral = road_x ? dx : dy;
      double track = 0;
      if (!(road_x && road_y)) track = Band(std::abs(std::abs(lateral) - kLaneOffset), 0.55, 0.95, w);
      const double snow = 0.8 * (1.0 + 0.08 * FilteredNoise(x, y, 1.5, 4, w, seed + 40));
      const V3 slush = V3(0.30, 0.30, 0.32) * (1.0 + 0.3 * FilteredNoise(x, y, 0.8, 4, w, seed + 41));
      s.albedo = (1 - track) * V3(snow, snow, snow * 1.03) + track * slush;
      return s;
    }
    s.albedo = (1 - white - centre) * col + white * paint + centre * yellow;
    if (c.wet_road) {
      s.albedo *= 0.45;
      const double puddle = SmoothStep(0.55, 0.65, ValueNoise2(x / 3.0, y / 3.0, seed + 50));
      s.specular = 0.03 + 0.2 * puddle;
    }
    return s;
  }
  if (ax < kSidewalkEdge || ay < kSidewalkEdge) {
    const double tile = std::floor(x / 0.6) * 31 + std::floor(y / 0.6);
    double g = 0.42 * (0.85 + 0.3 * Hash01(HashCombine(seed + 60, static_cast<std::uint64_t>(static_cast<std::int64_t>(tile)))));
    if (w > 0.3) g = 0.42;
    g *= 1.0 + 0.2 * FilteredNoise(x, y, 1.2, 3, w, seed + 61);
    const double grout = std::max(Lines(x, 0.6, 0.03, w), Lines(y, 0.6, 0.03, w));
    const double kerb = (ax < kSidewalkEdge && !road_y ? Band(ax, 6.0, 6.3, w) : 0.0) +
                        (ay < kSidewalkEdge && !road_x ? Band(ay, 6.0, 6.3, w) : 0.0);
    g = (1 - 0.5 * grout) * g;
    g = (1 - std::min(1.0, kerb)) * g + std::min(1.0, kerb) * 0.6;
    if (c.snow_ground) g = 0.85 * (1.0 + 0.05 * FilteredNoise(x, y, 1.0, 3, w, seed + 62));
    s.albedo = V3(g, g * 0.98, g * 0.95);
    if (c.wet_road) s.albedo *= 0.6;
    return s;
  }
  // Courtyards between buildings: gravel and grass.
  const double mix = SmoothStep(0.4, 0.6, ValueNoise2(x / 6.0, y / 6.0, seed + 70));
  const V3 gravel = V3(0.25, 0.23, 0.20), grass = V3(0.10, 0.18, 0.06);
  s.albedo = ((1 - mix) * gravel + mix * grass) * (1.0 + 0.4 * FilteredNoise(x, y, 1.0, 3, w, seed + 71));
  if (c.snow_ground) s.albedo = V3(0.85, 0.85, 0.88);
  return s;
}

Shade OffRoadGround(const Scene& scene, const Hit& hit, double w, const Condition& c, std::uint64_t seed) {
  const double x = hit.point.x(), y = hit.point.y();
  const double slope = scene.TrackSlope(x);
  const double dl = (y - scene.TrackY(x)) / std::sqrt(1.0 + slope * slope);
  const double on_track = SmoothStep(2.8, 2.0, std::abs(dl));
  V3 dirt = V3(0.36, 0.28, 0.19) * (1.0 + 0.35 * FilteredNoise(x, y, 1.6, 4, w, seed + 80));
  dirt *= 1.0 - 0.3 * Band(std::abs(dl), 0.55, 1.05, w + 0.1);  // ruts
  const double stones = SmoothStep(0.78, 0.85, ValueNoise2(x / 0.25, y / 0.25, seed + 81));
  if (w < 0.12) dirt = (1 - 0.6 * stones) * dirt + 0.6 * stones * V3(0.55, 0.52, 0.48);
  const double dry = SmoothStep(0.3, 0.7, ValueNoise2(x / 9.0, y / 9.0, seed + 82));
  V3 grass = (1 - dry) * V3(0.11, 0.19, 0.06) + dry * V3(0.30, 0.27, 0.13);
  grass *= 1.0 + 0.5 * FilteredNoise(x, y, 0.9, 4, w, seed + 83);
  Shade s;
  s.albedo = on_track * dirt + (1 - on_track) * grass;
  if (c.snow_ground) s.albedo = V3(0.82, 0.82, 0.85);
  return s;
}

Shade ObjectShade(const Hit& hit, double w, const Condition& c) {
  const std::uint64_t id = hit.id;
  const V3& p = hit.point;
  Shade s;
  switch (hit.material) {
    case Material::kCarBody:
    case Material::kCarCabin: {
      static const V3 paints[] = {{0.5, 0.05, 0.04}, {0.75, 0.75, 0.75}, {0.04, 0.04, 0.05}, {0.45, 0.46, 0.48},
                                  {0.06, 0.12, 0.4},  {0.7, 0.55, 0.08}, {0.2, 0.25, 0.2}};
      const V3 paint = paints[static_cast<int>(H(id, 1) * 7.0) % 7];
      const double along = std::abs(hit.normal.x()) > 0.5 ? p.y() : p.x();
      if (hit.material == Material::kCarBody) {
        const double seam = Lines(along, 1.3, 0.03, w);
        const double lights = Band(p.z(), 0.7, 0.85, w) * (std::abs(hit.normal.z()) < 0.5 ? 1.0 : 0.0);
        s.albedo = (1 - 0.6 * seam) * paint * (1 - 0.3 * lights) + 0.3 * lights * V3(0.8, 0.3, 0.2);
        s.albedo *= 0.5 + 0.5 * Clamp01((p.z() - 0.3) / 0.25);  // wheel-arch shadow at the sill
        s.specular = 0.08;
      } else {
        const bool roof = hit.normal.z() > 0.5;
        const double pillar = Lines(along, 1.1, 0.12, w);
        s.albedo = roof ? paint : (1 - pillar) * V3(0.05, 0.06, 0.07) + pillar * paint;
        s.specular = roof ? 0.08 : 0.3;
      }
      if (c.snow_ground && hit.normal.z() > 0.5) s.albedo = V3(0.85, 0.85, 0.88);
      return s;
    }
    case Material::kPole:
      s.albedo = V3(0.30, 0.30, 0.32) * (1.0 + 0.2 * FilteredNoise(p.x() + p.y(), p.z(), 0.5, 3, w, 5));
      return s;
    case Material::kLampHead:
      s.albedo = V3(0.2, 0.2, 0.22);
      if (c.night && hit.normal.z() < -0.5) s.emissive = V3(9.0, 7.0, 4.0);
      return s;
    case Material::kSign: {
      static const V3 signs[] = {{0.05, 0.15, 0.6}, {0.7, 0.08, 0.06}, {0.8, 0.8, 0.8}, {0.8, 0.65, 0.1}};
      const V3 base = signs[static_cast<int>(H(id, 1) * 4.0) % 4];
      const double u = std::abs(hit.normal.x()) > 0.5 ? p.y() : p.x();
      const double inner = Band(p.z(), 2.12, 2.58, w) * (1.0 - Lines(u * 3.0 + p.z() * 2.0, 0.5, 0.12, w * 3.0));
      s.albedo = (1 - inner) * V3(0.85, 0.85, 0.85) + inner * base;
      return s;
    }
    case Material::kRock: {
      const double u = std::abs(hit.normal.x()) > 0.5 ? p.y() : p.x();
      const double v = std::abs(hit.normal.z()) > 0.5 ? p.y() : p.z();
      s.albedo = V3(0.32, 0.30, 0.28) * (1.0 + 0.45 * FilteredNoise(u, v, 0.8, 5, w, id + 90));
      return s;
    }
    case Material::kTrunk:
      s.albedo = V3(0.22, 0.15, 0.10) * (1.0 + 0.35 * FilteredNoise(std::atan2(hit.normal.y(), hit.normal.x()) * 0.3, p.z(), 0.25, 3, w, id + 91));
      return s;
    case Material::kCanopy:
      s.albedo = V3(0.08, 0.16, 0.05) * (1.0 + 0.7 * FilteredNoise(p.x() + 0.7 * p.y(), p.z() + 0.5 * p.x(), 0.6, 5, w, id + 92));
      return s;
    default:
      return s;
  }
}

class Shader {
 public:
  Shader(const Scene& scene, const Condition& c, const V3& sun, const Rigid3d& T, double fy)
      : scene_(scene), c_(c), sun_(sun), fy_(fy) {
    forward_ = T.rotation.col(2);
    up_ = -T.rotation.col(1);
    headlight_ = T.translation + 0.8 * forward_ - 0.9 * up_;
  }

  V3 Sky(const V3& d) const {
    const double e = d.z();
    V3 col = c_.sky_horizon + (c_.sky_zenith - c_.sky_horizon) * SmoothStep(0.0, 0.5, e);
    if (e < 0) col = c_.sky_horizon * 0.8;
    if (e > 0.02 && c_.clouds > 0) {
      const double qx = d.x() / e * 1000.0, qy = d.y() / e * 1000.0;
      const double footprint = 1000.0 / (e * e * fy_);
      const double n = 0.5 + FilteredNoise(qx, qy, 2500.0, 3, footprint, scene_.seed() + 7);
      const double cover = Clamp01((n - 0.75 + 0.6 * c_.clouds) * 3.0) * SmoothStep(0.02, 0.15, e);
      const V3 cloud = c_.night ? V3(0.01, 0.01, 0.015) : (c_.clouds >= 1.0 ? c_.sky_horizon * (0.8 + 0.4 * n) : V3(0.9, 0.9, 0.9));
      col = (1 - cover) * col + cover * cloud;
    }
    if (c_.sun_disc > 0) {
      const double ca = d.dot(sun_);
      if (ca > std::cos(0.9 * M_PI / 180.0)) col += c_.sun_disc * c_.sun_color;
      const double cp = std::max(0.0, ca);
      col += c_.sun_color * (1.5 * std::pow(cp, 300.0) + 0.25 * std::pow(cp, 12.0));
    }
    if (c_.fog_distance_m > 0) col = 0.25 * col + 0.75 * c_.fog_color;
    return col;
  }

  V3 Surface(const Hit& hit, const V3& d, std::vector<V3>& lamps) const {
    const double w = hit.t / (fy_ * std::sqrt(std::max(0.04, std::abs(hit.normal.dot(d)))));
    Shade s;
    if (hit.material == Material::kGround) {
      s = scene_.kind() == SceneKind::kCity ? CityGround(hit, w, c_, scene_.seed()) : OffRoadGround(scene_, hit, w, c_, scene_.seed());
    } else if (hit.material == Material::kFacade) {
      s = Facade(hit, w, c_);
    } else {
      s = ObjectShade(hit, w, c_);
    }
    const V3& n = hit.normal;
    V3 e = c_.sky_light * (0.55 + 0.45 * n.z()) + c_.sun_color * std::max(0.0, n.dot(sun_));
    if (c_.night) {
      const V3 l = hit.point - headlight_;
      const double dist2 = l.squaredNorm();
      const V3 ld = l / std::sqrt(dist2);
      const double ca = ld.dot(forward_);
      const double cone = SmoothStep(std::cos(32 * M_PI / 180), std::cos(12 * M_PI / 180), ca) +
                          0.12 * SmoothStep(std::cos(60 * M_PI / 180), std::cos(32 * M_PI / 180), ca);
      e += V3(1.0, 0.95, 0.85) * (12.0 * cone * std::max(0.0, -n.dot(ld)) / (dist2 + 1.0));
      lamps.clear();
      scene_.LampsNear(hit.point, 24.0, &lamps);
      for (const V3& lamp : lamps) {
        const V3 to = lamp - hit.point;
        const double d2 = to.squaredNorm();
        e += V3(1.0, 0.72, 0.38) * (8.0 * std::max(0.0, n.dot(to) / std::sqrt(d2)) / (d2 + 4.0));
      }
    }
    V3 col = s.albedo.cwiseProduct(e) + s.emissive;
    if (s.specular > 0 && !c_.night) {
      const V3 r = d - 2.0 * d.dot(n) * n;
      col = (1 - s.specular) * col + s.specular * Sky(r);
    }
    if (c_.fog_distance_m > 0) {
      const double a = std::exp(-hit.t / c_.fog_distance_m);
      col = a * col + (1 - a) * c_.fog_color;
    }
    const double haze = SmoothStep(0.55 * kFarM, kFarM, hit.t);
    if (haze > 0) col = (1 - haze) * col + haze * Sky(V3(d.x(), d.y(), 0.0).normalized());
    return col;
  }

 private:
  const Scene& scene_;
  const Condition& c_;
  V3 sun_, forward_, up_, headlight_;
  double fy_;
};

}  // namespace

RenderedFrame RenderFrame(const Scene& scene, const Condition& condition, const Eigen::Vector3d& sun_dir,
                          const Rigid3d& T_world_cam, const GtaIntrinsics& K, int width, int height) {
  RenderedFrame out;
  out.linear_bgr.create(height, width, CV_32FC3);
  out.depth = cv::Mat::zeros(height, width, CV_32F);
  const Shader shader(scene, condition, sun_dir, T_world_cam, K.fy);
  const Eigen::Matrix3d& R = T_world_cam.rotation;
  const V3& o = T_world_cam.translation;
  // Geometry ends at kFarM; aerial haze blends it into the horizon colour before that.
  const double t_max = kFarM;
  std::vector<V3> lamps;
  for (int v = 0; v < height; ++v) {
    auto* row = out.linear_bgr.ptr<cv::Vec3f>(v);
    for (int u = 0; u < width; ++u) {
      const V3 d = (R * V3((u + 0.5 - K.cx) / K.fx, (v + 0.5 - K.cy) / K.fy, 1.0)).normalized();
      Hit hit;
      const bool surface = scene.Intersect(o, d, t_max, &hit);
      const V3 col = surface ? shader.Surface(hit, d, lamps) : shader.Sky(d);
      row[u] = cv::Vec3f(static_cast<float>(col.z()), static_cast<float>(col.y()), static_cast<float>(col.x()));
      if (surface) out.depth.at<float>(v, u) = static_cast<float>(hit.t);
    }
  }
  const V3 sun_cam = R.transpose() * sun_dir;
  if (sun_cam.z() > 1e-3 && condition.sun_disc > 0) {
    out.sun_px = cv::Point2d(K.fx * sun_cam.x() / sun_cam.z() + K.cx, K.fy * sun_cam.y() / sun_cam.z() + K.cy);
  }
  return out;
}

cv::Mat MotionBlur(const RenderedFrame& frame, const Rigid3d& T_world_cam, const Rigid3d& T_world_cam_open,
                   const GtaIntrinsics& K) {
  constexpr int kSamples = 8;
  const cv::Mat& img = frame.linear_bgr;
  const int w = img.cols, h = img.rows;
  cv::Mat out(h, w, CV_32FC3);
  const Eigen::Matrix3d R_then_now = T_world_cam_open.rotation.transpose() * T_world_cam.rotation;
  const V3 t_then_now = T_world_cam_open.rotation.transpose() * (T_world_cam.translation - T_world_cam_open.translation);
  auto sample = [&](double x, double y) {
    x = std::clamp(x - 0.5, 0.0, w - 1.0);
    y = std::clamp(y - 0.5, 0.0, h - 1.0);
    const int x0 = std::min(static_cast<int>(x), w - 2), y0 = std::min(static_cast<int>(y), h - 2);
    const float fx = static_cast<float>(x - x0), fy = static_cast<float>(y - y0);
    const cv::Vec3f* r0 = img.ptr<cv::Vec3f>(y0);
    const cv::Vec3f* r1 = img.ptr<cv::Vec3f>(y0 + 1);
    return (1 - fy) * ((1 - fx) * r0[x0] + fx * r0[x0 + 1]) + fy * ((1 - fx) * r1[x0] + fx * r1[x0 + 1]);
  };
  for (int v = 0; v < h; ++v) {
    cv::Vec3f* row = out.ptr<cv::Vec3f>(v);
    const float* depth = frame.depth.ptr<float>(v);
    for (int u = 0; u < w; ++u) {
      const V3 ray((u + 0.5 - K.cx) / K.fx, (v + 0.5 - K.cy) / K.fy, 1.0);
      // Where this pixel's scene point was when the shutter opened (sky: at infinity).
      const V3 p = depth[u] > 0 ? V3(R_then_now * (ray.normalized() * depth[u]) + t_then_now) : V3(R_then_now * ray);
      if (p.z() < 1e-3) {
        row[u] = img.ptr<cv::Vec3f>(v)[u];
        continue;
      }
      const double du = K.fx * p.x() / p.z() + K.cx - (u + 0.5), dv = K.fy * p.y() / p.z() + K.cy - (v + 0.5);
      cv::Vec3f sum(0, 0, 0);
      for (int k = 0; k < kSamples; ++k) {
        const double a = (k + 0.5) / kSamples;
        sum += sample(u + 0.5 + a * du, v + 0.5 + a * dv);
      }
      row[u] = sum * (1.0f / kSamples);
    }
  }
  return out;
}

}  // namespace vo::synth
