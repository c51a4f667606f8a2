#include "gta_capture_format/synth/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vo::synth {
namespace {

constexpr double kMargin = 260.0;  // objects generated this far around the trajectory
constexpr double kTerrainSlope = 0.35;  // typical steepest slope of the off-road heightfield (ray-march step)
constexpr double kTerrainStep = 0.3;    // terrain sample spacing, m
constexpr double kTerrainReach = 90.0;  // sampled this far around the trajectory's region

double Smooth(double t) { return t * t * (3.0 - 2.0 * t); }

std::uint32_t RefOf(int kind, std::size_t index) {
  return (static_cast<std::uint32_t>(kind) << 30) | static_cast<std::uint32_t>(index);
}

bool IntersectBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& inv, double t_max, Hit* hit) {
  double t0 = 1e-6, t1 = t_max;
  int axis = -1;
  double sign = 0;
  for (int a = 0; a < 3; ++a) {
    double ta = (b.lo[a] - o[a]) * inv[a];
    double tb = (b.hi[a] - o[a]) * inv[a];
    double s = -1;  // normal sign of the entry face
    if (ta > tb) {
      std::swap(ta, tb);
      s = 1;
    }
    if (ta > t0) {
      t0 = ta;
      axis = a;
      sign = s;
    }
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (axis < 0) return false;  // origin inside the box
  hit->t = t0;
  hit->normal = Eigen::Vector3d::Zero();
  hit->normal[axis] = sign;
  hit->material = b.material;
  hit->id = b.id;
  return true;
}

bool IntersectCylinder(const Cylinder& c, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max,
                       Hit* hit) {
  const double ox = o.x() - c.centre.x(), oy = o.y() - c.centre.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a < 1e-14) return false;
  const double b = ox * d.x() + oy * d.y();
  const double cc = ox * ox + oy * oy - c.radius * c.radius;
  const double disc = b * b - a * cc;
  if (disc < 0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= 1e-6 || t > t_max) return false;
  const double z = o.z() + t * d.z();
  if (z < c.z0 || z > c.z1) return false;
  hit->t = t;
  hit->normal = Eigen::Vector3d((ox + t * d.x()) / c.radius, (oy + t * d.y()) / c.radius, 0.0);
  hit->material = c.material;
  hit->id = c.id;
  return true;
}

bool IntersectSphere(const Sphere& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit* hit) {
  const Eigen::Vector3d oc = o - s.centre;
  const double b = oc.dot(d);
  const double c = oc.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0) return false;
  const double t = -b - std::sqrt(disc);
  if (t <= 1e-6 || t > t_max) return false;
  hit->t = t;
  hit->normal = (oc + t * d) / s.radius;
  hit->material = s.material;
  hit->id = s.id;
  return true;
}

}  // namespace

std::uint64_t Hash64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b) { return Hash64(a ^ (Hash64(b) + 0x632be59bd9b4e019ULL)); }

double Hash01(std::uint64_t h) { return static_cast<double>(Hash64(h) >> 11) * (1.0 / 9007199254740992.0); }

