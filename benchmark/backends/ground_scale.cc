#include "benchmark/backends/ground_scale.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

namespace vo {
namespace {

double Weight(const GroundPoint& p) { return p.parallax_rad * p.parallax_rad; }

struct Plane {
  Eigen::Vector3d normal;
  double height = 0;
};

// The plane through three points, its normal oriented towards +y (down, the
// road); nullopt for nearly collinear samples or a plane through the camera.
std::optional<Plane> PlaneThrough(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Eigen::Vector3d n = (b - a).cross(c - a);
  const double norm = n.norm();
  // Collinear within ~1e-6 of the spread of the sample: no stable normal.
  if (norm < 1e-12 * std::max(1.0, (b - a).squaredNorm() + (c - a).squaredNorm())) return std::nullopt;
  n /= norm;
  if (n.y() < 0) n = -n;
  const double h = n.dot(a);
  if (!(h > 0)) return std::nullopt;
  return Plane{n, h};
}

// Weighted total least squares plane of the points flagged in `use`.
std::optional<Plane> FitWeighted(const std::vector<GroundPoint>& points, const std::vector<char>& use) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double total = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const double w = Weight(points[i]);
    centroid += w * points[i].position;
    total += w;
  }
  if (!(total > 0)) return std::nullopt;
  centroid /= total;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const Eigen::Vector3d d = points[i].position - centroid;
    scatter += Weight(points[i]) * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  if (eigen.info() != Eigen::Success) return std::nullopt;
  Eigen::Vector3d n = eigen.eigenvectors().col(0);  // smallest eigenvalue: the plane's normal
  if (n.y() < 0) n = -n;
  const double h = n.dot(centroid);
  if (!(h > 0)) return std::nullopt;
  return Plane{n, h};
}

}  // namespace

std::optional<GroundPlane> FitGroundPlane(const std::vector<GroundPoint>& points, const GroundFitOptions& options,
                                          std::uint64_t seed) {
  const std::size_t n = points.size();
  if (n < std::max<std::size_t>(3, options.min_points)) return std::nullopt;
  const double min_cos_tilt = std::cos(options.max_tilt_deg * M_PI / 180.0);
  const double tau = options.inlier_ratio;
  // Truncated quadratic (MSAC) of the relative distance: inliers count by how
  // well they fit, outliers a constant; relative, because the reconstruction
  // has no unit.
  auto cost = [&](const Plane& plane) {
    double sum = 0;
    for (const GroundPoint& p : points) {
      const double r = (plane.normal.dot(p.position) - plane.height) / plane.height;
      sum += std::min(r * r, tau * tau);
    }
    return sum;
  };
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::optional<Plane> best;
  double best_cost = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    const std::optional<Plane> plane = PlaneThrough(points[i].position, points[j].position, points[k].position);
    if (!plane || plane->normal.y() < min_cos_tilt) continue;
    const double c = cost(*plane);
    if (!best || c < best_cost) {
      best = plane;
      best_cost = c;
    }
  }
  if (!best) return std::nullopt;
  // Refine on the inliers; a new inlier set means a new fit, until it settles
  // (a handful of rounds: each one can only move the plane within tau).
  std::vector<char> inlier(n, 0);
  Plane plane = *best;
  for (int round = 0; round < 5; ++round) {
    bool changed = false;
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const char in = std::abs(plane.normal.dot(points[i].position) - plane.height) < tau * plane.height ? 1 : 0;
      changed = changed || in != inlier[i];
      inlier[i] = in;
      count += static_cast<std::size_t>(in);
    }
    if (count < std::max<std::size_t>(3, options.min_points)) return std::nullopt;
    if (!changed && round > 0) break;
    const std::optional<Plane> refined = FitWeighted(points, inlier);
    if (!refined || refined->normal.y() < min_cos_tilt) return std::nullopt;
    plane = *refined;
  }
  GroundPlane out;
  out.normal = plane.normal;
  out.height = plane.height;
  double weighted = 0, total = 0, total_sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!inlier[i]) continue;
    const double w = Weight(points[i]);
    const double r = plane.normal.dot(points[i].position) - plane.height;
    weighted += w * r * r;
    total += w;
    total_sq += w * w;
    ++out.inliers;
  }
  if (!(total > 0)) return std::nullopt;
  out.relative_rms = std::sqrt(weighted / total) / plane.height;
  const double effective = total * total / total_sq;
  out.relative_sigma = out.relative_rms / std::sqrt(std::max(1.0, effective - 3.0));
  return out;
}

