#pragma once

// Failure localisation in reports (docs/conditions.md, "Failure
// localisation"): for a sequence, the error growth along it (the local
// t_err, metrics/error_growth.h), the frame tags beside it and the worst
// spans, with the tags they were driven under and the thumbnails the run
// stored of them.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "benchmark/results_store.h"
#include "benchmark/sequence_diagnostics.h"
#include "metrics/error_growth.h"
#include "reports/leaderboard.h"

namespace vo::reports {

struct SequenceTimeline {
  std::string dataset;
  std::string method;
  std::string sequence;
  std::int64_t run_id = 0;
  std::vector<std::int64_t> row_frames;  // frame index of every scored row
  ErrorGrowth growth;                    // per row
  FrameTags frame_tags;
  std::vector<WorstSpan> worst_spans;    // as stored, else from `growth`
  std::vector<std::string> span_tags;    // per worst span: "glare=yes (80%), time_of_day=day (100%)"
  std::vector<SpanThumbnail> thumbnails;
};

// The tags a span was driven under: per frame key, the most frequent value
// over the span's frames and its share; then the sequence's condition tags
// (ConditionTagKeys) of other keys.
std::string SpanTags(const FrameTags& frame_tags, const nlohmann::json& sequence_tags, std::int64_t first_frame,
                     std::int64_t last_frame);

// The worst spans a sequence's run stored, with their tags.
struct SequenceWorstSpans {
  std::string dataset;
  std::string method;
  std::string sequence;
  std::int64_t run_id = 0;
  std::vector<WorstSpan> spans;
  std::vector<std::string> span_tags;  // per span (SpanTags)
};
class StoredDiagnostics;
// Every scored sequence with stored worst spans, in leaderboard order
// (dataset, method, sequence); no trajectory is read.
std::vector<SequenceWorstSpans> CollectWorstSpans(StoredDiagnostics& diagnostics, const Leaderboard& leaderboard);

// Timelines for the sequences `sequences_of(dataset)` names, every method
// with a stored pair for them, in leaderboard order. `notes` gets what was
// left out.
std::vector<SequenceTimeline> BuildTimelines(ResultsStore& store, const Leaderboard& leaderboard,
                                             const std::string& dataset, const std::vector<std::string>& sequences,
                                             std::vector<std::string>& notes);

}  // namespace vo::reports
