#pragma once

// Drift attribution: what share of a method's ATE and t_err comes from its
// rotations, from its step lengths (scale) and from the direction of its
// steps (heading). docs/conditions.md, "Drift attribution", gives the
// definitions; in short:
//
// Every relative pose of the estimate, E_(i-1)^-1 E_i, is split into three
// parts: the rotation increment R_i, the step length l_i = |t_i| and the
// heading u_i = t_i / l_i (the direction of travel in the camera frame of
// the step's start). For every subset S of the three parts the estimate is
// recomposed with the parts in S taken from the ground truth's relative
// pose, re-chained, and scored under the protocol with the run's alignment:
// v(S). v({}) is the estimate as scored, v({rotation, scale, heading}) is GT
// re-chained (0 up to rounding). The parts interact (a rotation error turns
// every later step), so single corrections do not add up to the total; the
// attribution is the Shapley value of v: the reduction of the error by
// correcting a part, averaged over the six orders in which the three parts
// can be corrected. The three contributions add up exactly to
// v({}) - v(all), and a share is a contribution over that sum. A share is
// negative when correcting that part makes the error larger (its errors
// cancelled errors of another part).

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/protocol.h"
#include "metrics/trajectory.h"

namespace vo {

enum class DriftPart { kRotation = 0, kScale = 1, kHeading = 2 };
inline constexpr std::size_t kDriftParts = 3;
inline constexpr std::size_t kDriftSubsets = 1u << kDriftParts;  // every subset of the parts, as a bit mask
// "rotation", "scale", "heading": the JSON keys and CSV column stems.
std::string ToString(DriftPart part);
constexpr unsigned PartBit(DriftPart part) { return 1u << static_cast<unsigned>(part); }
inline constexpr unsigned kAllDriftParts = kDriftSubsets - 1;

// The estimate with the parts in `parts` (a mask of PartBit) of every
// relative pose replaced by those of the ground truth, chained from the
// ground truth's first pose when the protocol re-bases on the first frame
// (where it starts then changes no score), from the estimate's first pose
// when it scores poses as read (evo: the initial offset is then nobody's
// part). gt and est are associated (equal lengths). Relative
// poses use the general matrix inverse (as the devkit's segment errors do),
// so that GT re-chained from its own relative poses is GT to rounding even
// when its rotations are orthonormal only to their printed digits. A
// zero-length step has no heading: an estimated step of length 0 stays 0
// when only its length is corrected (as per-frame scale alignment does), and
// a GT step of length 0 leaves the estimate's heading in place.
Trajectory RecomposeEstimate(const Trajectory& gt, const Trajectory& est, unsigned parts,
                             Rebase rebase = Rebase::kFirstFrame);

// Below this an error is rounding, not drift (m for ATE, m/m for t_err):
// chaining 10^6 double-precision poses leaves ~1e-10 of the path length.
inline constexpr double kAttributionFloor = 1e-9;

// The attribution of one error measure.
struct DriftAttribution {
  // errors[S]: the measure with the parts in mask S from GT; nullopt when
  // undefined (t_err of a sequence without a segment).
  std::array<std::optional<double>, kDriftSubsets> errors;
  // Shapley contributions in the measure's unit; they sum to
  // errors[0] - errors[kAllDriftParts]. Undefined with any error undefined.
  std::array<std::optional<double>, kDriftParts> contributions;
  // contributions / (errors[0] - errors[kAllDriftParts]); undefined when that
  // total is at or below kAttributionFloor (nothing to attribute).
  std::array<std::optional<double>, kDriftParts> shares;

  std::optional<double> total() const;  // errors[0]
  std::optional<double> share(DriftPart part) const { return shares[static_cast<std::size_t>(part)]; }
};

// The Shapley decomposition of a measure given its value on every subset.
DriftAttribution AttributeDrift(const std::array<std::optional<double>, kDriftSubsets>& errors);

// What the attribution keeps of one recomposition's evaluation: the two
// measures it decomposes and the segment count (the weight of a sequence in
// the pooled t_err). Units as Scores: ATE m, t_err %.
struct RecomposedScores {
  std::optional<double> ate;
  std::optional<double> t_err;
  std::size_t segments = 0;

  bool operator==(const RecomposedScores&) const = default;
};

// One sequence: the scores of every recomposition (index = mask; [0] is the
// estimate as scored) and the attributions of ATE and t_err.
struct SequenceDriftAttribution {
  std::array<RecomposedScores, kDriftSubsets> subsets;
  DriftAttribution ate;
  DriftAttribution t_err;
};

// Decomposes given scores (read back from the store, say).
SequenceDriftAttribution AttributeFromSubsets(const std::array<RecomposedScores, kDriftSubsets>& subsets);

// Recomposes `est` for every non-empty subset and scores each recomposition
// with EvaluateSequence under `protocol` with `options` (7 evaluations);
// `scored` is the estimate's own evaluation under the same protocol and
// options (subset 0), so that v({}) is the stored score exactly. gt and
// est are associated, as for EvaluateSequence.
SequenceDriftAttribution AttributeSequenceDrift(const Trajectory& gt, const Trajectory& est, const Protocol& protocol,
                                                const EvaluationOptions& options, const SequenceEvaluation& scored);
// The same with only an alignment mode, evaluating the estimate itself too.
SequenceDriftAttribution AttributeSequenceDrift(const Trajectory& gt, const Trajectory& est, const Protocol& protocol,
                                                Alignment alignment, const std::string& sequence = "");

// A dataset: each subset's scores aggregated as the protocol aggregates
// them (AggregateDataset: ATE the mean over sequences; t_err the mean over
// sequences with a segment for zerovo, the mean over all segments pooled for
// kitti, i.e. the sequences' means weighted by their segment counts), then
// decomposed. The Shapley value is linear in v, so under per-sequence means
// the dataset's contributions are the means of the sequences'.
struct DatasetDriftAttribution {
  std::size_t sequences = 0;
  std::array<RecomposedScores, kDriftSubsets> subsets;
  DriftAttribution ate;
  DriftAttribution t_err;
};
DatasetDriftAttribution AttributeDatasetDrift(const std::vector<const SequenceDriftAttribution*>& sequences,
                                              const Protocol& protocol);

// {"rotation": share, ...} objects and the subsets, for JSON writers and the
// store: {"ate": {"total", "contributions": {...}, "shares": {...},
// "errors": {"none", "rotation", "scale", "heading", "rotation+scale", ...}},
// "t_err": {...}, "segments": n}.
std::string SubsetName(unsigned mask);  // "none", "rotation", "rotation+scale", ...
nlohmann::json ToJson(const DriftAttribution& attribution);
nlohmann::json ToJson(const SequenceDriftAttribution& attribution);
nlohmann::json ToJson(const DatasetDriftAttribution& attribution);
// Reads ToJson(SequenceDriftAttribution) back; throws InputError naming
// `where` and the field for anything else.
SequenceDriftAttribution SequenceDriftAttributionFromJson(const nlohmann::json& json, const std::string& where);

}  // namespace vo
