#pragma once

// The procedural world of `vo-bench synth`: an analytic scene that a ray
// caster intersects in double precision. GTA world axes (x east, y north,
// z up, metres).
//
//   city:     a Manhattan street grid (roads centred on x = i * kBlock and
//             y = j * kBlock, 12 m wide, 3.5 m sidewalks), blocks of
//             axis-aligned buildings, poles and street lights on the
//             sidewalks, parked cars (boxes) at the kerbs; flat ground z = 0.
//   off-road: a rough heightfield (hills plus bumps) with a dirt track
//             y = TrackY(x), trees (cylinder trunk + sphere canopy) and rocks
//             (boxes) away from the track.
//
// Objects are generated once from the seed and binned into a uniform 2D grid
// (9 m cells in the city, 10 m off road, each with its top height) that the
// ray walks with a 2D DDA. Every texture is a
// deterministic function of world coordinates (hash-based value noise), so a
// surface looks the same in every frame.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace vo::synth {

enum class SceneKind { kCity, kOffRoad };

enum class Material : std::uint8_t {
  kGround,
  kFacade,
  kCarBody,
  kCarCabin,
  kPole,
  kLampHead,
  kSign,
  kRock,
  kTrunk,
  kCanopy,
};

struct Box {
  Eigen::Vector3d lo, hi;
  Material material = Material::kFacade;
  std::uint32_t id = 0;  // hashes the object's look (colour, window layout)
};
struct Cylinder {  // vertical
  Eigen::Vector2d centre;
  double radius = 0, z0 = 0, z1 = 0;
  Material material = Material::kPole;
  std::uint32_t id = 0;
};
struct Sphere {
  Eigen::Vector3d centre;
  double radius = 0;
  Material material = Material::kCanopy;
  std::uint32_t id = 0;
};

struct Hit {
  double t = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Material material = Material::kGround;
  std::uint32_t id = 0;
};

// City layout constants (metres).
inline constexpr double kBlock = 72.0;          // street grid pitch
inline constexpr double kRoadHalfWidth = 6.0;   // kerb at |d| = 6
inline constexpr double kSidewalkEdge = 9.5;    // facades start here
inline constexpr double kLaneOffset = 2.0;      // driving line, right of the centre line
inline constexpr double kLampHeight = 7.0;

// Integer hash (SplitMix64 finaliser) and value noise in [0, 1].
std::uint64_t Hash64(std::uint64_t x);
std::uint64_t HashCombine(std::uint64_t a, std::uint64_t b);
double Hash01(std::uint64_t h);
double ValueNoise2(double x, double y, std::uint64_t salt);
// Sum of octaves starting at `wavelength` (halving), each faded out when its
// wavelength is below ~2 pixel footprints `footprint` (metres per pixel):
// a cheap mip-map, so distant texture does not alias. Result around 0, in [-1, 1].
double FilteredNoise(double x, double y, double wavelength, int octaves, double footprint, std::uint64_t salt);

class Scene {
 public:
  // Objects are generated inside [lo, hi] (xy) of the trajectory plus a margin.
  Scene(SceneKind kind, std::uint64_t seed, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi);

  SceneKind kind() const { return kind_; }
  std::uint64_t seed() const { return seed_; }

  // Nearest hit of origin + t dir with t in (0, t_max], or false (sky).
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_max, Hit* hit) const;

  // Ground height (analytic; the vehicle's wheels) and the off-road track line.
  double GroundHeight(double x, double y) const;
  // The surface the renderer intersects: off-road, GroundHeight sampled on a
  // 0.3 m grid around the track (bilinear), the smooth hills alone further out.
  double RenderedGroundHeight(double x, double y) const;
  Eigen::Vector3d GroundNormal(double x, double y) const;
  double TrackY(double x) const;
  double TrackSlope(double x) const;  // dTrackY/dx

  // Street light heads (city) within `radius` of p (xy), appended to `out`.
  void LampsNear(const Eigen::Vector3d& p, double radius, std::vector<Eigen::Vector3d>* out) const;

 private:
  bool IntersectGround(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max, double* t) const;
  void BuildCity();
  void BuildOffRoad();
  void Bin();
  void SampleTerrain();
  double Hills(double x, double y) const;

  SceneKind kind_;
  std::uint64_t seed_;
  Eigen::Vector2d lo_, hi_;
  double cell_ = 18.0;
  int nx_ = 0, ny_ = 0;
  double z_top_ = 0;  // highest object
  std::vector<Box> boxes_;
  std::vector<Cylinder> cylinders_;
  std::vector<Sphere> spheres_;
  std::vector<Eigen::Vector3d> lamps_;
  // CSR grid: cell c holds refs [cell_start_[c], cell_start_[c + 1]); a ref
  // is (kind << 30) | index with kind 0 box, 1 cylinder, 2 sphere.
  std::vector<std::uint32_t> cell_start_, cell_refs_;
  std::vector<double> cell_top_;  // highest object point in each cell
  std::vector<std::uint32_t> lamp_start_, lamp_refs_;
  // Off-road terrain parameters.
  double track_phase_[3] = {0, 0, 0};
  double hill_phase_[4] = {0, 0, 0, 0};
  std::vector<float> terrain_;  // RenderedGroundHeight samples, row-major
  Eigen::Vector2d terrain_lo_ = Eigen::Vector2d::Zero();
  int terrain_nx_ = 0, terrain_ny_ = 0;
};

}  // namespace vo::synth
