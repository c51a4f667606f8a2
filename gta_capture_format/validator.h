#pragma once

// Checks a GTA capture clip folder before anyone trains or evaluates on it.
// Issues carry the file, the line (frames.csv rows: line = frame row + 2,
// the header being line 1) or frame index, and a one-line message.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vo {

// Pose continuity limits between consecutive frames (finite differences over
// the clip time). A car in GTA tops out near 60 m/s; a faster jump is a
// teleport or a camera switch. Speed violations are errors, acceleration and
// yaw rate violations warnings (crashes and spins are real).
inline constexpr double kGtaMaxSpeedMps = 100.0;
inline constexpr double kGtaMaxAccelerationMps2 = 30.0;
inline constexpr double kGtaMaxYawRateDegPerS = 180.0;

enum class IssueSeverity { kError, kWarning };

struct ValidationIssue {
  IssueSeverity severity = IssueSeverity::kError;
  std::string file;
  std::size_t line = 0;     // 0 when not tied to a line
  std::int64_t frame = -1;  // frame index, -1 when not tied to a frame
  std::string message;
};

struct ValidationReport {
  std::vector<ValidationIssue> issues;
  std::size_t errors() const;
  std::size_t warnings() const;
  bool ok() const { return errors() == 0; }
  // "error FILE:LINE: frame N: message", one issue per line.
  std::string ToText() const;
};

// Validates clip.json, frames.csv and the images of the clip folder `dir`.
// Never throws for bad data: every problem is an issue.
ValidationReport ValidateGtaClip(const std::filesystem::path& dir);
// dataset.json alone: readable, and no clip listed twice.
ValidationReport ValidateGtaDatasetManifest(const std::filesystem::path& root);
// dataset.json and every clip it lists.
ValidationReport ValidateGtaDataset(const std::filesystem::path& root);

// The one completeness rule for image files: empty when `bytes` hold a
// complete JPEG (a marker walk that reaches the end-of-image marker; bytes
// after it are allowed) or PNG (a chunk walk that reaches IEND), or are of a
// format without such a walk here; otherwise what is missing. libjpeg decodes
// a truncated JPEG into an image whose missing rows are grey, with only a
// warning, so every reader of frame images asks this first.
std::string ImageCompletenessProblem(std::span<const std::uint8_t> bytes);
std::span<const std::uint8_t> AsBytes(std::string_view bytes);

// Width and height from a JPEG (SOFn marker) or PNG (IHDR) header, without
// decoding. Reads at most the markers before the first SOF (bounded by the
// file size and 4096 segments), and the file's last bytes: a file that does
// not end with the JPEG EOI marker or the PNG IEND chunk is read whole and
// judged by ImageCompletenessProblem, so that a truncated file (whose header
// is intact) is caught. The file is opened by the rule of util/input_file.h
// (regular files only). nullopt for other formats, a truncated or malformed
// file, or a file that cannot be opened; `why` says which.
struct ImageSize {
  int width = 0;
  int height = 0;
};
std::optional<ImageSize> ReadImageHeaderSize(const std::filesystem::path& path, std::string* why = nullptr);

}  // namespace vo
