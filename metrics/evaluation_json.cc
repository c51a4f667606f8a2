#include "metrics/evaluation_json.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

#include "util/input_error.h"

namespace vo {
namespace {

// nlohmann writes a non-finite double as null, which would make a broken
// number look undefined; every number here is finite by construction, so a
// non-finite one is a bug and stops the output.
nlohmann::json Finite(double value) {
  if (!std::isfinite(value)) throw std::logic_error("non-finite number in the evaluation output");
  return value;
}

const char* ToString(Aggregation aggregation) {
  return aggregation == Aggregation::kPerSequenceMean ? "per_sequence_mean" : "pooled_segments";
}

}  // namespace

void AddScores(nlohmann::json& j, const Scores& scores) {
  for (const MetricDefinition& m : MetricDefinitions()) j[std::string(m.name)] = OptionalNumber(scores.*(m.field));
}

nlohmann::json ToJson(const RpeOptions& o) {
  return {{"delta", Finite(o.delta)},
          {"unit", ToString(o.unit)},
          {"pairs", ToString(o.pairs)},
          {"pairs_from", ToString(o.pairs_from)},
          {"tolerance", Finite(o.tolerance)}};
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
  nlohmann::json j = ToJson(rpe.options);
  j["trans"] = ToJson(rpe.translation_m);
  j["rot"] = ToJson(rpe.rotation_deg);
  return j;
}

Statistics StatisticsFromJson(const nlohmann::json& j, const std::string& where) {
  // A count parsed from text is unsigned; one built in code may be a signed
  // integer: either, if not negative.
  if (!j.is_object() || !j.contains("count") || !j["count"].is_number_integer() || j["count"].get<std::int64_t>() < 0) {
    throw InputError(where + ": found " + j.dump() + "; expected statistics with a count");
  }
  Statistics s;
  s.count = j["count"].get<std::size_t>();
  if (s.count == 0) return s;
  const std::pair<const char*, double Statistics::*> fields[] = {
      {"rmse", &Statistics::rmse}, {"mean", &Statistics::mean}, {"median", &Statistics::median},
      {"std", &Statistics::std},   {"min", &Statistics::min},   {"max", &Statistics::max},
      {"sse", &Statistics::sse}};
  for (const auto& [name, field] : fields) {
    if (!j.contains(name) || !j[name].is_number()) {
      throw InputError(where + "." + name + ": missing or not a number; expected one for a series of " +
                       std::to_string(s.count));
    }
    // Every statistic of an error series is a finite number >= 0 (the
    // finite-number rule: a stored 1e400 parses as inf).
    s.*field = j[name].get<double>();
    if (!std::isfinite(s.*field) || s.*field < 0.0) {
      throw InputError(where + "." + name + ": found " + j[name].dump() + "; expected a finite number >= 0");
    }
  }
  return s;
}

ApeResult ApeFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("trans") || !j.contains("rot")) {
    throw InputError(where + ": expected {\"trans\": ..., \"rot\": ...}");
  }
  return {StatisticsFromJson(j["trans"], where + ".trans"), StatisticsFromJson(j["rot"], where + ".rot")};
}

RpeResult RpeFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("trans") || !j.contains("rot")) {
    throw InputError(where + ": expected {\"delta\", \"unit\", ..., \"trans\", \"rot\"}");
  }
  RpeResult r;
  const auto text = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_string()) throw InputError(where + "." + key + ": missing or not a string");
    return j[key].get<std::string>();
  };
  const auto number = [&](const char* key) {
    if (!j.contains(key) || !j[key].is_number() || !std::isfinite(j[key].get<double>())) {
      throw InputError(where + "." + key + ": missing or not a finite number");
    }
    return j[key].get<double>();
  };
  const std::optional<RpeUnit> unit = ParseRpeUnit(text("unit"));
  const std::optional<RpePairs> pairs = ParseRpePairs(text("pairs"));
  const std::optional<RpePairsFrom> from = ParseRpePairsFrom(text("pairs_from"));
  if (!unit || !pairs || !from) throw InputError(where + ": unknown unit, pairs or pairs_from");
  r.options.delta = number("delta");
  r.options.tolerance = number("tolerance");
  r.options.unit = *unit;
  r.options.pairs = *pairs;
  r.options.pairs_from = *from;
  r.translation_m = StatisticsFromJson(j["trans"], where + ".trans");
  r.rotation_deg = StatisticsFromJson(j["rot"], where + ".rot");
  return r;
}

namespace {

void CheckFiniteNumbers(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) {
      throw std::logic_error("non-finite number at " + (path.empty() ? std::string("the top level") : path) +
                             " of a JSON document; it would print as null");
    }
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items()) CheckFiniteNumbers(value, path + "." + key);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) CheckFiniteNumbers(j[i], path + "[" + std::to_string(i) + "]");
  }
}

}  // namespace

std::string DumpFiniteJson(const nlohmann::json& j, int indent) {
  CheckFiniteNumbers(j, "");
  // ASCII only: a C1 control or DEL in a dataset string reaches a terminal as
  // \u0080..\u009f, not as bytes it would act on; bytes that are not UTF-8
  // become U+FFFD instead of an exception.
  return j.dump(indent, ' ', /*ensure_ascii=*/true, nlohmann::json::error_handler_t::replace);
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
          {"s_err_min_step_m", p.s_err.min_step_m},
          {"rebase", ToString(p.rebase)},
          {"pose_inverse", ToString(p.pose_inverse)},
          {"rotation_angle", ToString(p.rotation_angle)},
          {"rpe", ToJson(p.rpe)}};
}

}  // namespace vo
