// The road-plane fit and the scale filter of classical-metric on points and
// measurements whose truth is known by construction.
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "benchmark/backends/ground_scale.h"

namespace vo {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A road plane `height` units below the camera, its normal the camera's down
// axis tilted by `pitch` about x and `roll` about z.
struct Road {
  double height = 1;
  Eigen::Vector3d normal, along, across;  // along: forward on the road; across: to the right
  Road(double h, double pitch, double roll) : height(h) {
    const Eigen::Matrix3d tilt =
        (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()))
            .toRotationMatrix();
    normal = tilt * Eigen::Vector3d::UnitY();
    along = tilt * Eigen::Vector3d::UnitZ();
    across = tilt * Eigen::Vector3d::UnitX();
  }
  // `above` units above the road, `z` ahead, `x` to the side; parallax falls
  // with distance as on a drive.
  GroundPoint At(double z, double x, double above) const {
    return {(height - above) * normal + z * along + x * across, 0.05 * height / z};
  }
};

// `count` road points 2..12 heights ahead, +-2 heights to the side, with
// Gaussian noise along the normal of sigma `relative_noise` * height.
std::vector<GroundPoint> RoadPoints(const Road& road, double relative_noise, int count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> forward(2.0 * road.height, 12.0 * road.height),
      side(-2.0 * road.height, 2.0 * road.height);
  std::normal_distribution<double> noise(0.0, relative_noise * road.height);
  std::vector<GroundPoint> points;
  for (int i = 0; i < count; ++i) {
    const double z = forward(rng), x = side(rng);
    points.push_back(road.At(z, x, noise(rng)));
  }
  return points;
}

TEST(FitGroundPlane, RecoversHeightAndNormalOfATiltedRoad) {
  const Road road(2.5, 3.0 * kDeg, -2.0 * kDeg);
  const std::vector<GroundPoint> points = RoadPoints(road, 0.005, 80, 11);
  const std::optional<GroundPlane> plane = FitGroundPlane(points, GroundFitOptions{}, 1);
  ASSERT_TRUE(plane.has_value());
  // 80 points with 0.5 % noise: the height's standard error is ~0.1 %.
  EXPECT_NEAR(plane->height, 2.5, 2.5 * 0.004);
  EXPECT_LT(std::acos(std::min(1.0, plane->normal.dot(road.normal))), 0.5 * kDeg);
  EXPECT_EQ(plane->inliers, 80u);
  EXPECT_NEAR(plane->relative_rms, 0.005, 0.002);
  EXPECT_GT(plane->relative_sigma, 0.0);
  EXPECT_LT(plane->relative_sigma, plane->relative_rms);
}

TEST(FitGroundPlane, IgnoresPointsOffTheRoad) {
  const Road road(1.0, 1.0 * kDeg, 0.0);
  std::vector<GroundPoint> points = RoadPoints(road, 0.003, 60, 5);
  // The flank of a parked car inside the road region: 40 % of the
  // candidates, 0.15 to 0.9 heights above the road (the inlier band is 0.06).
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 40; ++i) points.push_back(road.At(3.0 + 8.0 * u(rng), 1.5, 0.15 + 0.75 * u(rng)));
  const std::optional<GroundPlane> plane = FitGroundPlane(points, GroundFitOptions{}, 3);
  ASSERT_TRUE(plane.has_value());
  EXPECT_NEAR(plane->height, 1.0, 0.005);
  EXPECT_EQ(plane->inliers, 60u);
}

TEST(FitGroundPlane, RefusesTooFewPointsAndSteepPlanes) {
  GroundFitOptions options;
  const std::vector<GroundPoint> few = RoadPoints(Road(1.0, 0.0, 0.0), 0.001, static_cast<int>(options.min_points) - 1, 1);
  EXPECT_FALSE(FitGroundPlane(few, options, 1).has_value());
  // A plane 40 degrees from the down axis (a ramp or a facade) is not the road.
  const std::vector<GroundPoint> wall = RoadPoints(Road(1.0, 40.0 * kDeg, 0.0), 0.001, 50, 2);
  EXPECT_FALSE(FitGroundPlane(wall, options, 1).has_value());
  // The same plane is accepted once the tilt bound allows it.
  options.max_tilt_deg = 45.0;
  EXPECT_TRUE(FitGroundPlane(wall, options, 1).has_value());
}

