#include "metrics/protocol.h"

#include <numbers>

#include "util/did_you_mean.h"
#include "util/finite_number.h"
#include "util/input_error.h"

namespace vo {

double ToPercent(double meters_per_meter) { return meters_per_meter * 100.0; }
double ToDegPer100m(double radians_per_meter) { return radians_per_meter * 180.0 / std::numbers::pi * 100.0; }

const Protocol& ZeroVoProtocol() {
  static const Protocol protocol = [] {
    Protocol p;
    p.name = "zerovo";
    p.version = 1;
    p.description =
        "ZeroVO (CVPR 2025) evaluation: KITTI segments 100..800 m every 10th frame on GT path length; per-sequence "
        "means; dataset = mean over sequences, sequences without a segment left out of t_err/r_err only; s_err as the "
        "reference code (eps 1e-4, steps <= 0.01 m skipped)";
    p.aggregation = Aggregation::kPerSequenceMean;
    p.s_err_form = ScaleErrorForm::kReference;
    return p;
  }();
  return protocol;
}

const Protocol& KittiProtocol() {
  static const Protocol protocol = [] {
    Protocol p;
    p.name = "kitti";
    p.version = 1;
    p.description =
        "KITTI odometry devkit: segments 100..800 m every 10th frame on GT path length (end = first frame strictly "
        "beyond); headline t_err/r_err = mean over all segments of all sequences pooled; computed in double precision";
    p.aggregation = Aggregation::kPooledSegments;
    p.s_err_form = ScaleErrorForm::kReference;
    return p;
  }();
  return protocol;
}

const Protocol& EvoProtocol() {
  static const Protocol protocol = [] {
    Protocol p;
    p.name = "evo";
    p.version = 1;
    p.description =
        "evo (MichaelGrupp/evo) conventions for APE/RPE: trajectories as read (no re-basing), poses inverted with R^T, "
        "rotation angles as the norm of the SO(3) log (quaternion), RPE pairs from the estimate (1 frame, consecutive "
        "unless asked otherwise); t_err/r_err are still the devkit's segments, averaged per sequence";
    p.aggregation = Aggregation::kPerSequenceMean;
    p.s_err_form = ScaleErrorForm::kReference;
    p.rebase = Rebase::kNone;
    p.pose_inverse = PoseInverse::kTranspose;
    p.rotation_angle = RotationAngleMethod::kQuaternion;
    p.rpe.pairs_from = RpePairsFrom::kEstimate;
    return p;
  }();
  return protocol;
}

std::string ToString(Rebase rebase) { return rebase == Rebase::kFirstFrame ? "first-frame" : "none"; }

const std::vector<const Protocol*>& Protocols() {
  static const std::vector<const Protocol*> all = {&ZeroVoProtocol(), &KittiProtocol(), &EvoProtocol()};
  return all;
}

std::vector<std::string> ProtocolNames() {
  std::vector<std::string> names;
  for (const Protocol* p : Protocols()) names.push_back(p->name);
  return names;
}

const Protocol* FindProtocol(const std::string& name) {
  for (const Protocol* p : Protocols()) {
    if (CanonicalName(name) == p->name || CanonicalName(name) == p->Id()) return p;
  }
  return nullptr;
}

namespace {

// The finite-number rule on the inputs of every score: whatever the source
// (a file reader that checked already, a loader, a method's answers chained
// into a trajectory), a position beyond the physical bound is refused here,
// before squares and alignment products overflow.
void CheckPositionsWithinBound(const Trajectory& trajectory, const std::string& sequence, const char* which) {
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Rigid3d& pose = trajectory.poses[i];
    for (int k = 0; k < 3; ++k) {
      if (IsFiniteWithin(pose.translation[k], kMaxAbsPositionM)) continue;  // the words only on failure
      throw InputError(sequence + ": " + which + " pose " + std::to_string(i) + ", position " + "xyz"[k] + ": " +
                       PositionViolation(pose.translation[k]));
    }
    if (!pose.rotation.allFinite()) {
      throw InputError(sequence + ": " + which + " pose " + std::to_string(i) + ": rotation is not finite");
    }
  }
}

// Every score is finite and possible, or the sequence has no score: the
// reason then says which metric and why, and nothing reaches a table or a
// store as inf or as a silent null.
void CheckScores(const Scores& scores, const std::string& sequence, Alignment alignment) {
  for (const MetricDefinition& m : MetricDefinitions()) {
    const std::optional<double>& value = scores.*(m.field);
    if (!value) continue;
    const std::string why = MetricRangeViolation(m, *value);
    if (!why.empty()) {
      throw InputError(sequence + ": " + why + " (alignment " + ToString(alignment) +
                       "); the score is undefined for this input");
    }
  }
}

}  // namespace

