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
// Every answered step has unit translation: the runner rescales per frame
// with GT (privileged) or scores with a scale-free protocol.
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
#include <string>

#include "benchmark/backend.h"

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
  int max_points = 800;               // points in one window adjustment
};

// Keys: max_features, min_features, min_inliers, window, huber_px,
// ransac_threshold_px, max_iterations, max_points. Throws InputError naming
// `origin` for an unknown key or a bad value.
ClassicalOptions ParseClassicalOptions(const std::map<std::string, std::string>& values,
                                       const std::string& origin = "classical options");

struct ClassicalStats {
  std::size_t frames = 0;        // frames seen (all sequences)
  std::size_t steps = 0;         // poses answered
  std::size_t fallbacks = 0;     // steps answered by the fallback motion
  std::size_t refinements = 0;   // window adjustments whose result was used
  std::size_t last_tracks = 0;   // tracks surviving the forward-backward check, last frame
  std::size_t last_inliers = 0;  // recoverPose inliers, last frame
  double mean_inliers = 0;       // over the estimated (non-fallback) steps
};

class ClassicalBackend : public Backend {
 public:
  explicit ClassicalBackend(const ClassicalOptions& options);
  ~ClassicalBackend() override;

  std::string name() const override { return "classical"; }
  TranslationScale scale() const override { return TranslationScale::kUpToScale; }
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
