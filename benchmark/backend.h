#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

#include "loaders/sequence.h"
#include "metrics/pose.h"

namespace vo {

// Whether a backend's translations are in metres or only up to scale. The
// runner scores up-to-scale output with per-frame GT scale (privileged).
enum class TranslationScale { kMetric, kUpToScale };
std::string ToString(TranslationScale scale);  // "metric", "up-to-scale"
std::optional<TranslationScale> ParseTranslationScale(std::string_view text);

// What a backend learns when a sequence begins. `camera` is absent when the
// run gives no intrinsics (--intrinsics none). `sequence` is set only for
// built-in backends that are allowed to see ground truth (the oracle); the
// runner never passes it across a plugin boundary. `camera_height` is the
// rig's camera height above the road when the dataset knows it (a rig
// property, not ground truth of the motion: every method may use it).
struct SequenceBegin {
  std::string sequence_id;
  int width = 0;
  int height = 0;
  double rate_hz = 0;
  std::optional<Camera> camera;
  std::optional<CameraHeight> camera_height;
  const Sequence* sequence = nullptr;
};

struct FrameInput {
  std::int64_t index = 0;  // frame index in the sequence
  std::int64_t t_ns = 0;
  std::string image_path;
  cv::Mat image;  // decoded, 8-bit, 1 or 3 channels (BGR); may be empty for backends that read paths
};

// Why a backend failed on a sequence; the runner records it and goes on.
enum class BackendFailure { kCrashed, kTimeout, kProtocol, kInvalidPose, kError };
std::string ToString(BackendFailure failure);  // crashed, timeout, protocol, invalid_pose, error

class BackendError : public std::runtime_error {
 public:
  BackendError(BackendFailure kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  BackendFailure kind() const { return kind_; }

 private:
  BackendFailure kind_;
};

// The one contract every method implements: a sequence begins, frames arrive
// in order, the backend answers the relative pose T_(i-1,i) = P_(i-1)^-1 P_i
// (camera i in camera i-1, OpenCV axes) for every frame after the first, then
// the sequence ends. Throws BackendError on failure.
class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::string name() const = 0;
  virtual TranslationScale scale() const = 0;
  virtual void BeginSequence(const SequenceBegin& begin) = 0;
  // nullopt for the first frame of a sequence; a pose for every later frame.
  virtual std::optional<Rigid3d> ProcessFrame(const FrameInput& frame) = 0;
  virtual void EndSequence() = 0;
};

}  // namespace vo
