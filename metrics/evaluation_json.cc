#include "metrics/evaluation_json.h"

namespace vo {
namespace {

nlohmann::json ToJson(const ErrorStatistics& s) {
  if (s.count == 0) return nullptr;
  return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
          {"std", s.std},     {"min", s.min},   {"max", s.max}};
}

nlohmann::json ToJson(const RpeResult& rpe) {
  return {{"delta", rpe.delta},
          {"delta_unit", ToString(rpe.delta_unit)},
          {"translation_m", ToJson(rpe.translation_m)},
          {"rotation_deg", ToJson(rpe.rotation_deg)}};
}

const char* ToString(Aggregation aggregation) {
  return aggregation == Aggregation::kPerSequenceMean ? "per_sequence_mean" : "pooled_segments";
}

}  // namespace

void AddScores(nlohmann::json& j, const Scores& scores) {
  for (const MetricDefinition& m : MetricDefinitions()) j[std::string(m.name)] = OptionalNumber(scores.*(m.field));
}

const std::vector<std::string>& SegmentErrorColumns() {
  static const std::vector<std::string> columns = {"first",         "last",            "length_m",
                                                   "t_err_m_per_m", "r_err_rad_per_m", "speed_mps"};
  return columns;
}

nlohmann::json SegmentRow(const SegmentError& s) {
  // Raw devkit units here (m/m, rad/m), as the devkit's errors/NN.txt.
  return {s.first, s.last, s.length_m, s.t_err, s.r_err, s.speed_mps};
}

nlohmann::json OptionalNumber(const std::optional<double>& value) {
  if (!value) return nullptr;
  return *value;
}

nlohmann::json ToJson(const SequenceEvaluation& e, bool with_segments) {
  nlohmann::json j = {
      {"sequence", e.sequence},
      {"protocol", e.protocol},
      {"alignment", ToString(e.alignment)},
      {"privileged", e.privileged},
      {"frames", e.frames},
      {"segments", e.segments},
      {"gt_path_length_m", e.gt_path_length_m},
      {"rpe_frames", ToJson(e.rpe_frames)},
      {"rpe_distance", ToJson(e.rpe_distance)},
  };
  AddScores(j, e.scores);
  if (e.alignment != Alignment::kNone && e.alignment != Alignment::kPerFrameScale) {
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
    for (const SegmentError& s : e.segment_errors) segments.push_back(SegmentRow(s));
    j["segment_errors"] = {{"columns", SegmentErrorColumns()}, {"rows", segments}};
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
          {"s_err_min_step_m", p.s_err.min_step_m}};
}

}  // namespace vo
