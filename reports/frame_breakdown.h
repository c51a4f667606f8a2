#pragma once

// Frame-level condition breakdowns (`vo-bench report --by-frames TAG`,
// docs/conditions.md "Frame-level breakdowns"): a condition such as glare
// holds for some frames of a drive, not for the drive; the errors are split
// by the frames that carry each value of a tag:
//  - per-frame APE within tagged spans: every maximal run of consecutive
//    scored frames carrying the value (at least 2) is re-based on its first
//    frame and scored like a sequence (SpanAte); a cell is the mean over the
//    spans, as ATE is the mean over sequences. Where a value holds for whole
//    sequences, its spans are the sequences and the cell is the sequence
//    breakdown's ATE.
//  - segment errors binned by the share of their frames carrying the value
//    (quarters: 0-25 %, 25-50 %, 50-75 %, 75-100 %), each bin's t_err and
//    r_err aggregated under the protocol as the leaderboard aggregates them.
// Every cell carries its span or segment count and its frame count.
//
// A frame's value of a tag: the frame's own tag where the run stored frame
// tags for that key (the image-derived tags), else the sequence's tag (a
// dataset label holds for all of its frames); "condition" is derived per
// frame from both (DerivedCondition), giving the paper's Day / Night / Rainy
// / Light columns from frame tags on any dataset.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "benchmark/results_store.h"
#include "loaders/frame_tags.h"
#include "reports/leaderboard.h"

namespace vo::reports {

inline constexpr std::size_t kShareBins = 4;
// "0-25%", "25-50%", "50-75%", "75-100%".
std::string ShareBinLabel(std::size_t bin);
// The bin of a share in [0, 1]: [0, 0.25) -> 0 ... [0.75, 1] -> 3.
std::size_t ShareBin(double share);

// The column of frames without a value for the tag.
inline constexpr const char* kUntaggedFrames = "(untagged)";

struct FrameSpanCell {
  std::optional<double> ate;  // m: the mean of the spans' ATE
  std::size_t spans = 0;
  std::size_t frames = 0;  // scored frames in those spans
};

struct ShareBinCell {
  std::optional<double> t_err;  // %, aggregated under the protocol
  std::optional<double> r_err;  // deg/100 m
  std::size_t segments = 0;
  std::size_t frames = 0;  // distinct frames the bin's segments cover
};

struct FrameBreakdownTable {
  std::string dataset;
  std::string tag;
  std::vector<std::string> values;         // column order (most frames first)
  std::vector<std::size_t> value_frames;   // scored frames carrying each value (most over methods)
  std::vector<std::string> methods;        // rows
  std::vector<bool> privileged;            // per row
  std::vector<std::vector<FrameSpanCell>> spans;                        // [method][value]
  std::vector<std::vector<std::array<ShareBinCell, kShareBins>>> bins;  // [method][value][bin]
  std::vector<std::string> notes;
  // Smallest span ATE of its column among non-privileged rows (bold).
  bool IsBestSpan(std::size_t row, std::size_t column) const;
  // Whether any method has a segment in any share bin of the value (writers
  // leave out the bins of a value without one).
  bool HasSegments(std::size_t column) const;
};

// The value of `tag` at `frame` (above); nullopt when the frame has none.
std::optional<std::string> FrameTagValue(const FrameTags& frame_tags, const nlohmann::json& sequence_tags,
                                         const std::string& tag, std::int64_t frame);

// One table per dataset on which any scored frame carries a value of `tag`.
// Reads every sequence's stored trajectories and frame tags.
std::vector<FrameBreakdownTable> BuildFrameBreakdown(ResultsStore& store, const Leaderboard& leaderboard,
                                                     const std::string& tag);

}  // namespace vo::reports
