#pragma once

// Drift attribution in reports (docs/conditions.md, "Drift attribution"):
// per dataset and method, what share of the ATE and of the t_err comes from
// the estimate's rotations, step lengths (scale) and headings, from the
// attributions the runs stored, aggregated under the report's protocol.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "benchmark/results_store.h"
#include "metrics/drift_attribution.h"
#include "reports/leaderboard.h"

namespace vo::reports {

struct AttributionRow {
  std::string method;
  bool privileged = false;
  DatasetDriftAttribution dataset;
  std::vector<std::pair<std::string, SequenceDriftAttribution>> sequences;  // in the row's sequence order
  std::size_t without = 0;  // scored sequences stored without an attribution
};

struct AttributionTable {
  std::string dataset;
  std::vector<AttributionRow> rows;  // methods in leaderboard order, only those with an attribution
  std::vector<std::string> notes;
};

class StoredDiagnostics;
// One table per dataset on which any scored sequence has a stored attribution.
std::vector<AttributionTable> BuildAttribution(StoredDiagnostics& diagnostics, const Leaderboard& leaderboard);

}  // namespace vo::reports