AlignmentResult RebaseAndAlign(Trajectory& gt, Trajectory& est, const Protocol& protocol,
                               const AlignmentOptions& alignment) {
  if (protocol.rebase == Rebase::kFirstFrame) {
    RebaseOnFirstFrameInPlace(gt, protocol.pose_inverse);
    RebaseOnFirstFrameInPlace(est, protocol.pose_inverse);
  }
  AlignmentOptions options = alignment;
  options.inverse = protocol.pose_inverse;
  return AlignEstimate(gt, est, options);
}

void SetSegmentScores(const std::vector<SegmentError>& segments, Scores& scores) {
  scores.t_err.reset();
  scores.r_err.reset();
  if (segments.empty()) return;
  double t = 0, r = 0;
  for (const SegmentError& s : segments) {
    t += s.t_err;
    r += s.r_err;
  }
  scores.t_err = ToPercent(t / static_cast<double>(segments.size()));
  scores.r_err = ToDegPer100m(r / static_cast<double>(segments.size()));
}

PreparedPair PrepareForScoring(Trajectory gt, Trajectory est, const Protocol& protocol,
                               const AlignmentOptions& alignment, const std::string& sequence) {
  if (gt.size() != est.size()) {
    throw InputError(sequence + ": GT has " + std::to_string(gt.size()) + " poses, the estimate " +
                     std::to_string(est.size()) + "; expected one estimated pose per GT pose");
  }
  if (gt.size() < 2) {
    throw InputError(sequence + ": " + std::to_string(gt.size()) + " pose(s); a sequence needs at least 2");
  }
  CheckPositionsWithinBound(gt, sequence, "GT");
  CheckPositionsWithinBound(est, sequence, "the estimate");
  PreparedPair pair;
  pair.alignment = RebaseAndAlign(gt, est, protocol, alignment);
  pair.gt = std::move(gt);
  pair.est = std::move(est);
  return pair;
}

SequenceEvaluation EvaluateSequence(Trajectory gt, Trajectory est, const Protocol& protocol, Alignment alignment,
                                    const std::string& sequence) {
  EvaluationOptions options;
  options.alignment.mode = alignment;
  return EvaluateSequence(std::move(gt), std::move(est), protocol, options, sequence);
}

