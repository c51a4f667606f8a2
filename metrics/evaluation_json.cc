#include "metrics/evaluation_json.h"

#include <cmath>
#include <stdexcept>

namespace vo {
namespace {

// nlohmann writes a non-finite double as null, which would make a broken
// number look undefined; every number here is finite by construction, so a
// non-finite one is a bug and stops the output.
nlohmann::json Finite(double value) {
  if (!std::isfinite(value)) throw std::logic_error("non-finite number in the evaluation output");
  return value;
}

nlohmann::json RpeOptionsJson(const RpeOptions& o) {
  return {{"delta", Finite(o.delta)},
          {"unit", ToString(o.unit)},
          {"pairs", ToString(o.pairs)},
          {"pairs_from", ToString(o.pairs_from)},
          {"tolerance", Finite(o.tolerance)}};
}

const char* ToString(Aggregation aggregation) {
  return aggregation == Aggregation::kPerSequenceMean ? "per_sequence_mean" : "pooled_segments";
}

}  // namespace

void AddScores(nlohmann::json& j, const Scores& scores) {
  for (const MetricDefinition& m : MetricDefinitions()) j[std::string(m.name)] = OptionalNumber(scores.*(m.field));
}

nlohmann::json OptionalNumber(const std::optional<double>& value) {
  if (!value) return nullptr;
  return Finite(*value);
}

nlohmann::json ToJson(const Statistics& s) {
  auto field = [&](double v) { return s.defined() ? Finite(v) : nlohmann::json(nullptr); };
  return {{"rmse", field(s.rmse)}, {"mean", field(s.mean)}, {"median", field(s.median)}, {"std", field(s.std)},
          {"min", field(s.min)},   {"max", field(s.max)},   {"sse", field(s.sse)},       {"count", s.count}};
}

nlohmann::json ToJson(const ApeResult& ape) {
  return {{"trans", ToJson(ape.translation_m)}, {"rot", ToJson(ape.rotation_deg)}};
}

nlohmann::json ToJson(const RpeResult& rpe) {
  nlohmann::json j = RpeOptionsJson(rpe.options);
  j["trans"] = ToJson(rpe.translation_m);
  j["rot"] = ToJson(rpe.rotation_deg);
  return j;
}

nlohmann::json ToJson(const SequenceEvaluation& e, bool with_segments) {
  nlohmann::json j = {
      {"sequence", e.sequence},
      {"protocol", e.protocol},
      {"alignment", ToString(e.alignment)},
      {"privileged", e.privileged},
      {"frames", e.frames},
      {"segments", e.segments},
      {"gt_path_length_m", Finite(e.gt_path_length_m)},
      {"ape", ToJson(e.ape)},
      {"rpe", ToJson(e.rpe)},
      {"alignment_frames", e.alignment_frames},
      {"alignment_origin", e.alignment_origin},
  };
  AddScores(j, e.scores);
  if ((e.alignment != Alignment::kNone && e.alignment != Alignment::kPerFrameScale) || e.alignment_origin) {
    const Eigen::Matrix3d& r = e.alignment_transform.rotation;
    j["alignment_transform"] = {
        {"scale", e.alignment_transform.scale},
        {"rotation", {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)}},
        {"translation",
         {e.alignment_transform.translation.x(), e.alignment_transform.translation.y(),
          e.alignment_transform.translation.z()}}};
  }
  nlohmann::json per_length = nlohmann::json::array();
  for (const LengthErrors& l : e.per_length) {
    per_length.push_back({{"length_m", l.length_m},
                          {"segments", l.segments},
                          {"t_err", l.segments ? nlohmann::json(ToPercent(l.t_err)) : nlohmann::json(nullptr)},
                          {"r_err", l.segments ? nlohmann::json(ToDegPer100m(l.r_err)) : nlohmann::json(nullptr)}});
  }
  j["per_length"] = per_length;
  if (with_segments) {
    nlohmann::json segments = nlohmann::json::array();
    for (const SegmentError& s : e.segment_errors) {
      // Raw devkit units here (m/m, rad/m), as the devkit's errors/NN.txt.
      segments.push_back({s.first, s.last, s.length_m, s.t_err, s.r_err, s.speed_mps});
    }
    j["segment_errors"] = {{"columns", {"first", "last", "length_m", "t_err_m_per_m", "r_err_rad_per_m", "speed_mps"}},
                           {"rows", segments}};
  }
  return j;
}

nlohmann::json ToJson(const DatasetEvaluation& d) {
  nlohmann::json j = {{"protocol", d.protocol},
          {"aggregation", ToString(d.aggregation)},
          {"alignment", ToString(d.alignment)},
          {"privileged", d.privileged},
          {"sequences", d.sequences},
          {"sequences_with_segments", d.sequences_with_segments},
          {"frames", d.frames},
          {"segments", d.segments}};
  AddScores(j, d.scores);
  return j;
}

nlohmann::json ToJson(const Protocol& p) {
  return {{"id", p.Id()},
          {"name", p.name},
          {"version", p.version},
          {"description", p.description},
          {"segment_lengths_m", p.segments.lengths_m},
          {"segment_step", p.segments.step},
          {"aggregation", ToString(p.aggregation)},
          {"s_err_form", p.s_err_form == ScaleErrorForm::kReference ? "reference" : "printed"},
          {"s_err_eps", p.s_err.eps},
          {"s_err_min_step_m", p.s_err.min_step_m},
          {"rebase", ToString(p.rebase)},
          {"pose_inverse", ToString(p.pose_inverse)},
          {"rotation_angle", ToString(p.rotation_angle)},
          {"rpe", RpeOptionsJson(p.rpe)}};
}

}  // namespace vo