void ScaleFilter::Predict() {
  if (initialised_) variance_ += options_.drift_per_frame * options_.drift_per_frame;
}

bool ScaleFilter::Update(double metres_per_unit, double relative_sigma) {
  if (!(metres_per_unit > 0) || !std::isfinite(metres_per_unit)) return false;
  const double z = std::log(metres_per_unit);
  const double r = std::max(relative_sigma, options_.measurement_floor);
  const double measurement_variance = r * r;
  if (!initialised_) {
    // Warm-up: no prediction to gate against yet, and one bad first fit must
    // not become the reference, so the first fits are pooled by their median.
    warmup_logs_.push_back(z);
    warmup_vars_.push_back(measurement_variance);
    ++accepted_;
    if (warmup_logs_.size() >= std::max<std::size_t>(1, options_.warmup)) InitialiseFrom(warmup_logs_, warmup_vars_);
    return true;
  }
  const double innovation = z - log_scale_;
  const double s = variance_ + measurement_variance;
  if (innovation * innovation > options_.gate_sigmas * options_.gate_sigmas * s) {
    ++rejected_;
    if (!rejected_logs_.empty() && (rejected_logs_.back() > log_scale_) != (z > log_scale_)) {
      rejected_logs_.clear();
      rejected_vars_.clear();
    }
    rejected_logs_.push_back(z);
    rejected_vars_.push_back(measurement_variance);
    if (rejected_logs_.size() >= std::max<std::size_t>(1, options_.warmup)) {
      std::vector<double> logs = std::move(rejected_logs_), vars = std::move(rejected_vars_);
      InitialiseFrom(logs, vars);
      ++reinitialised_;
    }
    return false;
  }
  rejected_logs_.clear();
  rejected_vars_.clear();
  const double gain = variance_ / s;
  log_scale_ += gain * innovation;
  variance_ *= 1.0 - gain;
  ++accepted_;
  return true;
}

void ScaleFilter::InitialiseFrom(const std::vector<double>& logs_in, const std::vector<double>& vars_in) {
  std::vector<double> logs = logs_in, vars = vars_in;
  std::nth_element(logs.begin(), logs.begin() + static_cast<long>(logs.size() / 2), logs.end());
  std::nth_element(vars.begin(), vars.begin() + static_cast<long>(vars.size() / 2), vars.end());
  log_scale_ = logs[logs.size() / 2];
  variance_ = vars[vars.size() / 2] / static_cast<double>(vars.size());
  initialised_ = true;
  rejected_logs_.clear();
  rejected_vars_.clear();
}

void ScaleFilter::Prior(double metres_per_unit, double relative_sigma) {
  if (!initialised_ || !(metres_per_unit > 0) || !std::isfinite(metres_per_unit) || !(relative_sigma > 0)) return;
  const double s = variance_ + relative_sigma * relative_sigma;
  const double gain = variance_ / s;
  log_scale_ += gain * (std::log(metres_per_unit) - log_scale_);
  variance_ *= 1.0 - gain;
}

void ScaleFilter::Restart(double metres_per_unit, double relative_sigma) {
  if (!initialised_ || !(metres_per_unit > 0) || !std::isfinite(metres_per_unit)) {
    Reset();
    return;
  }
  log_scale_ = std::log(metres_per_unit);
  variance_ += relative_sigma * relative_sigma;
  rejected_logs_.clear();  // in the old units
  rejected_vars_.clear();
}

void ScaleFilter::Reset() {
  warmup_logs_.clear();
  warmup_vars_.clear();
  rejected_logs_.clear();
  rejected_vars_.clear();
  initialised_ = false;
  log_scale_ = 0;
  variance_ = 0;
}

std::optional<double> ScaleFilter::metres_per_unit() const {
  if (initialised_) return std::exp(log_scale_);
  if (warmup_logs_.empty()) return std::nullopt;
  std::vector<double> logs = warmup_logs_;
  std::nth_element(logs.begin(), logs.begin() + static_cast<long>(logs.size() / 2), logs.end());
  return std::exp(logs[logs.size() / 2]);
}

}  // namespace vo
