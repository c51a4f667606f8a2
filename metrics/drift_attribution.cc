#include "metrics/drift_attribution.h"

#include "util/input_error.h"

namespace vo {
namespace {

// [R|t]^-1 with the general matrix inverse of R (the devkit's Matrix::inv,
// as segment_errors.cc inverts): P_(i-1) (P_(i-1)^-1 P_i) = P_i to rounding
// for any R, so GT re-chained from its own steps is GT even when its
// rotations were printed to 6 digits; with R^T the chain would drift by
// ~1e-7 per frame.
Rigid3d MatrixInverse(const Rigid3d& pose) {
  Rigid3d inv;
  inv.rotation = pose.rotation.inverse();
  inv.translation = -(inv.rotation * pose.translation);
  return inv;
}

// The Shapley weight of a coalition of `size` parts out of three:
// size! (n - size - 1)! / n!.
constexpr double kShapleyWeight[kDriftParts] = {1.0 / 3.0, 1.0 / 6.0, 1.0 / 3.0};

std::size_t Bits(unsigned mask) {
  std::size_t n = 0;
  for (; mask != 0; mask &= mask - 1) ++n;
  return n;
}

}  // namespace

std::string ToString(DriftPart part) {
  switch (part) {
    case DriftPart::kRotation: return "rotation";
    case DriftPart::kScale: return "scale";
    case DriftPart::kHeading: return "heading";
  }
  return "rotation";
}

Trajectory RecomposeEstimate(const Trajectory& gt, const Trajectory& est, unsigned parts) {
  if (gt.size() != est.size()) {
    throw InputError("drift attribution: GT has " + std::to_string(gt.size()) + " poses, the estimate " +
                     std::to_string(est.size()) + "; expected associated trajectories of equal length");
  }
  Trajectory out;
  out.t_ns = est.t_ns;
  out.frame_ids = est.frame_ids;
  if (est.empty()) return out;
  const bool rotation = (parts & PartBit(DriftPart::kRotation)) != 0;
  const bool length = (parts & PartBit(DriftPart::kScale)) != 0;
  const bool heading = (parts & PartBit(DriftPart::kHeading)) != 0;
  out.poses.reserve(est.size());
  out.poses.push_back(est.poses.front());
  for (std::size_t i = 1; i < est.size(); ++i) {
    const Rigid3d e = MatrixInverse(est.poses[i - 1]) * est.poses[i];
    const Rigid3d g = MatrixInverse(gt.poses[i - 1]) * gt.poses[i];
    Rigid3d step;
    step.rotation = rotation ? g.rotation : e.rotation;
    const double e_length = e.translation.norm();
    const double g_length = g.translation.norm();
    if (length && heading) {
      step.translation = g.translation;
    } else if (length) {
      // No heading to give the corrected length to: the step stays 0.
      step.translation = e_length > 0.0 ? Eigen::Vector3d(e.translation * (g_length / e_length))
                                        : Eigen::Vector3d::Zero();
    } else if (heading) {
      // GT did not move: it has no heading to impose.
      step.translation = g_length > 0.0 ? Eigen::Vector3d(g.translation * (e_length / g_length)) : e.translation;
    } else {
      step.translation = e.translation;
    }
    out.poses.push_back(out.poses.back() * step);
  }
  return out;
}

std::optional<double> DriftAttribution::total() const { return errors[0]; }

DriftAttribution AttributeDrift(const std::array<std::optional<double>, kDriftSubsets>& errors) {
  DriftAttribution out;
  out.errors = errors;
  for (const std::optional<double>& e : errors) {
    if (!e) return out;
  }
  const double total = *errors[0] - *errors[kAllDriftParts];
  for (std::size_t k = 0; k < kDriftParts; ++k) {
    const unsigned bit = 1u << k;
    double phi = 0;
    for (unsigned s = 0; s < kDriftSubsets; ++s) {
      if ((s & bit) != 0) continue;
      phi += kShapleyWeight[Bits(s)] * (*errors[s] - *errors[s | bit]);
    }
    out.contributions[k] = phi;
    if (total > kAttributionFloor) out.shares[k] = phi / total;
  }
  return out;
}

SequenceDriftAttribution AttributeSequenceDrift(const Trajectory& gt, const Trajectory& est, const Protocol& protocol,
                                                Alignment alignment, const std::string& sequence) {
  SequenceDriftAttribution out;
  std::array<std::optional<double>, kDriftSubsets> ate, t_err;
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    // The empty subset is the estimate itself, so that v({}) is the stored
    // score exactly rather than its re-chained copy.
    out.evaluations[s] = s == 0 ? EvaluateSequence(gt, est, protocol, alignment, sequence)
                                : EvaluateSequence(gt, RecomposeEstimate(gt, est, s), protocol, alignment, sequence);
    ate[s] = out.evaluations[s].scores.ate;
    t_err[s] = out.evaluations[s].scores.t_err;
  }
  out.ate = AttributeDrift(ate);
  out.t_err = AttributeDrift(t_err);
  return out;
}

DatasetDriftAttribution AttributeDatasetDrift(const std::vector<const SequenceDriftAttribution*>& sequences,
                                              const Protocol& protocol) {
  DatasetDriftAttribution out;
  out.sequences = sequences.size();
  if (sequences.empty()) return out;
  std::array<std::optional<double>, kDriftSubsets> ate, t_err;
  std::vector<SequenceEvaluation> subset;
  subset.reserve(sequences.size());
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    subset.clear();
    for (const SequenceDriftAttribution* a : sequences) subset.push_back(a->evaluations[s]);
    const DatasetEvaluation d = AggregateDataset(subset, protocol);
    ate[s] = d.scores.ate;
    t_err[s] = d.scores.t_err;
  }
  out.ate = AttributeDrift(ate);
  out.t_err = AttributeDrift(t_err);
  return out;
}

}  // namespace vo