double ValueNoise2(double x, double y, std::uint64_t salt) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = Smooth(x - fx), ty = Smooth(y - fy);
  // One SplitMix64 finalisation per lattice point.
  const std::uint64_t base = Hash64(salt);
  auto h = [base](std::int64_t a, std::int64_t b) {
    std::uint64_t m = base ^ (static_cast<std::uint64_t>(a) * 0x9e3779b97f4a7c15ULL) ^ (static_cast<std::uint64_t>(b) * 0xc2b2ae3d27d4eb4fULL);
    m = (m ^ (m >> 30)) * 0xbf58476d1ce4e5b9ULL;
    m = (m ^ (m >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<double>((m ^ (m >> 31)) >> 11) * (1.0 / 9007199254740992.0);
  };
  const double v00 = h(ix, iy), v10 = h(ix + 1, iy), v01 = h(ix, iy + 1), v11 = h(ix + 1, iy + 1);
  return (v00 + (v10 - v00) * tx) + ((v01 + (v11 - v01) * tx) - (v00 + (v10 - v00) * tx)) * ty;
}

double FilteredNoise(double x, double y, double wavelength, int octaves, double footprint, std::uint64_t salt) {
  double sum = 0, amplitude = 0.5;
  for (int o = 0; o < octaves; ++o) {
    // Full weight when the wavelength spans >= 4 pixels, none below 2.
    const double w = std::clamp(wavelength / (2.0 * footprint) - 1.0, 0.0, 1.0);
    if (w <= 0) break;
    sum += w * amplitude * (2.0 * ValueNoise2(x / wavelength, y / wavelength, salt + static_cast<std::uint64_t>(o)) - 1.0);
    wavelength *= 0.5;
    amplitude *= 0.6;
  }
  return sum;
}

Scene::Scene(SceneKind kind, std::uint64_t seed, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi)
    : kind_(kind), seed_(seed), lo_(lo - Eigen::Vector2d::Constant(kMargin)), hi_(hi + Eigen::Vector2d::Constant(kMargin)) {
  for (int i = 0; i < 3; ++i) track_phase_[i] = 6.283185307179586 * Hash01(HashCombine(seed, 100 + static_cast<std::uint64_t>(i)));
  for (int i = 0; i < 4; ++i) hill_phase_[i] = 6.283185307179586 * Hash01(HashCombine(seed, 200 + static_cast<std::uint64_t>(i)));
  if (kind_ == SceneKind::kCity) {
    cell_ = kBlock / 8.0;
    BuildCity();
  } else {
    cell_ = 10.0;
    BuildOffRoad();
    SampleTerrain();
  }
  Bin();
}

void Scene::BuildCity() {
  const auto i0 = static_cast<std::int64_t>(std::floor(lo_.x() / kBlock)) - 1;
  const auto i1 = static_cast<std::int64_t>(std::floor(hi_.x() / kBlock)) + 1;
  const auto j0 = static_cast<std::int64_t>(std::floor(lo_.y() / kBlock)) - 1;
  const auto j1 = static_cast<std::int64_t>(std::floor(hi_.y() / kBlock)) + 1;
  std::uint32_t next_id = 1;
  for (std::int64_t i = i0; i <= i1; ++i) {
    for (std::int64_t j = j0; j <= j1; ++j) {
      const std::uint64_t bh = HashCombine(seed_, static_cast<std::uint64_t>(i) * 7919ULL + static_cast<std::uint64_t>(j) * 104729ULL);
      const double x0 = static_cast<double>(i) * kBlock + kSidewalkEdge, x1 = static_cast<double>(i + 1) * kBlock - kSidewalkEdge;
      const double y0 = static_cast<double>(j) * kBlock + kSidewalkEdge, y1 = static_cast<double>(j + 1) * kBlock - kSidewalkEdge;
      // Lots: split each side into 3..5 pieces of random width.
      auto split = [&](double a, double b, std::uint64_t salt) {
        std::vector<double> cuts{a};
        const int n = 3 + static_cast<int>(Hash01(HashCombine(bh, salt)) * 3.0);
        std::vector<double> w(static_cast<std::size_t>(n));
        double total = 0;
        for (int k = 0; k < n; ++k) total += (w[static_cast<std::size_t>(k)] = 0.6 + Hash01(HashCombine(bh, salt + 10 + static_cast<std::uint64_t>(k))));
        double acc = a;
        for (int k = 0; k < n; ++k) cuts.push_back(acc += (b - a) * w[static_cast<std::size_t>(k)] / total);
        cuts.back() = b;
        return cuts;
      };
      const std::vector<double> xs = split(x0, x1, 1), ys = split(y0, y1, 2);
      for (std::size_t a = 0; a + 1 < xs.size(); ++a) {
        for (std::size_t b = 0; b + 1 < ys.size(); ++b) {
          const std::uint64_t lh = HashCombine(bh, 1000 + a * 31 + b);
          const bool edge = a == 0 || b == 0 || a + 2 == xs.size() || b + 2 == ys.size();
          if (edge && Hash01(lh) < 0.08) continue;  // a gap (courtyard, parking)
          const double setback = edge ? 1.5 * Hash01(lh + 1) : 0.0;
          const double height = 6.0 + 26.0 * std::pow(Hash01(lh + 2), 1.3);
          Box box;
          box.lo = {xs[a] + (a == 0 ? setback : 0.0), ys[b] + (b == 0 ? setback : 0.0), 0.0};
          box.hi = {xs[a + 1] - (a + 2 == xs.size() ? setback : 0.0), ys[b + 1] - (b + 2 == ys.size() ? setback : 0.0), height};
          box.material = Material::kFacade;
          box.id = next_id++;
          boxes_.push_back(box);
        }
      }
      // Street furniture on the four sides of the block. side 0: west (road x = i B),
      // 1: east (road x = (i+1) B), 2: south (road y = j B), 3: north (road y = (j+1) B).
      for (int side = 0; side < 4; ++side) {
        const std::uint64_t sh = HashCombine(bh, 5000 + static_cast<std::uint64_t>(side));
        const bool along_y = side < 2;  // the road runs along y
        const double road = side == 0 ? static_cast<double>(i) * kBlock
                            : side == 1 ? static_cast<double>(i + 1) * kBlock
                            : side == 2 ? static_cast<double>(j) * kBlock
                                        : static_cast<double>(j + 1) * kBlock;
        const double toward = (side == 0 || side == 2) ? 1.0 : -1.0;  // from the road into the block
        const double s0 = along_y ? static_cast<double>(j) * kBlock : static_cast<double>(i) * kBlock;
        auto place = [&](double across, double along) -> Eigen::Vector2d {
          return along_y ? Eigen::Vector2d(road + toward * across, s0 + along) : Eigen::Vector2d(s0 + along, road + toward * across);
        };
        // Street lights every 24 m, sign poles between some of them.
        const double phase = 4.0 * Hash01(sh);
        for (double along = 14.0 + phase; along < kBlock - 12.0; along += 24.0) {
          const Eigen::Vector2d c = place(7.6, along);
          cylinders_.push_back({c, 0.13, 0.0, kLampHeight + 0.2, Material::kPole, next_id++});
          const Eigen::Vector2d arm = place(6.0, along);
          Box head;
          head.lo = {std::min(c.x(), arm.x()) - 0.25, std::min(c.y(), arm.y()) - 0.25, kLampHeight - 0.15};
          head.hi = {std::max(c.x(), arm.x()) + 0.25, std::max(c.y(), arm.y()) + 0.25, kLampHeight + 0.15};
          head.material = Material::kLampHead;
          head.id = next_id++;
          boxes_.push_back(head);
          lamps_.emplace_back(arm.x(), arm.y(), kLampHeight - 0.3);
          if (Hash01(HashCombine(sh, static_cast<std::uint64_t>(along * 10))) < 0.6) {
            const Eigen::Vector2d sc = place(7.4, along + 11.0);
            cylinders_.push_back({sc, 0.06, 0.0, 2.6, Material::kPole, next_id++});
            Box sign;  // a plate on the sign pole, facing along the road
            const double half = 0.35;
            sign.lo = {sc.x() - (along_y ? half : 0.03), sc.y() - (along_y ? 0.03 : half), 2.0};
            sign.hi = {sc.x() + (along_y ? half : 0.03), sc.y() + (along_y ? 0.03 : half), 2.7};
            sign.material = Material::kSign;
            sign.id = next_id++;
            boxes_.push_back(sign);
          }
        }
        // Parked cars in 6.5 m slots at the kerb, none near the intersections.
        for (double along = 16.0; along + 4.5 < kBlock - 16.0; along += 6.5) {
          const std::uint64_t ch = HashCombine(sh, 9000 + static_cast<std::uint64_t>(along));
          if (Hash01(ch) > 0.45) continue;
          const double len = 3.8 + 0.8 * Hash01(ch + 1), wid = 1.75 + 0.15 * Hash01(ch + 2);
          const Eigen::Vector2d c = place(kRoadHalfWidth - 0.25 - wid / 2.0, along + len / 2.0);
          const double hx = along_y ? wid / 2 : len / 2, hy = along_y ? len / 2 : wid / 2;
          const std::uint32_t id = next_id++;
          Box body;
          body.lo = {c.x() - hx, c.y() - hy, 0.3};
          body.hi = {c.x() + hx, c.y() + hy, 1.0};
          body.material = Material::kCarBody;
          body.id = id;
          boxes_.push_back(body);
          Box cabin = body;
          const double cx = along_y ? hx - 0.1 : hx * 0.55, cy = along_y ? hy * 0.55 : hy - 0.1;
          cabin.lo = {c.x() - cx, c.y() - cy, 1.0};
          cabin.hi = {c.x() + cx, c.y() + cy, 1.5};
          cabin.material = Material::kCarCabin;
          boxes_.push_back(cabin);
        }
      }
    }
  }
}

void Scene::BuildOffRoad() {
  const auto i0 = static_cast<std::int64_t>(std::floor(lo_.x() / cell_));
  const auto i1 = static_cast<std::int64_t>(std::floor(hi_.x() / cell_));
  const auto j0 = static_cast<std::int64_t>(std::floor(lo_.y() / cell_));
  const auto j1 = static_cast<std::int64_t>(std::floor(hi_.y() / cell_));
  std::uint32_t next_id = 1;
  for (std::int64_t i = i0; i <= i1; ++i) {
    for (std::int64_t j = j0; j <= j1; ++j) {
      const std::uint64_t h = HashCombine(seed_ + 77, static_cast<std::uint64_t>(i) * 7919ULL + static_cast<std::uint64_t>(j) * 104729ULL);
      for (int k = 0; k < 2; ++k) {
        const std::uint64_t kh = HashCombine(h, static_cast<std::uint64_t>(k));
        const double x = (static_cast<double>(i) + 0.1 + 0.8 * Hash01(kh + 1)) * cell_;
        const double y = (static_cast<double>(j) + 0.1 + 0.8 * Hash01(kh + 2)) * cell_;
        if (std::abs(y - TrackY(x)) < 6.5) continue;
        const double r = Hash01(kh + 3);
        const double g = GroundHeight(x, y);
        if (r < 0.30) {  // a tree
          const double trunk_h = 2.5 + 3.0 * Hash01(kh + 4);
          cylinders_.push_back({{x, y}, 0.15 + 0.2 * Hash01(kh + 5), g - 0.5, g + trunk_h + 0.5, Material::kTrunk, next_id});
          spheres_.push_back({{x, y, g + trunk_h + 1.2}, 1.4 + 1.6 * Hash01(kh + 6), Material::kCanopy, next_id++});
        } else if (r < 0.62) {  // a rock
          const double s = 0.4 + 1.2 * Hash01(kh + 7);
          Box rock;
          rock.lo = {x - s * (0.6 + 0.4 * Hash01(kh + 8)), y - s * (0.6 + 0.4 * Hash01(kh + 9)), g - 0.4};
          rock.hi = {x + s * (0.6 + 0.4 * Hash01(kh + 10)), y + s * (0.6 + 0.4 * Hash01(kh + 11)), g + s};
          rock.material = Material::kRock;
          rock.id = next_id++;
          boxes_.push_back(rock);
        }
      }
    }
  }
}

void Scene::Bin() {
  nx_ = std::max(1, static_cast<int>(std::ceil((hi_.x() - lo_.x()) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((hi_.y() - lo_.y()) / cell_)));
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<std::vector<std::uint32_t>> bins(cells), lamp_bins(cells);
  auto add = [&](std::vector<std::vector<std::uint32_t>>& target, double xa, double ya, double xb, double yb, std::uint32_t ref) {
    const int ia = std::max(0, static_cast<int>(std::floor((xa - lo_.x()) / cell_)));
    const int ib = std::min(nx_ - 1, static_cast<int>(std::floor((xb - lo_.x()) / cell_)));
    const int ja = std::max(0, static_cast<int>(std::floor((ya - lo_.y()) / cell_)));
    const int jb = std::min(ny_ - 1, static_cast<int>(std::floor((yb - lo_.y()) / cell_)));
    for (int a = ia; a <= ib; ++a)
      for (int b = ja; b <= jb; ++b) target[static_cast<std::size_t>(b) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(a)].push_back(ref);
  };
  z_top_ = 0;
  for (std::size_t k = 0; k < boxes_.size(); ++k) {
    const Box& b = boxes_[k];
    add(bins, b.lo.x(), b.lo.y(), b.hi.x(), b.hi.y(), RefOf(0, k));
    z_top_ = std::max(z_top_, b.hi.z());
  }
  for (std::size_t k = 0; k < cylinders_.size(); ++k) {
    const Cylinder& c = cylinders_[k];
    add(bins, c.centre.x() - c.radius, c.centre.y() - c.radius, c.centre.x() + c.radius, c.centre.y() + c.radius, RefOf(1, k));
    z_top_ = std::max(z_top_, c.z1);
  }
  for (std::size_t k = 0; k < spheres_.size(); ++k) {
    const Sphere& s = spheres_[k];
    add(bins, s.centre.x() - s.radius, s.centre.y() - s.radius, s.centre.x() + s.radius, s.centre.y() + s.radius, RefOf(2, k));
    z_top_ = std::max(z_top_, s.centre.z() + s.radius);
  }
  for (std::size_t k = 0; k < lamps_.size(); ++k) add(lamp_bins, lamps_[k].x(), lamps_[k].y(), lamps_[k].x(), lamps_[k].y(), static_cast<std::uint32_t>(k));
  auto flatten = [cells](const std::vector<std::vector<std::uint32_t>>& in, std::vector<std::uint32_t>& start, std::vector<std::uint32_t>& refs) {
    start.assign(cells + 1, 0);
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] = start[c] + static_cast<std::uint32_t>(in[c].size());
    refs.clear();
    refs.reserve(start[cells]);
    for (const auto& v : in) refs.insert(refs.end(), v.begin(), v.end());
  };
  flatten(bins, cell_start_, cell_refs_);
  cell_top_.assign(cells, -1e9);
  for (std::size_t c = 0; c < cells; ++c) {
    for (std::uint32_t r = cell_start_[c]; r < cell_start_[c + 1]; ++r) {
      const std::uint32_t kind = cell_refs_[r] >> 30, index = cell_refs_[r] & 0x3fffffffu;
      const double top = kind == 0 ? boxes_[index].hi.z() : kind == 1 ? cylinders_[index].z1 : spheres_[index].centre.z() + spheres_[index].radius;
      cell_top_[c] = std::max(cell_top_[c], top);
    }
  }
  flatten(lamp_bins, lamp_start_, lamp_refs_);
}

double Scene::TrackY(double x) const {
  return 14.0 * std::sin(x / 47.0 + track_phase_[0]) + 6.0 * std::sin(x / 19.0 + track_phase_[1]);
}

double Scene::TrackSlope(double x) const {
  return 14.0 / 47.0 * std::cos(x / 47.0 + track_phase_[0]) + 6.0 / 19.0 * std::cos(x / 19.0 + track_phase_[1]);
}

double Scene::Hills(double x, double y) const {
  return 3.0 * std::sin(x / 41.0 + hill_phase_[0]) * std::cos(y / 33.0 + hill_phase_[1]) +
         1.6 * std::sin((x + y) / 23.0 + hill_phase_[2]) + 0.7 * std::sin((x - y) / 13.0 + hill_phase_[3]);
}

void Scene::SampleTerrain() {
  terrain_lo_ = lo_ + Eigen::Vector2d::Constant(kMargin - kTerrainReach);
  const Eigen::Vector2d extent = hi_ - lo_ - Eigen::Vector2d::Constant(2 * (kMargin - kTerrainReach));
  terrain_nx_ = static_cast<int>(std::ceil(extent.x() / kTerrainStep)) + 1;
  terrain_ny_ = static_cast<int>(std::ceil(extent.y() / kTerrainStep)) + 1;
  terrain_.resize(static_cast<std::size_t>(terrain_nx_) * static_cast<std::size_t>(terrain_ny_));
  for (int j = 0; j < terrain_ny_; ++j) {
    for (int i = 0; i < terrain_nx_; ++i) {
      terrain_[static_cast<std::size_t>(j) * static_cast<std::size_t>(terrain_nx_) + static_cast<std::size_t>(i)] =
          static_cast<float>(GroundHeight(terrain_lo_.x() + i * kTerrainStep, terrain_lo_.y() + j * kTerrainStep));
    }
  }
}

double Scene::RenderedGroundHeight(double x, double y) const {
  if (kind_ == SceneKind::kCity) return 0.0;
  const double gx = (x - terrain_lo_.x()) / kTerrainStep, gy = (y - terrain_lo_.y()) / kTerrainStep;
  if (!(gx >= 0 && gy >= 0 && gx < terrain_nx_ - 1 && gy < terrain_ny_ - 1)) return Hills(x, y);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const double fx = gx - i, fy = gy - j;
  const float* row = terrain_.data() + static_cast<std::size_t>(j) * static_cast<std::size_t>(terrain_nx_) + static_cast<std::size_t>(i);
  const float* up = row + terrain_nx_;
  return (1 - fy) * ((1 - fx) * row[0] + fx * row[1]) + fy * ((1 - fx) * up[0] + fx * up[1]);
}

double Scene::GroundHeight(double x, double y) const {
  if (kind_ == SceneKind::kCity) return 0.0;
  const double hills = Hills(x, y);
  const double bumps = 0.32 * (ValueNoise2(x / 3.2, y / 3.2, seed_ + 11) - 0.5) + 0.10 * (ValueNoise2(x / 1.1, y / 1.1, seed_ + 12) - 0.5);
  return hills + bumps;
}

Eigen::Vector3d Scene::GroundNormal(double x, double y) const {
  if (kind_ == SceneKind::kCity) return Eigen::Vector3d::UnitZ();
  const double e = kTerrainStep;
  const double dx = (RenderedGroundHeight(x + e, y) - RenderedGroundHeight(x - e, y)) / (2 * e);
  const double dy = (RenderedGroundHeight(x, y + e) - RenderedGroundHeight(x, y - e)) / (2 * e);
  return Eigen::Vector3d(-dx, -dy, 1.0).normalized();
}

bool Scene::IntersectGround(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double* t_out) const {
  if (kind_ == SceneKind::kCity) {
    if (d.z() >= -1e-12) return false;
    const double t = -o.z() / d.z();
    if (t <= 0 || t > t_max) return false;
    *t_out = t;
    return true;
  }
  // Ray march with steps bounded by the terrain's slope, then bisection.
  constexpr double kTerrainTop = 5.6;  // above every hill and bump
  const double dxy = std::sqrt(d.x() * d.x() + d.y() * d.y());
  const double approach = kTerrainSlope * dxy - d.z();  // fastest closing rate of ray and terrain
  double t = 0.0, prev = 0.0;
  double gap = o.z() - RenderedGroundHeight(o.x(), o.y());
  if (gap <= 0) return false;
  while (t < t_max) {
    const double z = o.z() + t * d.z();
    if (d.z() > 0 && z > kTerrainTop) return false;
    const double step = std::max(0.05 + 0.015 * t, approach > 1e-6 ? 0.9 * gap / approach : 5.0);
    prev = t;
    t = std::min(t + step, t_max);
    const Eigen::Vector3d p = o + t * d;
    gap = p.z() - RenderedGroundHeight(p.x(), p.y());
    if (gap <= 0) {
      double a = prev, b = t;
      for (int k = 0; k < 8; ++k) {
        const double m = 0.5 * (a + b);
        const Eigen::Vector3d q = o + m * d;
        (q.z() - RenderedGroundHeight(q.x(), q.y()) > 0 ? a : b) = m;
      }
      *t_out = b;
      return true;
    }
    if (t >= t_max) break;
  }
  return false;
}

bool Scene::Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, Hit* hit) const {
  double t_ground = 0;
  bool found = IntersectGround(o, d, t_max, &t_ground);
  double best = found ? t_ground : t_max;
  Hit h;
  if (found) {
    h.t = t_ground;
    h.material = Material::kGround;
    h.id = 0;
  }
  // 2D DDA over the object grid.
  const Eigen::Vector3d inv(1.0 / d.x(), 1.0 / d.y(), 1.0 / d.z());
  double t_enter = 0, t_exit = best;
  for (int a = 0; a < 2; ++a) {
    const double lo = a == 0 ? lo_.x() : lo_.y(), hi = lo + (a == 0 ? nx_ : ny_) * cell_;
    double ta = (lo - o[a]) * inv[a], tb = (hi - o[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t_enter = std::max(t_enter, ta);
    t_exit = std::min(t_exit, tb);
  }
  if (t_enter < t_exit) {
    const Eigen::Vector3d start = o + t_enter * d;
    int ix = std::clamp(static_cast<int>(std::floor((start.x() - lo_.x()) / cell_)), 0, nx_ - 1);
    int iy = std::clamp(static_cast<int>(std::floor((start.y() - lo_.y()) / cell_)), 0, ny_ - 1);
    const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    double next_x = std::abs(d.x()) < 1e-15 ? inf : (lo_.x() + (ix + (step_x > 0 ? 1 : 0)) * cell_ - o.x()) * inv.x();
    double next_y = std::abs(d.y()) < 1e-15 ? inf : (lo_.y() + (iy + (step_y > 0 ? 1 : 0)) * cell_ - o.y()) * inv.y();
    const double dt_x = std::abs(d.x()) < 1e-15 ? inf : cell_ * std::abs(inv.x());
    const double dt_y = std::abs(d.y()) < 1e-15 ? inf : cell_ * std::abs(inv.y());
    Hit candidate;
    double cell_entry = t_enter;
    while (true) {
      const std::size_t c = static_cast<std::size_t>(iy) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(ix);
      const double cell_exit_t = std::min(next_x, next_y);
      // The ray's lowest point inside the cell is above everything in it: nothing to test.
      const double z_low = o.z() + (d.z() > 0 ? cell_entry : std::min(cell_exit_t, best)) * d.z();
      const bool skip = z_low > cell_top_[c];
      for (std::uint32_t r = skip ? cell_start_[c + 1] : cell_start_[c]; r < cell_start_[c + 1]; ++r) {
        const std::uint32_t ref = cell_refs_[r];
        const std::uint32_t kind = ref >> 30, index = ref & 0x3fffffffu;
        bool hit_it = false;
        if (kind == 0) hit_it = IntersectBox(boxes_[index], o, inv, best, &candidate);
        else if (kind == 1) hit_it = IntersectCylinder(cylinders_[index], o, d, best, &candidate);
        else hit_it = IntersectSphere(spheres_[index], o, d, best, &candidate);
        if (hit_it && candidate.t < best) {
          best = candidate.t;
          h = candidate;
          found = true;
        }
      }
      const double cell_exit = std::min(next_x, next_y);
      if (found && best <= cell_exit) break;
      if (cell_exit > best || cell_exit > t_max) break;
      if (d.z() > 0 && o.z() + cell_exit * d.z() > z_top_) break;
      cell_entry = cell_exit;
      if (next_x < next_y) {
        ix += step_x;
        next_x += dt_x;
        if (ix < 0 || ix >= nx_) break;
      } else {
        iy += step_y;
        next_y += dt_y;
        if (iy < 0 || iy >= ny_) break;
      }
    }
  }
  if (!found) return false;
  h.point = o + h.t * d;
  if (h.material == Material::kGround) h.normal = GroundNormal(h.point.x(), h.point.y());
  *hit = h;
  return true;
}

void Scene::LampsNear(const Eigen::Vector3d& p, double radius, std::vector<Eigen::Vector3d>* out) const {
  const int ia = std::max(0, static_cast<int>(std::floor((p.x() - radius - lo_.x()) / cell_)));
  const int ib = std::min(nx_ - 1, static_cast<int>(std::floor((p.x() + radius - lo_.x()) / cell_)));
  const int ja = std::max(0, static_cast<int>(std::floor((p.y() - radius - lo_.y()) / cell_)));
  const int jb = std::min(ny_ - 1, static_cast<int>(std::floor((p.y() + radius - lo_.y()) / cell_)));
  for (int a = ia; a <= ib; ++a) {
    for (int b = ja; b <= jb; ++b) {
      const std::size_t c = static_cast<std::size_t>(b) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(a);
      for (std::uint32_t r = lamp_start_[c]; r < lamp_start_[c + 1]; ++r) {
        const Eigen::Vector3d& l = lamps_[lamp_refs_[r]];
        if ((l.head<2>() - p.head<2>()).squaredNorm() < radius * radius) out->push_back(l);
      }
    }
  }
}

}  // namespace vo::synth
