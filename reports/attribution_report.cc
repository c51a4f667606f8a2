#include "reports/attribution_report.h"

#include "reports/stored_pair.h"

namespace vo::reports {

std::vector<AttributionTable> BuildAttribution(StoredDiagnostics& diagnostics, const Leaderboard& lb) {
  std::vector<AttributionTable> tables;
  for (const std::string& dataset : lb.datasets) {
    AttributionTable table;
    table.dataset = dataset;
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, dataset);
      if (row == nullptr) continue;
      AttributionRow out;
      out.method = method;
      out.privileged = row->privileged;
      for (const SequenceRow& s : row->per_sequence) {
        if (s.record.status != SequenceStatus::kOk) continue;
        const SequenceDiagnostics* d = diagnostics.Find(s.run_id, s.record.sequence_id);
        if (d == nullptr || !d->attribution) {
          ++out.without;
          continue;
        }
        out.sequences.emplace_back(s.record.sequence_id, *d->attribution);
      }
      if (out.sequences.empty()) continue;
      std::vector<const SequenceDriftAttribution*> parts;
      for (const auto& [id, a] : out.sequences) parts.push_back(&a);
      out.dataset = AttributeDatasetDrift(parts, *lb.protocol);
      if (out.without > 0) {
        table.notes.push_back(method + ": " + std::to_string(out.without) + " of " +
                              std::to_string(out.without + out.sequences.size()) +
                              " scored sequences have no stored attribution (imported, or run by an older "
                              "vo-bench) and are left out of its attribution");
      }
      if (row->alignment == ToString(Alignment::kPerFrameScale)) {
        table.notes.push_back(method + ": scored with per-frame GT scale, so its step lengths are GT's and scale "
                              "gets no share by construction");
      }
      table.rows.push_back(std::move(out));
    }
    if (!table.rows.empty()) tables.push_back(std::move(table));
  }
  return tables;
}

}  // namespace vo::reports