TEST(FitGroundPlane, IsScaleFreeAndReproducible) {
  const std::vector<GroundPoint> points = RoadPoints(Road(1.0, 2.0 * kDeg, 1.0 * kDeg), 0.01, 50, 21);
  std::vector<GroundPoint> scaled = points;
  for (GroundPoint& p : scaled) p.position *= 37.0;  // the reconstruction's unit is arbitrary
  const std::optional<GroundPlane> a = FitGroundPlane(points, GroundFitOptions{}, 4);
  const std::optional<GroundPlane> b = FitGroundPlane(scaled, GroundFitOptions{}, 4);
  const std::optional<GroundPlane> again = FitGroundPlane(points, GroundFitOptions{}, 4);
  ASSERT_TRUE(a && b && again);
  EXPECT_NEAR(b->height / a->height, 37.0, 37.0 * 1e-9);
  EXPECT_EQ(a->inliers, b->inliers);
  EXPECT_NEAR(a->relative_sigma, b->relative_sigma, 1e-12);
  EXPECT_EQ(a->height, again->height);
}

TEST(ScaleFilter, PoolsTheWarmUpByItsMedianThenGatesOutliers) {
  ScaleFilterOptions options;
  options.warmup = 3;
  ScaleFilter filter(options);
  EXPECT_FALSE(filter.metres_per_unit().has_value());
  // One bad first fit (x3) among the warm-up: the median ignores it.
  EXPECT_TRUE(filter.Update(6.0, 0.05));
  EXPECT_TRUE(filter.Update(2.0, 0.05));
  ASSERT_TRUE(filter.metres_per_unit().has_value());
  EXPECT_TRUE(filter.Update(2.02, 0.05));
  EXPECT_NEAR(*filter.metres_per_unit(), 2.02, 1e-12);
  // After the warm-up a fit 50 % off (many sigmas) is rejected and changes nothing.
  filter.Predict();
  EXPECT_FALSE(filter.Update(3.0, 0.05));
  EXPECT_EQ(filter.rejected(), 1u);
  EXPECT_NEAR(*filter.metres_per_unit(), 2.02, 1e-12);
  // A fit within the gate moves the estimate towards it, not onto it.
  filter.Predict();
  EXPECT_TRUE(filter.Update(2.1, 0.05));
  EXPECT_GT(*filter.metres_per_unit(), 2.02);
  EXPECT_LT(*filter.metres_per_unit(), 2.1);
  EXPECT_EQ(filter.accepted(), 4u);
  EXPECT_FALSE(filter.Update(-1.0, 0.05));
  EXPECT_FALSE(filter.Update(std::nan(""), 0.05));
}

TEST(ScaleFilter, AveragesNoisyFitsBelowTheirOwnScatter) {
  ScaleFilterOptions options;
  options.drift_per_frame = 0.005;
  ScaleFilter filter(options);
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 0.08);  // 8 % per fit, in log
  double sum_sq = 0;
  int counted = 0;
  for (int frame = 0; frame < 400; ++frame) {
    filter.Predict();
    filter.Update(1.7 * std::exp(noise(rng)), 0.08);
    if (frame >= 50) {
      const double e = std::log(*filter.metres_per_unit() / 1.7);
      sum_sq += e * e;
      ++counted;
    }
  }
  // Steady-state Kalman error for q = 0.005^2, r = 0.08^2: sqrt(P) ~ 0.019.
  EXPECT_LT(std::sqrt(sum_sq / counted), 0.03);
}

