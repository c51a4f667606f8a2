#pragma once

// The built-in classical baseline: a small but complete monocular pipeline on
// OpenCV and Ceres, up to scale.
//   1. Shi-Tomasi corners (goodFeaturesToTrack), replenished under a mask
//      when fewer than min_features survive;
//   2. pyramidal Lucas-Kanade tracking with a forward-backward check;
//   3. essential matrix with RANSAC (findEssentialMat) and the cheirality
//      test (recoverPose) for T_(i-1,i);
//   4. a sliding-window bundle adjustment over the last `window` frames
//      (poses + points triangulated from the window, reprojection error with
//      a Huber loss; the window's first pose fixed, the scale gauge fixed by
//      keeping the first step's length), which refines the newest step.
// Every answered step of `classical` has unit translation: the runner
// rescales per frame with GT (privileged) or scores with a scale-free
// protocol.
//
// classical-metric (ClassicalOptions::metric) is the same pipeline with
// metric steps, without ground truth: every frame, the tracks seen in the
// newest frame inside the road region (pixels whose flat-ground distance,
// from the known camera height, is below ground_max_distance_m and whose
// lateral offset is below ground_half_width_m) are triangulated from their
// oldest view in the window, a plane is fitted to them (ground_scale.h) and
// known height / fitted height gives metres per window unit, filtered over
// time; the step's metric length is that times the step's length in window
// units. The window's bundle adjustment keeps its unit from frame to frame,
// so the filter only has to follow a slow drift. The height is
// `camera_height_m` when set, else the dataset's (SequenceBegin); with
// neither the sequence fails with a message saying how to give it. Extra
// corners are detected in the road region every frame (ground_features), as
// road texture is weaker than facades and road points leave the image
// quickly. A step without an accepted fit keeps the previous step's speed
// as far as the filter's uncertainty allows (ScaleFilter::Prior, sigma
// scale_speed_change; counted in stats().constant_speed_steps): the window's
// unit drifts without a fit. Until the first fit of a sequence the previous
// step's length is kept outright, 1 m after a start (stats().unscaled_steps);
// after a tracking failure the filter restarts from constant speed.
//
// Without intrinsics (--intrinsics none) it assumes a pinhole with
// f = 0.8 max(W, H) (a ~64 degree horizontal field of view for landscape
// images) and the principal point at the image centre; guessed_intrinsics()
// says so. When tracking fails (too few tracks or RANSAC inliers) it repeats
// the previous step (constant velocity), or answers identity rotation with
// forward unit translation when there is none, and counts it in stats().

#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "benchmark/backend.h"
#include "benchmark/backends/ground_scale.h"

namespace vo {

struct ClassicalOptions {
  int max_features = 1500;
  int min_features = 1000;            // re-detect below this many tracks
  double feature_quality = 0.01;      // goodFeaturesToTrack qualityLevel
  double min_feature_distance_px = 8;
  int lk_window_px = 21;
  int lk_levels = 3;
  double max_forward_backward_px = 1.0;
  double ransac_threshold_px = 1.0;
  double ransac_confidence = 0.999;
  int min_inliers = 30;               // fewer: tracking failure, fallback motion
  int window = 5;                     // frames in the bundle adjustment; < 2 disables it
  double huber_px = 1.0;
  int max_iterations = 15;
  int max_points = 500;               // points in one window adjustment (the longest tracks)
  // classical-metric: metric steps from the camera height (see above).
  bool metric = false;
  std::optional<double> camera_height_m;  // overrides the dataset's height
  double ground_max_distance_m = 25.0;
  double ground_half_width_m = 4.0;
  int ground_features = 250;             // corners kept in the road region
  GroundFitOptions ground_fit;
  ScaleFilterOptions scale_filter;
};

// Keys: max_features, min_features, min_inliers, window, huber_px,
// ransac_threshold_px, max_iterations, max_points, lk_window_px, lk_levels;
// with `metric` also
// camera_height_m, ground_max_distance_m, ground_half_width_m,
// ground_features, ground_min_points, ground_inlier_ratio, ground_max_tilt_deg,
// scale_drift, scale_measurement_floor, scale_speed_change. Throws InputError naming `origin` for
// an unknown key or a bad value.
ClassicalOptions ParseClassicalOptions(const std::map<std::string, std::string>& values,
                                       const std::string& origin = "classical options", bool metric = false);

struct ClassicalStats {
  std::size_t frames = 0;        // frames seen (all sequences)
  std::size_t steps = 0;         // poses answered
  std::size_t fallbacks = 0;     // steps answered by the fallback motion
  std::size_t refinements = 0;   // window adjustments whose result was used
  std::size_t last_tracks = 0;   // tracks surviving the forward-backward check, last frame
  std::size_t last_inliers = 0;  // recoverPose inliers, last frame
  double mean_inliers = 0;       // over the estimated (non-fallback) steps
  // classical-metric only:
  std::size_t ground_fits = 0;      // frames with a ground-plane fit
  std::size_t ground_rejected = 0;  // fits the scale filter's gate rejected
  std::size_t unscaled_steps = 0;   // steps answered before the sequence's first fit
  std::size_t constant_speed_steps = 0;  // steps without an accepted fit: the constant-speed prior
  double last_ground_points = 0;    // road candidates in the last frame
  double last_height_units = 0;     // the last fit's camera height, window units
};

class ClassicalBackend : public Backend {
 public:
  explicit ClassicalBackend(const ClassicalOptions& options);
  ~ClassicalBackend() override;

  std::string name() const override { return options_.metric ? "classical-metric" : "classical"; }
  TranslationScale scale() const override {
    return options_.metric ? TranslationScale::kMetric : TranslationScale::kUpToScale;
  }
  void BeginSequence(const SequenceBegin& begin) override;
  std::optional<Rigid3d> ProcessFrame(const FrameInput& frame) override;
  void EndSequence() override;

  const ClassicalStats& stats() const { return stats_; }
  bool guessed_intrinsics() const;

 private:
  struct State;
  ClassicalOptions options_;
  ClassicalStats stats_;
  std::unique_ptr<State> state_;
};

std::unique_ptr<ClassicalBackend> MakeClassicalBackend(const ClassicalOptions& options = {});

}  // namespace vo