SequenceEvaluation EvaluateSequence(Trajectory gt_in, Trajectory est_in, const Protocol& protocol,
                                    const EvaluationOptions& options, const std::string& sequence,
                                    ErrorSeries* series) {
  PreparedPair pair = PrepareForScoring(std::move(gt_in), std::move(est_in), protocol, options.alignment, sequence);
  Trajectory& gt = pair.gt;
  Trajectory& est = pair.est;
  const AlignmentResult& aligned = pair.alignment;
  const AlignmentOptions& alignment = options.alignment;

  SequenceEvaluation out;
  out.sequence = sequence;
  out.protocol = protocol.Id();
  out.alignment = alignment.mode;
  out.privileged = aligned.privileged;
  out.alignment_transform = aligned.transform;
  out.alignment_frames = aligned.frames_used;
  out.alignment_origin = aligned.origin;
  out.frames = gt.size();
  const std::vector<double> distances = PathDistances(gt);
  out.gt_path_length_m = distances.back();

  out.segment_errors = ComputeSegmentErrors(gt, est, distances, protocol.segments);
  out.segments = out.segment_errors.size();
  SetSegmentScores(out.segment_errors, out.scores);
  out.per_length = ErrorsPerLength(out.segment_errors, protocol.segments);
  out.ape = AbsolutePoseError(gt, est, protocol.pose_inverse, protocol.rotation_angle,
                              series != nullptr ? &series->ape : nullptr);
  out.scores.ate = out.ape.translation_m.rmse;
  // Per-frame scale makes every step length equal to GT by construction: a
  // scale error would be 0 and say nothing (the paper prints "-" there).
  if (alignment.mode != Alignment::kPerFrameScale) {
    const ScaleErrors scale_errors = ComputeScaleErrors(gt, est, protocol.s_err);
    out.scores.s_err_printed = scale_errors.printed;
    out.scores.s_err = protocol.s_err_form == ScaleErrorForm::kReference
                           ? std::optional<double>(scale_errors.reference)
                           : scale_errors.printed;
  }
  out.rpe = RelativePoseError(gt, est, options.rpe.value_or(protocol.rpe), protocol.pose_inverse,
                              protocol.rotation_angle, series != nullptr ? &series->rpe : nullptr);
  out.scores.ape_rot = OptionalRmse(out.ape.rotation_deg);
  out.scores.rpe_trans = OptionalRmse(out.rpe.translation_m);
  out.scores.rpe_rot = OptionalRmse(out.rpe.rotation_deg);
  CheckScores(out.scores, sequence, alignment.mode);
  if (series != nullptr) {
    // Last use of both: moved, not copied (a million poses are 96 MB each).
    series->gt = std::move(gt);
    series->estimate = std::move(est);
  }
  return out;
}

DatasetEvaluation AggregateDataset(const std::vector<SequenceEvaluation>& sequences, const Protocol& protocol) {
  DatasetEvaluation out;
  out.protocol = protocol.Id();
  out.aggregation = protocol.aggregation;
  out.sequences = sequences.size();
  if (sequences.empty()) return out;
  out.alignment = sequences.front().alignment;
  for (const SequenceEvaluation& s : sequences) {
    if (s.alignment != out.alignment) {
      throw InputError("dataset aggregate: sequences were aligned differently (" + ToString(out.alignment) + " vs " +
                       ToString(s.alignment) + " on " + s.sequence + ")");
    }
    out.privileged = out.privileged || s.privileged;
    out.frames += s.frames;
    out.segments += s.segments;
    if (s.segments > 0) ++out.sequences_with_segments;
  }

  auto mean_of = [&](auto field) -> std::optional<double> {
    double sum = 0;
    std::size_t n = 0;
    for (const SequenceEvaluation& s : sequences) {
      if (const std::optional<double> v = field(s)) {
        sum += *v;
        ++n;
      }
    }
    if (n == 0) return std::nullopt;
    return sum / static_cast<double>(n);
  };
  out.scores.ate = mean_of([](const SequenceEvaluation& s) { return s.scores.ate; });
  out.scores.s_err = mean_of([](const SequenceEvaluation& s) { return s.scores.s_err; });
  out.scores.s_err_printed = mean_of([](const SequenceEvaluation& s) { return s.scores.s_err_printed; });
  out.scores.ape_rot = mean_of([](const SequenceEvaluation& s) { return s.scores.ape_rot; });
  out.scores.rpe_trans = mean_of([](const SequenceEvaluation& s) { return s.scores.rpe_trans; });
  out.scores.rpe_rot = mean_of([](const SequenceEvaluation& s) { return s.scores.rpe_rot; });

  if (protocol.aggregation == Aggregation::kPerSequenceMean) {
    out.scores.t_err = mean_of([](const SequenceEvaluation& s) { return s.scores.t_err; });
    out.scores.r_err = mean_of([](const SequenceEvaluation& s) { return s.scores.r_err; });
  } else if (out.segments > 0) {
    double t = 0, r = 0;
    for (const SequenceEvaluation& s : sequences) {
      for (const SegmentError& e : s.segment_errors) {
        t += e.t_err;
        r += e.r_err;
      }
    }
    out.scores.t_err = ToPercent(t / static_cast<double>(out.segments));
    out.scores.r_err = ToDegPer100m(r / static_cast<double>(out.segments));
  }
  return out;
}

}  // namespace vo
