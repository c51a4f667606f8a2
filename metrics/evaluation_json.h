#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics/protocol.h"

namespace vo {

// Machine-readable results. Units: t_err %, r_err deg/100 m, ATE m, s_err
// unitless; an undefined value is null, never 0.
nlohmann::json ToJson(const SequenceEvaluation& evaluation, bool with_segments);
nlohmann::json ToJson(const DatasetEvaluation& evaluation);
nlohmann::json ToJson(const Protocol& protocol);

// One segment error as a row of SegmentErrorColumns(): first, last, length_m,
// t_err_m_per_m, r_err_rad_per_m, speed_mps (the devkit's raw units).
const std::vector<std::string>& SegmentErrorColumns();
nlohmann::json SegmentRow(const SegmentError& segment);

// Every metric of `scores` as a key of `j` (MetricDefinition::name).
void AddScores(nlohmann::json& j, const Scores& scores);

// An optional number as JSON: null when undefined. A non-finite value is a
// bug upstream (scores are checked by EvaluateSequence): std::logic_error.
nlohmann::json OptionalNumber(const std::optional<double>& value);
// {"rmse","mean","median","std","min","max","sse","count"}; every statistic
// null when the series is empty (count 0).
nlohmann::json ToJson(const Statistics& statistics);
nlohmann::json ToJson(const ApeResult& ape);  // {"trans": S, "rot": S}
// {"delta","unit","pairs","pairs_from","tolerance"}
nlohmann::json ToJson(const RpeOptions& options);
// {"delta","unit","pairs","pairs_from","tolerance","trans": S,"rot": S}
nlohmann::json ToJson(const RpeResult& rpe);

// The inverses of the three above, for stored results; throw InputError
// naming `where` and the field on anything else.
Statistics StatisticsFromJson(const nlohmann::json& j, const std::string& where);
ApeResult ApeFromJson(const nlohmann::json& j, const std::string& where);
RpeResult RpeFromJson(const nlohmann::json& j, const std::string& where);

// j.dump(indent), after checking that no number in it is inf or nan: the
// JSON writer would print those as null, which reads as "undefined". Every
// JSON document vo-bench prints or writes goes through here. Throws
// std::logic_error naming the key path of the first bad number.
std::string DumpFiniteJson(const nlohmann::json& j, int indent);

}  // namespace vo
