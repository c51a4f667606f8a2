#pragma once

#include <optional>
#include <string>
#include <vector>

#include "benchmark/results_store.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_pairing.h"
#include "reports/leaderboard.h"

namespace vo::reports {

// A stored ok sequence as its run scored it: GT and estimate paired as the
// runner pairs them (PairForScoring), the pair re-based and aligned with the
// run's alignment (PrepareForScoring), and the frame index of every row.
struct StoredPair {
  TrajectoryPair pair;
  PreparedPair prepared;
  Alignment alignment = Alignment::kNone;
  std::vector<std::int64_t> row_frames;
};

// nullopt, with `why` set, when the run stored no trajectories (imported
// results) or they no longer pair or align.
std::optional<StoredPair> LoadStoredPair(ResultsStore& store, const SequenceRow& row, std::string* why = nullptr);

}  // namespace vo::reports
