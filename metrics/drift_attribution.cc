#include "metrics/drift_attribution.h"

#include "metrics/pose.h"
#include "metrics/segment_errors.h"
#include "util/input_error.h"

namespace vo {
namespace {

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

Trajectory RecomposeEstimate(const Trajectory& gt, const Trajectory& est, unsigned parts, Rebase rebase) {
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
  // Re-based scoring: from where GT starts. Re-basing makes the start change
  // no score, and the all-GT recomposition is then GT itself to rounding
  // even when the estimate's first pose is orthonormal only to its printed
  // digits (re-basing by its transpose would leave ~1e-7 of the path: 2e-5 m
  // of ATE on ORB-SLAM2's KITTI 00). Scoring as read (evo): from where the
  // estimate starts, so that its initial pose offset is no part's doing; it
  // stays in the all-GT recomposition's error, outside what is attributed.
  out.poses.push_back(rebase == Rebase::kFirstFrame ? gt.poses.front() : est.poses.front());
  for (std::size_t i = 1; i < est.size(); ++i) {
    // The general matrix inverse: P_(i-1) (P_(i-1)^-1 P_i) = P_i to rounding
    // for any R, so GT re-chained from its own steps is GT even when its
    // rotations were printed to 6 digits (with R^T it would drift by ~1e-7
    // per frame).
    const Rigid3d e = RelativePose(est.poses[i - 1], est.poses[i], PoseInverse::kMatrix);
    const Rigid3d g = RelativePose(gt.poses[i - 1], gt.poses[i], PoseInverse::kMatrix);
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

SequenceDriftAttribution AttributeFromSubsets(const std::array<RecomposedScores, kDriftSubsets>& subsets) {
  SequenceDriftAttribution out;
  out.subsets = subsets;
  std::array<std::optional<double>, kDriftSubsets> ate, t_err;
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    ate[s] = subsets[s].ate;
    t_err[s] = subsets[s].t_err;
  }
  out.ate = AttributeDrift(ate);
  out.t_err = AttributeDrift(t_err);
  return out;
}

SequenceDriftAttribution AttributeSequenceDrift(const Trajectory& gt, const Trajectory& est, const Protocol& protocol,
                                                const EvaluationOptions& options, const SequenceEvaluation& scored) {
  std::array<RecomposedScores, kDriftSubsets> subsets;
  subsets[0] = {scored.scores.ate, scored.scores.t_err, scored.segments};
  for (unsigned s = 1; s < kDriftSubsets; ++s) {
    const SequenceEvaluation e =
        EvaluateSequence(gt, RecomposeEstimate(gt, est, s, protocol.rebase), protocol, options, scored.sequence);
    subsets[s] = {e.scores.ate, e.scores.t_err, e.segments};
  }
  return AttributeFromSubsets(subsets);
}

SequenceDriftAttribution AttributeSequenceDrift(const Trajectory& gt, const Trajectory& est, const Protocol& protocol,
                                                Alignment alignment, const std::string& sequence) {
  EvaluationOptions options;
  options.alignment.mode = alignment;
  return AttributeSequenceDrift(gt, est, protocol, options, EvaluateSequence(gt, est, protocol, options, sequence));
}

DatasetDriftAttribution AttributeDatasetDrift(const std::vector<const SequenceDriftAttribution*>& sequences,
                                              const Protocol& protocol) {
  DatasetDriftAttribution out;
  out.sequences = sequences.size();
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    double ate_sum = 0, t_sum = 0, t_weight = 0;
    std::size_t ate_n = 0;
    for (const SequenceDriftAttribution* a : sequences) {
      const RecomposedScores& r = a->subsets[s];
      out.subsets[s].segments += r.segments;
      if (r.ate) {
        ate_sum += *r.ate;
        ++ate_n;
      }
      if (r.t_err && r.segments > 0) {
        // Pooled: the mean over all segments is the sequences' means
        // weighted by their segment counts.
        const double w = protocol.aggregation == Aggregation::kPooledSegments ? static_cast<double>(r.segments) : 1.0;
        t_sum += w * *r.t_err;
        t_weight += w;
      }
    }
    if (ate_n > 0) out.subsets[s].ate = ate_sum / static_cast<double>(ate_n);
    if (t_weight > 0) out.subsets[s].t_err = t_sum / t_weight;
  }
  const SequenceDriftAttribution decomposed = AttributeFromSubsets(out.subsets);
  out.ate = decomposed.ate;
  out.t_err = decomposed.t_err;
  return out;
}

std::string SubsetName(unsigned mask) {
  if (mask == 0) return "none";
  std::string name;
  for (std::size_t k = 0; k < kDriftParts; ++k) {
    if ((mask & (1u << k)) == 0) continue;
    name += (name.empty() ? "" : "+") + ToString(static_cast<DriftPart>(k));
  }
  return name;
}

namespace {

nlohmann::json Number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json SubsetsJson(const std::array<RecomposedScores, kDriftSubsets>& subsets) {
  nlohmann::json j = nlohmann::json::object();
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    j[SubsetName(s)] = {{"ate", Number(subsets[s].ate)}, {"t_err", Number(subsets[s].t_err)},
                        {"segments", subsets[s].segments}};
  }
  return j;
}

std::optional<double> OptionalField(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where + ": no field '" + key + "'; expected a number or null");
  const nlohmann::json& v = j[key];
  if (v.is_null()) return std::nullopt;
  if (!v.is_number()) throw InputError(where + ": field '" + key + "' is " + v.dump() + "; expected a number or null");
  return v.get<double>();
}

}  // namespace

nlohmann::json ToJson(const DriftAttribution& a) {
  nlohmann::json contributions = nlohmann::json::object(), shares = nlohmann::json::object();
  for (std::size_t k = 0; k < kDriftParts; ++k) {
    const std::string part = ToString(static_cast<DriftPart>(k));
    contributions[part] = Number(a.contributions[k]);
    shares[part] = Number(a.shares[k]);
  }
  return {{"total", Number(a.total())}, {"contributions", contributions}, {"shares", shares}};
}

nlohmann::json ToJson(const SequenceDriftAttribution& a) {
  return {{"ate", ToJson(a.ate)}, {"t_err", ToJson(a.t_err)}, {"subsets", SubsetsJson(a.subsets)}};
}

nlohmann::json ToJson(const DatasetDriftAttribution& a) {
  return {{"sequences", a.sequences}, {"ate", ToJson(a.ate)}, {"t_err", ToJson(a.t_err)},
          {"subsets", SubsetsJson(a.subsets)}};
}

SequenceDriftAttribution SequenceDriftAttributionFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("subsets") || !j["subsets"].is_object()) {
    throw InputError(where + ": no 'subsets' object; expected a drift attribution");
  }
  std::array<RecomposedScores, kDriftSubsets> subsets;
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    const std::string name = SubsetName(s);
    const std::string at = where + ": subsets." + name;
    if (!j["subsets"].contains(name)) throw InputError(at + ": missing; expected every subset of the parts");
    const nlohmann::json& e = j["subsets"][name];
    subsets[s].ate = OptionalField(e, "ate", at);
    subsets[s].t_err = OptionalField(e, "t_err", at);
    const std::optional<double> segments = OptionalField(e, "segments", at);
    if (!segments || *segments < 0) throw InputError(at + ": field 'segments' must be a count");
    subsets[s].segments = static_cast<std::size_t>(*segments);
  }
  return AttributeFromSubsets(subsets);
}

}  // namespace vo
