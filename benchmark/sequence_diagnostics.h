#pragma once

// What a run keeps of a sequence beyond its scores, so that reports can say
// under which conditions and why a method failed without the dataset at
// hand (docs/conditions.md: "Frame-level breakdowns", "Drift attribution",
// "Failure localisation"):
//  - the frame tags (image-derived tags per frame, as runs of frames);
//  - the drift attribution of its ATE and t_err (metrics/drift_attribution.h);
//  - where its error grew fastest (metrics/error_growth.h): the worst spans,
//    in frame indices, with a small thumbnail of each span's peak frame
//    (images are read once, by the run, which has the dataset).
// Also the scored pair of a stored sequence as the runner paired it, which
// frame-level breakdowns and timelines need.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders/frame_tags.h"
#include "loaders/sequence.h"
#include "metrics/drift_attribution.h"
#include "metrics/error_growth.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_pairing.h"

namespace vo {

// One worst span in the dataset's frame indices (Frame::index).
struct WorstSpan {
  std::int64_t first_frame = 0;
  std::int64_t last_frame = 0;
  std::int64_t peak_frame = 0;
  double rate = 0;    // error growth at the peak, m/m
  double path_m = 0;  // GT path of the span
  bool operator==(const WorstSpan&) const = default;
};

// A JPEG of a span's peak frame, kThumbnailWidth px across.
struct SpanThumbnail {
  std::size_t span = 0;  // index into worst_spans
  std::int64_t frame = 0;
  std::vector<std::uint8_t> jpeg;
  bool operator==(const SpanThumbnail&) const = default;
};

struct SequenceDiagnostics {
  FrameTags frame_tags;
  std::optional<SequenceDriftAttribution> attribution;
  std::vector<WorstSpan> worst_spans;
  std::vector<SpanThumbnail> thumbnails;  // empty when only the JSON was read, or the images could not be
  bool empty() const { return frame_tags.empty() && !attribution && worst_spans.empty() && thumbnails.empty(); }
};

// Spans kept per sequence: the three worst, as a report lists them.
inline constexpr std::size_t kWorstSpansKept = 3;
// 160 px: a tenth of nuScenes' 1600 px, enough to see glare, a drop or night.
inline constexpr int kThumbnailWidth = 160;

nlohmann::json ToJson(const std::vector<WorstSpan>& spans);
// Throws InputError naming `where` and the field.
std::vector<WorstSpan> WorstSpansFromJson(const nlohmann::json& json, const std::string& where);

// How the runner pairs a sequence's GT with an estimate: a backend's
// estimate carries the sequence's frame indices (pairs by frame); a
// prediction file pairs by what it carries: frame ids (13-column KITTI),
// stamps (TUM/EuRoC, on the dataset's clock), or rows. Throws InputError
// when they do not pair.
TrajectoryPair PairForScoring(const Trajectory& gt, const Trajectory& estimate, const std::string& sequence_id);

// The frame index (Frame::index) of every row of `pair`, where `gt` is the
// GT it was paired from (Sequence::GroundTruth(): stamps and frame ids):
// the pair's own frame ids, else its stamps looked up in gt, else gt's rows.
std::vector<std::int64_t> RowFrames(const Trajectory& gt, const TrajectoryPair& pair);

// The attribution and the worst spans of a scored sequence: `pair` as paired
// (PairForScoring), `scored` its evaluation under `protocol` and
// `alignment`, `row_frames` from RowFrames.
SequenceDiagnostics ComputeDiagnostics(const TrajectoryPair& pair, const SequenceEvaluation& scored,
                                       const Protocol& protocol, Alignment alignment,
                                       const std::vector<std::int64_t>& row_frames);

// A thumbnail of each span's peak frame from the sequence's images; a frame
// whose image cannot be read gets none (a thumbnail never costs a score).
std::vector<SpanThumbnail> SpanThumbnails(const Sequence& sequence, const std::vector<WorstSpan>& spans);

}  // namespace vo
