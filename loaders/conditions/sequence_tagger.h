#pragma once

// Condition tags of a whole sequence: every frame's measures (frame_measures.h),
// the lens measures of its window (lens_contamination.h), the tags decided
// from them, and the per-sequence summary (the share of frames per value)
// that becomes the sequence's inferred tags. docs/conditions.md describes
// the measures and how the summaries reach datasets, validation and runs.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders/conditions/frame_measures.h"
#include "loaders/conditions/lens_contamination.h"
#include "loaders/sequence.h"

namespace vo::conditions {

// Names the measures and thresholds; stored with every cached result, so a
// change of either makes old caches stale. Bump it with any such change.
inline constexpr const char* kTaggerVersion = "vo-bench-conditions/1";

struct FrameConditions {
  std::int64_t frame = 0;  // Frame::index
  std::string image;
  std::string error;  // the image could not be read: no measures
  FrameMeasures measures;
  std::optional<LensMeasures> lens;  // absent: the sequence is shorter than the lens window

  // Tags in InferredTagKeys() order (a key is missing when its measure could
  // not decide) and every measure's report.
  FrameDecisions Decide() const;
};

// How the frames of a sequence split over one key's values.
struct TagShare {
  std::string key;
  std::vector<std::pair<std::string, std::size_t>> counts;  // in InferredTagValues(key) order
  std::size_t frames = 0;                                   // frames with a value for the key
  std::string majority;                                     // the most frequent value ("" when no frame decided)
  double share = 0;                                         // of the majority value
};

struct SequenceConditions {
  std::string sequence;
  std::string tagger = kTaggerVersion;
  std::vector<FrameConditions> frames;
  std::vector<std::string> warnings;  // e.g. too short for the lens window

  std::size_t failed_frames() const;
  std::vector<TagShare> Shares() const;
  // One tag per key that any frame decided: the majority value, source
  // kInferred, evidence the shares ("50 frames: day 0.96, dusk 0.04").
  std::vector<ConditionTag> SequenceTags() const;
};

// Measures every frame of `sequence` in order. An unreadable frame is
// recorded with its error (naming the file) and skipped; the lens window
// runs over the readable frames. Never throws for bad images.
SequenceConditions TagSequence(const Sequence& sequence);

// The per-frame record of `vo-bench tag --format json`:
// {"frame", "image", "tags": {key: value}, "measures": {name: {value,
// thresholds, confidence, tag, source: "inferred"}}, "confidence": {key: c}}
// or {"frame", "image", "error"}.
nlohmann::json FrameJson(const FrameConditions& frame);
// {key: {"value": majority, "share", "frames", "counts": {value: n}}}.
nlohmann::json SharesJson(const std::vector<TagShare>& shares);

}  // namespace vo::conditions
