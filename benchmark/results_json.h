#pragma once

#include <nlohmann/json.hpp>

#include "benchmark/results_store.h"

namespace vo {

// A stored run and a stored sequence as JSON objects, one key per field of
// RunRecord / SequenceRecord (metrics by MetricDefinition::name, null when
// undefined), for the Python module's `Store.runs()` and `Store.sequences()`.
nlohmann::json ToJson(const RunRecord& run);
nlohmann::json ToJson(const SequenceRecord& sequence);

}  // namespace vo
