#include "reports/failure_localisation.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "reports/condition_breakdown.h"
#include "reports/stored_pair.h"

namespace vo::reports {

std::string SpanTags(const FrameTags& frame_tags, const nlohmann::json& sequence_tags, std::int64_t first_frame,
                     std::int64_t last_frame) {
  std::string out;
  auto add = [&](const std::string& text) { out += (out.empty() ? "" : ", ") + text; };
  for (const auto& [key, runs] : frame_tags.keys) {
    std::map<std::string, std::int64_t> frames;
    std::int64_t total = 0;
    for (const FrameTagRun& r : runs) {
      const std::int64_t lo = std::max(r.first, first_frame), hi = std::min(r.last, last_frame);
      if (lo > hi) continue;
      frames[r.value] += hi - lo + 1;
      total += hi - lo + 1;
    }
    if (total == 0) continue;
    const auto top = std::max_element(frames.begin(), frames.end(),
                                      [](const auto& a, const auto& b) { return a.second < b.second; });
    char share[16];
    std::snprintf(share, sizeof share, "%.0f%%", 100.0 * static_cast<double>(top->second) / static_cast<double>(total));
    add(key + "=" + top->first + " (" + share + ")");
  }
  if (sequence_tags.is_object()) {
    for (const std::string& key : ConditionTagKeys()) {
      if (frame_tags.HasKey(key) || !sequence_tags.contains(key)) continue;
      const nlohmann::json& value = sequence_tags[key];
      add(key + "=" + (value.is_string() ? value.get<std::string>() : value.dump()));
    }
  }
  return out;
}

std::vector<SequenceWorstSpans> CollectWorstSpans(StoredDiagnostics& diagnostics, const Leaderboard& lb) {
  std::vector<SequenceWorstSpans> out;
  for (const std::string& dataset : lb.datasets) {
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, dataset);
      if (row == nullptr) continue;
      for (const SequenceRow& s : row->per_sequence) {
        if (s.record.status != SequenceStatus::kOk) continue;
        const SequenceDiagnostics* d = diagnostics.Find(s.run_id, s.record.sequence_id);
        if (d == nullptr || d->worst_spans.empty()) continue;
        SequenceWorstSpans w{dataset, method, s.record.sequence_id, s.run_id, d->worst_spans, {}};
        for (const WorstSpan& span : w.spans) {
          w.span_tags.push_back(SpanTags(d->frame_tags, s.record.tags, span.first_frame, span.last_frame));
        }
        out.push_back(std::move(w));
      }
    }
  }
  return out;
}

std::vector<SequenceTimeline> BuildTimelines(ResultsStore& store, const Leaderboard& lb, const std::string& dataset,
                                             const std::vector<std::string>& sequences,
                                             std::vector<std::string>& notes) {
  StoredDiagnostics diagnostics(store, true);
  std::vector<SequenceTimeline> out;
  std::size_t without_pair = 0;
  for (const std::string& id : sequences) {
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, dataset);
      if (row == nullptr) continue;
      for (const SequenceRow& s : row->per_sequence) {
        if (s.record.sequence_id != id || s.record.status != SequenceStatus::kOk) continue;
        const std::optional<StoredPair> p = LoadStoredPair(store, s, *lb.protocol);
        if (!p) {
          ++without_pair;
          continue;
        }
        SequenceTimeline t;
        t.dataset = dataset;
        t.method = method;
        t.sequence = id;
        t.run_id = s.run_id;
        t.row_frames = p->row_frames;
        t.growth = ComputeErrorGrowth(p->prepared.gt, p->prepared.est);
        if (const SequenceDiagnostics* d = diagnostics.Find(s.run_id, id)) {
          t.frame_tags = d->frame_tags;
          t.worst_spans = d->worst_spans;
          t.thumbnails = d->thumbnails;
        } else {
          // Stored before diagnostics were: the same spans, without thumbnails.
          for (const ErrorSpan& e : WorstSpans(p->prepared.gt, t.growth, kWorstSpansKept)) {
            t.worst_spans.push_back({t.row_frames[e.first], t.row_frames[e.last], t.row_frames[e.peak], e.rate, e.path_m});
          }
        }
        for (const WorstSpan& w : t.worst_spans) {
          t.span_tags.push_back(SpanTags(t.frame_tags, s.record.tags, w.first_frame, w.last_frame));
        }
        out.push_back(std::move(t));
      }
    }
  }
  if (without_pair > 0) {
    notes.push_back(DatasetTitle(dataset) + ": " + std::to_string(without_pair) +
                    " sequence(s) without stored trajectories have no error timeline");
  }
  return out;
}

}  // namespace vo::reports
