#pragma once

#include <cstdint>
#include <string>

#include <opencv2/core.hpp>

namespace vo {

// The largest still image vo-bench decodes: a 16-bit 8K PNG is ~200 MB.
inline constexpr std::uint64_t kMaxImageFileBytes = std::uint64_t{1} << 30;

// Decodes the still image at `path` with OpenCV (`flags`: cv::IMREAD_*).
// The file is opened by the rule of util/input_file.h (regular files only, so
// a FIFO cannot block a run; size bounded before reading) and decoded from
// memory, after the completeness rule (ImageCompletenessProblem,
// gta_capture_format/validator.h). Every reader of frame images (the runner's
// prefetch, the classical backend, validate) comes here; the condition
// tagger reads by the same two rules (loaders/conditions/image_input.h). Paths are resolved inside the dataset root
// by the loaders. Throws InputError naming the file when it cannot be read or
// decoded.
cv::Mat DecodeImageFile(const std::string& path, int flags);

}  // namespace vo