TEST(ScaleFilter, RestartJumpsToTheGivenScaleAndWidensTheGate) {
  ScaleFilter filter(ScaleFilterOptions{});
  for (int i = 0; i < 5; ++i) {
    filter.Predict();
    filter.Update(1.0, 0.04);
  }
  filter.Restart(4.0, 0.2);
  EXPECT_NEAR(*filter.metres_per_unit(), 4.0, 1e-12);
  // 20 % off the restart guess: inside the widened gate.
  filter.Predict();
  EXPECT_TRUE(filter.Update(4.8, 0.04));
  // Before the warm-up ends there is nothing in the new units to keep.
  ScaleFilter fresh(ScaleFilterOptions{});
  fresh.Update(1.0, 0.04);
  fresh.Restart(4.0, 0.2);
  EXPECT_FALSE(fresh.metres_per_unit().has_value());
}

TEST(ScaleFilter, ThePriorFollowsTheMotionModelByTheVarianceRatioAndNeedsAWarmUp) {
  ScaleFilterOptions options;
  options.warmup = 1;
  options.drift_per_frame = 0.03;
  ScaleFilter filter(options);
  // Before any fit there is nothing to hold: the prior does not start the filter.
  filter.Prior(3.0, 0.05);
  EXPECT_FALSE(filter.metres_per_unit().has_value());
  ASSERT_TRUE(filter.Update(2.0, 0.04));  // variance 0.04^2
  filter.Predict();                       // + 0.03^2 = 0.0025
  filter.Prior(2.0 * std::exp(0.1), 0.05);
  // Kalman gain P / (P + r^2) = 0.0025 / (0.0025 + 0.0025) = 0.5 in log.
  EXPECT_NEAR(std::log(*filter.metres_per_unit() / 2.0), 0.05, 1e-12);
  // Not a fit: the counters stay, and a fit inside the gate still counts.
  EXPECT_EQ(filter.accepted(), 1u);
  EXPECT_EQ(filter.rejected(), 0u);
  // Frames without fits: each prior moves the estimate onto the held speed,
  // so the window's drifting unit is followed instead of kept.
  for (int i = 0; i < 60; ++i) {
    filter.Predict();
    filter.Prior(5.0, 0.05);
  }
  EXPECT_NEAR(*filter.metres_per_unit(), 5.0, 5.0 * 1e-6);
}

TEST(ScaleFilter, RejectedFitsOnOneSideRestartItFromTheirMedianOutliersToBothSidesDoNot) {
  ScaleFilterOptions options;
  options.warmup = 3;
  options.drift_per_frame = 0.01;
  ScaleFilter filter(options);
  for (const double fit : {1.0, 1.0, 1.0}) filter.Update(fit, 0.04);
  ASSERT_NEAR(*filter.metres_per_unit(), 1.0, 1e-12);
  // Outliers alternating high and low are rejected and never restart it.
  for (int i = 0; i < 6; ++i) {
    filter.Predict();
    EXPECT_FALSE(filter.Update(i % 2 == 0 ? 2.0 : 0.5, 0.04));
  }
  EXPECT_EQ(filter.reinitialised(), 0u);
  EXPECT_NEAR(*filter.metres_per_unit(), 1.0, 1e-12);
  // The level moved (a restart the filter missed): three fits in a row, all
  // high, are the new level, and the filter starts over from their median.
  filter.Predict();
  EXPECT_FALSE(filter.Update(1.9, 0.04));
  filter.Predict();
  EXPECT_FALSE(filter.Update(2.1, 0.04));
  filter.Predict();
  EXPECT_FALSE(filter.Update(2.0, 0.04));
  EXPECT_EQ(filter.reinitialised(), 1u);
  EXPECT_NEAR(*filter.metres_per_unit(), 2.0, 1e-12);
  // From there, fits at the new level are accepted.
  filter.Predict();
  EXPECT_TRUE(filter.Update(2.05, 0.04));
}

}  // namespace
}  // namespace vo
