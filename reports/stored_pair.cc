#include "reports/stored_pair.h"

#include "benchmark/sequence_diagnostics.h"
#include "util/input_error.h"

namespace vo::reports {

std::optional<StoredPair> LoadStoredPair(ResultsStore& store, const SequenceRow& row, const Protocol& protocol,
                                         std::string* why) {
  const std::string& id = row.record.sequence_id;
  const Trajectory gt = store.LoadTrajectory(row.run_id, id, "gt");
  const Trajectory est = store.LoadTrajectory(row.run_id, id, "estimate");
  if (gt.empty() || est.empty()) {
    if (why != nullptr) *why = "no stored trajectories";
    return std::nullopt;
  }
  try {
    StoredPair out;
    out.alignment = ParseAlignment(row.record.alignment).value_or(Alignment::kNone);
    out.pair = PairForScoring(gt, est, id);
    out.prepared = PrepareForScoring(out.pair.gt, out.pair.est, protocol, {.mode = out.alignment}, id);
    out.row_frames = RowFrames(gt, out.pair);
    return out;
  } catch (const InputError& e) {
    if (why != nullptr) *why = e.what();
    return std::nullopt;
  }
}

const SequenceDiagnostics* StoredDiagnostics::Find(std::int64_t run_id, const std::string& sequence_id) {
  auto run = runs_.find(run_id);
  if (run == runs_.end()) run = runs_.emplace(run_id, store_.DiagnosticsOfRun(run_id, with_thumbnails_)).first;
  const auto it = run->second.find(sequence_id);
  return it == run->second.end() ? nullptr : &it->second;
}

}  // namespace vo::reports
