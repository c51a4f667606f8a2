#pragma once

#include <nlohmann/json.hpp>

#include "metrics/protocol.h"

namespace vo {

// Machine-readable results. Units: t_err %, r_err deg/100 m, ATE m, s_err
// unitless; an undefined value is null, never 0.
nlohmann::json ToJson(const SequenceEvaluation& evaluation, bool with_segments);
nlohmann::json ToJson(const DatasetEvaluation& evaluation);
nlohmann::json ToJson(const Protocol& protocol);

// Every metric of `scores` as a key of `j` (MetricDefinition::name).
void AddScores(nlohmann::json& j, const Scores& scores);

// An optional number as JSON: null when undefined.
nlohmann::json OptionalNumber(const std::optional<double>& value);
// {"rmse","mean","median","std","min","max","sse","count"}; every statistic
// null when the series is empty (count 0).
nlohmann::json ToJson(const Statistics& statistics);
nlohmann::json ToJson(const ApeResult& ape);  // {"trans": S, "rot": S}
// {"delta","unit","pairs","pairs_from","tolerance","trans": S,"rot": S}
nlohmann::json ToJson(const RpeResult& rpe);

}  // namespace vo
