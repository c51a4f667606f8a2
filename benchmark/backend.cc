#include "benchmark/backend.h"

namespace vo {

std::string ToString(TranslationScale scale) {
  switch (scale) {
    case TranslationScale::kMetric:
      return "metric";
    case TranslationScale::kUpToScale:
      return "up-to-scale";
  }
  return "unknown";
}

std::optional<TranslationScale> ParseTranslationScale(std::string_view text) {
  if (text == "metric") return TranslationScale::kMetric;
  if (text == "up-to-scale") return TranslationScale::kUpToScale;
  return std::nullopt;
}

std::string ToString(BackendFailure failure) {
  switch (failure) {
    case BackendFailure::kCrashed:
      return "crashed";
    case BackendFailure::kTimeout:
      return "timeout";
    case BackendFailure::kProtocol:
      return "protocol";
    case BackendFailure::kInvalidPose:
      return "invalid_pose";
    case BackendFailure::kError:
      return "error";
  }
  return "unknown";
}

}  // namespace vo
