#pragma once

#include <optional>
#include <string>
#include <vector>

#include "metrics/alignment.h"
#include "metrics/rpe.h"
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

// What is done to both trajectories before anything else.
enum class Rebase {
  kFirstFrame,  // P_i := P_0^-1 P_i (ZeroVO, kitti-odom-eval); ATE then ignores a constant offset
  kNone,        // as read (evo, the KITTI devkit)
};
std::string ToString(Rebase rebase);  // first-frame, none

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
  Rebase rebase = Rebase::kFirstFrame;
  // The inverse and the angle formula of the re-basing, the RPE and the APE
  // (segment errors always use the devkit's: matrix inverse, trace angle).
  // kitti-odom-eval: matrix + trace; evo: transpose + quaternion. On KITTI 00
  // ORB-SLAM2 (rotations printed to ~7 digits) the mean 1-frame RPE rotation
  // is 0.05896 deg with matrix + trace, 0.05958 with transpose + quaternion,
  // but 0.06702 with transpose + trace (+14 %; docs/metrics.md).
  PoseInverse pose_inverse = PoseInverse::kMatrix;
  RotationAngleMethod rotation_angle = RotationAngleMethod::kTrace;
  // The RPE reported next to the headline metrics, unless the run asks for
  // another (vo-bench eval --rpe-*). The result always carries its options.
  RpeOptions rpe;

  std::string Id() const { return name + "/v" + std::to_string(version); }
};

const Protocol& ZeroVoProtocol();
const Protocol& KittiProtocol();
// evo's conventions, for agreement with evo_ape / evo_rpe: no re-basing, R^T,
// quaternion angles, RPE pairs from the estimate. Segments as the devkit's.
const Protocol& EvoProtocol();
const std::vector<const Protocol*>& Protocols();
// Accepts "zerovo", "zerovo/v1", "kitti"... Returns nullptr when unknown.
const Protocol* FindProtocol(const std::string& name);
// The protocols' names (zerovo, kitti, evo), for messages and suggestions.
std::vector<std::string> ProtocolNames();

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
  // APE after the alignment: translation (m; ate is its rmse) and rotation
  // (deg). RPE with its options. Undefined statistics have count 0.
  ApeResult ape;
  RpeResult rpe;
  Sim3d alignment_transform;
  std::size_t alignment_frames = 0;  // poses the alignment was estimated on (0: none estimated)
  bool alignment_origin = false;     // --align-origin applied
  double gt_path_length_m = 0;
};

// A sequence's t_err (%) and r_err (deg/100 m): the means over its segments;
// both undefined without a segment. EvaluateSequence sets them so; breakdowns
// that score a subset of the segments (frame-level bins) too.
void SetSegmentScores(const std::vector<SegmentError>& segments, Scores& scores);

// How one run scores its sequences beyond the protocol.
struct EvaluationOptions {
  AlignmentOptions alignment;
  // Replaces the protocol's RPE (vo-bench eval --rpe-*).
  std::optional<RpeOptions> rpe;
};

// The first step of EvaluateSequence: both re-based as the protocol says, then
// the estimate aligned onto GT in place with the protocol's pose inverse
// (vobench.align shows it). Throws OptionError when the alignment cannot be
// estimated from the poses given.
AlignmentResult RebaseAndAlign(Trajectory& gt, Trajectory& est, const Protocol& protocol,
                               const AlignmentOptions& alignment);

// The per-frame and per-pair errors a SequenceEvaluation summarises, and the
// trajectories they were measured on (plots, the Python module's arrays).
struct ErrorSeries {
  Trajectory gt;        // as scored: re-based as the protocol says
  Trajectory estimate;  // re-based and aligned
  ApeSeries ape;        // per frame; ATE is the RMSE of ape.translation_m
  RpeSeries rpe;        // per pair of SequenceEvaluation::rpe
};

// The pair as every metric of a sequence sees it: GT and estimate re-based on
// their first frame (as the protocol says), the estimate aligned (with the
// protocol's pose inverse). EvaluateSequence scores exactly this; the drift
// attribution and the error-growth timeline start from it. Taken by value
// (moved in by a caller done with the pair). Throws InputError for pairs of
// different lengths or fewer than 2 poses.
struct PreparedPair {
  Trajectory gt;
  Trajectory est;
  AlignmentResult alignment;
};
PreparedPair PrepareForScoring(Trajectory gt, Trajectory est, const Protocol& protocol,
                               const AlignmentOptions& alignment, const std::string& sequence = "");

// Scores an associated pair (equal lengths, row i of one is frame i of the
// other), prepared by PrepareForScoring. Taken by value: a caller done with
// the pair moves it in and a million-pose pair is not copied.
// Throws InputError for unusable input (fewer than 2 poses, ...). When
// `series` is given it receives the errors behind the statistics and the
// scored trajectories (moved in, not copied).
SequenceEvaluation EvaluateSequence(Trajectory gt, Trajectory est, const Protocol& protocol, Alignment alignment,
                                    const std::string& sequence = "");
SequenceEvaluation EvaluateSequence(Trajectory gt, Trajectory est, const Protocol& protocol,
                                    const EvaluationOptions& options, const std::string& sequence = "",
                                    ErrorSeries* series = nullptr);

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
