#pragma once

// Metric scale for a monocular pipeline from the camera's known height above
// the road (the technique of libviso2's monocular mode and of Song and
// Chandraker, CVPR 2014): points triangulated on the road in front of the car
// lie on a plane; the plane's distance from the camera, h, is in the
// reconstruction's own units, so metres per unit = known height / h. One fit
// per frame is noisy (a few dozen road points, small baselines), so the
// per-frame values go through a Kalman filter over time.
//
//   FitGroundPlane   robust plane fit: RANSAC on three-point planes whose
//                    normal is near the camera's down axis, scored with a
//                    truncated quadratic of the relative point-to-plane
//                    distance (scale-free, as the units are unknown), then
//                    weighted total least squares on the inliers (weights
//                    parallax^2), repeated until the inlier set settles.
//   ScaleFilter      the log of metres-per-unit as a random walk (the
//                    reconstruction's unit drifts slowly from frame to frame)
//                    with the per-frame fits as measurements; a measurement
//                    more than `gate_sigmas` from the prediction is rejected;
//                    `warmup` rejected in a row on the same side restart it
//                    from their median. A frame without an accepted fit gets
//                    the constant-speed prior instead (Prior).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace vo {

struct GroundFitOptions {
  double max_tilt_deg = 15.0;   // plane normal vs the camera's y (down) axis: camera pitch and roll, road slope
  double inlier_ratio = 0.06;   // inlier: |distance to plane| < inlier_ratio * height
  std::size_t min_points = 12;  // fewer candidates (or inliers): no fit
  int iterations = 150;         // RANSAC samples
};

struct GroundPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // unit, pointing from the camera towards the road
  double height = 0;         // distance of the camera centre from the plane, in the points' units
  std::size_t inliers = 0;
  double relative_rms = 0;   // weighted RMS of the inliers' distances, divided by `height`
  // Standard error of `height` relative to it: relative_rms over the square
  // root of the inliers' effective count (sum w)^2 / sum w^2 less the
  // plane's three degrees of freedom. It ignores what all points share (the
  // step's own error), which ScaleFilterOptions::measurement_floor covers.
  double relative_sigma = 0;
};

// A triangulated road candidate in the camera frame (OpenCV axes: y down, z
// forward). Its relative height error is about the angular noise of the
// image over the parallax angle between its two rays, so it weighs
// parallax^2 in the refinement.
struct GroundPoint {
  Eigen::Vector3d position;
  double parallax_rad = 0;
};

// `seed` makes the RANSAC samples reproducible. nullopt when too few points
// agree.
std::optional<GroundPlane> FitGroundPlane(const std::vector<GroundPoint>& points, const GroundFitOptions& options,
                                          std::uint64_t seed);

struct ScaleFilterOptions {
  double drift_per_frame = 0.03;     // sigma of the unit's relative change from one frame to the next
  double measurement_floor = 0.04;   // smallest relative sigma of one fit (shared pose error of all its points)
  double gate_sigmas = 3.0;
  std::size_t warmup = 3;            // the first fits are pooled by their median before gating starts
  // Sigma of the vehicle's relative speed change from one frame to the next:
  // the constant-speed prior for a step the road did not measure. A car
  // accelerating at 3 m/s^2 at 7 m/s changes speed by about 4 % in 0.1 s.
  double speed_change_per_frame = 0.05;
};

// Metres per reconstruction unit, filtered in the log domain (relative errors
// are symmetric there: a fit 20 % high and one 20 % low weigh the same).
class ScaleFilter {
 public:
  explicit ScaleFilter(const ScaleFilterOptions& options) : options_(options) {}

  // A new frame: the unit may have drifted since the last one.
  void Predict();
  // One fit: metres per unit with its relative sigma. Returns false when the
  // gate rejects it.
  bool Update(double metres_per_unit, double relative_sigma);
  // The reconstruction restarted in new units whose size is known only
  // roughly (`metres_per_unit`, e.g. from assuming constant speed over the
  // restart): the estimate jumps there and its uncertainty grows by
  // `relative_sigma`. Before the warm-up is over the pooled fits are in the
  // old units, so they are dropped instead.
  void Restart(double metres_per_unit, double relative_sigma);
  // A frame without an accepted fit: the motion model's metres per unit (the
  // previous step's metric length over this step's length in units, i.e.
  // constant speed) as a measurement of `relative_sigma`, never gated and
  // not counted as a fit. Without it the estimate would stay where the last
  // fit left it while the window's unit drifts. Before the warm-up is over
  // it does nothing: the warm-up pools fits only.
  void Prior(double metres_per_unit, double relative_sigma);
  void Reset();

  std::optional<double> metres_per_unit() const;
  std::size_t accepted() const { return accepted_; }
  std::size_t rejected() const { return rejected_; }
  std::size_t reinitialised() const { return reinitialised_; }

 private:
  // The estimate from pooled measurements: their median, with the median
  // variance over their count.
  void InitialiseFrom(const std::vector<double>& logs, const std::vector<double>& vars);

  ScaleFilterOptions options_;
  std::vector<double> warmup_logs_;  // log measurements while warming up
  std::vector<double> warmup_vars_;
  bool initialised_ = false;
  double log_scale_ = 0;
  double variance_ = 0;
  std::size_t accepted_ = 0;
  std::size_t rejected_ = 0;
  // Rejected fits in a row, as log measurements and variances: `warmup` of
  // them on the same side of the estimate are a level the estimate lost, not
  // outliers (which scatter to both sides), and the filter starts over from
  // their median.
  std::vector<double> rejected_logs_;
  std::vector<double> rejected_vars_;
  std::size_t reinitialised_ = 0;
};

}  // namespace vo
