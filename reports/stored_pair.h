#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "benchmark/results_store.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_pairing.h"
#include "reports/leaderboard.h"

namespace vo::reports {

// A stored ok sequence as its run scored it: GT and estimate paired as the
// runner pairs them (PairForScoring), the pair re-based as `protocol` says
// and aligned with the run's alignment (PrepareForScoring), and the frame
// index of every row.
struct StoredPair {
  TrajectoryPair pair;
  PreparedPair prepared;
  Alignment alignment = Alignment::kNone;
  std::vector<std::int64_t> row_frames;
};

// nullopt, with `why` set, when the run stored no trajectories (imported
// results) or they no longer pair or align.
std::optional<StoredPair> LoadStoredPair(ResultsStore& store, const SequenceRow& row, const Protocol& protocol,
                                         std::string* why = nullptr);

// The stored diagnostics of the runs a report reads, each run's read once
// (ResultsStore::DiagnosticsOfRun), with or without thumbnails.
class StoredDiagnostics {
 public:
  StoredDiagnostics(ResultsStore& store, bool with_thumbnails) : store_(store), with_thumbnails_(with_thumbnails) {}
  // nullptr when the sequence was stored without diagnostics.
  const SequenceDiagnostics* Find(std::int64_t run_id, const std::string& sequence_id);

 private:
  ResultsStore& store_;
  bool with_thumbnails_;
  std::map<std::int64_t, std::map<std::string, SequenceDiagnostics>> runs_;
};

}  // namespace vo::reports
