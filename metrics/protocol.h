#pragma once

#include <optional>
#include <string>
#include <vector>

#include "metrics/alignment.h"
#include "metrics/scores.h"
#include "metrics/segment_errors.h"
#include "metrics/trajectory_errors.h"

namespace vo {

// How per-sequence results become a dataset number.
enum class Aggregation {
  // Mean over sequences; t_err/r_err skip sequences without a segment, ATE
  // and s_err average every sequence (the ZeroVO evaluation).
  kPerSequenceMean,
  // Mean over all segments of all sequences pooled (the KITTI devkit's
  // stats.txt, a micro average).
  kPooledSegments,
};

enum class ScaleErrorForm { kReference, kPrinted };

// A named, versioned evaluation protocol: everything that decides a number.
// Changing any field of a shipped protocol means a new version.
struct Protocol {
  std::string name;
  int version = 1;
  std::string description;
  SegmentOptions segments;
  Aggregation aggregation = Aggregation::kPerSequenceMean;
  ScaleErrorForm s_err_form = ScaleErrorForm::kReference;
  ScaleErrorOptions s_err;
  // Pairs for the RPE reported next to the headline metrics.
  std::size_t rpe_delta_frames = 1;
  double rpe_delta_m = 100.0;

  std::string Id() const { return name + "/v" + std::to_string(version); }
};

const Protocol& ZeroVoProtocol();
const Protocol& KittiProtocol();
const std::vector<const Protocol*>& Protocols();
// Accepts "zerovo", "zerovo/v1", "kitti"... Returns nullptr when unknown.
const Protocol* FindProtocol(const std::string& name);

// Everything measured on one sequence: the headline scores (units as
// papers print them, nullopt = undefined) and what they were computed from.
struct SequenceEvaluation {
  std::string sequence;
  std::string protocol;  // Protocol::Id()
  Alignment alignment = Alignment::kNone;
  bool privileged = false;
  std::size_t frames = 0;
  Scores scores;
  std::size_t segments = 0;
  std::vector<SegmentError> segment_errors;
  std::vector<LengthErrors> per_length;
  RpeResult rpe_frames;
  RpeResult rpe_distance;
  Sim3d alignment_transform;
  double gt_path_length_m = 0;
};

// A sequence's t_err (%) and r_err (deg/100 m): the means over its segments;
// both undefined without a segment. EvaluateSequence sets them so; breakdowns
// that score a subset of the segments (frame-level bins) too.
void SetSegmentScores(const std::vector<SegmentError>& segments, Scores& scores);

// The pair as every metric of a sequence sees it: GT and estimate re-based on
// their first frame, the estimate aligned. EvaluateSequence scores exactly
// this; the drift attribution and the error-growth timeline start from it.
// Throws InputError for pairs of different lengths or fewer than 2 poses.
struct PreparedPair {
  Trajectory gt;
  Trajectory est;
  AlignmentResult alignment;
};
PreparedPair PrepareForScoring(const Trajectory& gt, const Trajectory& est, Alignment alignment,
                               const std::string& sequence = "");

// Scores an associated pair (equal lengths, row i of one is frame i of the
// other). Both are re-based on their first frame here, then aligned
// (PrepareForScoring).
// Throws InputError for unusable input (fewer than 2 poses, ...).
SequenceEvaluation EvaluateSequence(const Trajectory& gt, const Trajectory& est, const Protocol& protocol,
                                    Alignment alignment, const std::string& sequence = "");

struct DatasetEvaluation {
  std::string protocol;
  Aggregation aggregation = Aggregation::kPerSequenceMean;
  Alignment alignment = Alignment::kNone;
  bool privileged = false;
  std::size_t sequences = 0;
  std::size_t sequences_with_segments = 0;
  std::size_t segments = 0;
  std::size_t frames = 0;
  Scores scores;  // s_err_printed is averaged like s_err
};

// Combines per-sequence results under `protocol`'s aggregation. Alignment
// and privilege are those of the sequences (all must agree).
DatasetEvaluation AggregateDataset(const std::vector<SequenceEvaluation>& sequences, const Protocol& protocol);

// Unit conversions from the devkit's m/m and rad/m.
double ToPercent(double meters_per_meter);
double ToDegPer100m(double radians_per_meter);

}  // namespace vo
