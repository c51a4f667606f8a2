#pragma once

// Per-frame condition tags of one sequence, as a run stores them and reports
// read them (docs/conditions.md, "Frame-level breakdowns"): for every key,
// the runs of consecutive frames with one value. A sequence's own tags
// (Sequence::tags) hold for all of its frames; these are the ones that vary
// from frame to frame (the image-derived tags of loaders/conditions/).

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vo {

// Frames first..last (Frame::index, inclusive) carry `value`.
struct FrameTagRun {
  std::int64_t first = 0;
  std::int64_t last = 0;
  std::string value;
  bool operator==(const FrameTagRun&) const = default;
};

struct FrameTags {
  std::string tagger;       // what decided them, e.g. "vo-bench-conditions/1"
  std::size_t frames = 0;   // frames of the sequence the tagger saw
  // key -> runs in frame order, not overlapping; a frame in no run of a key
  // has no value for it (its measure could not decide, or it was unreadable).
  std::map<std::string, std::vector<FrameTagRun>> keys;

  bool empty() const { return keys.empty(); }
  bool HasKey(const std::string& key) const { return keys.count(key) > 0; }
  // The value of `key` at frame index `frame`; nullopt when undecided.
  std::optional<std::string> ValueAt(const std::string& key, std::int64_t frame) const;
  bool operator==(const FrameTags&) const = default;
};

// Builds the runs from one value per frame: `frame_indices` in increasing
// order and, per key, one value per frame ("" = undecided). Throws
// InputError when the indices do not increase or a key's values are not one
// per frame.
FrameTags MakeFrameTags(const std::string& tagger, const std::vector<std::int64_t>& frame_indices,
                        const std::map<std::string, std::vector<std::string>>& values);

// {"tagger", "frames", "keys": {key: [[first, last, value], ...]}}; an empty
// FrameTags is {}.
nlohmann::json ToJson(const FrameTags& tags);
// Reads ToJson back; {} and null are empty. Throws InputError naming `where`
// and the field for anything else (runs out of order or overlapping too).
FrameTags FrameTagsFromJson(const nlohmann::json& json, const std::string& where);

}  // namespace vo
