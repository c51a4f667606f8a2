#include "reports/frame_breakdown.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "metrics/frame_spans.h"
#include "reports/condition_breakdown.h"
#include "reports/stored_pair.h"

namespace vo::reports {
namespace {

// What one method's sequences give one value of the tag, before aggregation.
struct ValueParts {
  std::vector<SequenceEvaluation> spans;  // one "sequence" per span: its ATE and frames
  std::size_t span_frames = 0;
  std::array<std::vector<SequenceEvaluation>, kShareBins> bins;  // one per sequence with segments in the bin
  std::array<std::size_t, kShareBins> bin_frames{};
  std::size_t frames = 0;  // scored frames carrying the value
};

// The frames covered by any of `segments` (rows of a pair of `rows` rows).
std::size_t CoveredRows(const std::vector<SegmentError>& segments, std::size_t rows) {
  std::vector<int> delta(rows + 1, 0);
  for (const SegmentError& s : segments) {
    ++delta[s.first];
    --delta[s.last + 1];
  }
  std::size_t covered = 0;
  int depth = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    depth += delta[i];
    if (depth > 0) ++covered;
  }
  return covered;
}

// Adds one scored sequence to `parts`: its rows split by value.
void AddSequence(const StoredPair& p, const SequenceEvaluation& e, const std::vector<std::string>& row_values,
                 std::map<std::string, ValueParts>& parts) {
  std::map<std::string, std::vector<bool>> masks;
  for (std::size_t r = 0; r < row_values.size(); ++r) {
    std::vector<bool>& mask = masks[row_values[r]];
    if (mask.empty()) mask.assign(row_values.size(), false);
    mask[r] = true;
  }
  for (const auto& [value, mask] : masks) {
    ValueParts& v = parts[value];
    v.frames += static_cast<std::size_t>(std::count(mask.begin(), mask.end(), true));
    for (const RowSpan& span : MaskSpans(mask)) {
      SequenceEvaluation s;
      s.sequence = e.sequence;
      s.alignment = e.alignment;
      s.privileged = e.privileged;
      s.frames = span.rows();
      s.scores.ate = SpanAte(p.prepared.gt, p.prepared.est, span);
      v.spans.push_back(std::move(s));
      v.span_frames += span.rows();
    }
    const std::vector<double> shares = SegmentShares(e.segment_errors, mask);
    std::array<std::vector<SegmentError>, kShareBins> binned;
    for (std::size_t k = 0; k < shares.size(); ++k) binned[ShareBin(shares[k])].push_back(e.segment_errors[k]);
    for (std::size_t b = 0; b < kShareBins; ++b) {
      if (binned[b].empty()) continue;
      SequenceEvaluation s;
      s.sequence = e.sequence;
      s.alignment = e.alignment;
      s.privileged = e.privileged;
      s.segments = binned[b].size();
      SetSegmentScores(binned[b], s.scores);
      v.bin_frames[b] += CoveredRows(binned[b], row_values.size());
      s.segment_errors = std::move(binned[b]);
      v.bins[b].push_back(std::move(s));
    }
  }
}

}  // namespace

std::string ShareBinLabel(std::size_t bin) {
  const int lo = static_cast<int>(bin) * 100 / static_cast<int>(kShareBins);
  const int hi = static_cast<int>(bin + 1) * 100 / static_cast<int>(kShareBins);
  return std::to_string(lo) + "-" + std::to_string(hi) + "%";
}

std::size_t ShareBin(double share) {
  const double scaled = std::floor(std::clamp(share, 0.0, 1.0) * static_cast<double>(kShareBins));
  return std::min(kShareBins - 1, static_cast<std::size_t>(scaled));
}

bool FrameBreakdownTable::IsBestSpan(std::size_t row, std::size_t column) const {
  const std::optional<double>& v = spans[row][column].ate;
  if (privileged[row] || !v) return false;
  for (std::size_t o = 0; o < methods.size(); ++o) {
    if (!privileged[o] && spans[o][column].ate && *spans[o][column].ate < *v) return false;
  }
  return true;
}

bool FrameBreakdownTable::HasSegments(std::size_t column) const {
  for (const auto& row : bins) {
    for (const ShareBinCell& cell : row[column]) {
      if (cell.segments > 0) return true;
    }
  }
  return false;
}

std::optional<std::string> FrameTagValue(const FrameTags& frame_tags, const nlohmann::json& sequence_tags,
                                         const std::string& tag, std::int64_t frame) {
  if (tag == kDerivedConditionTag && !(sequence_tags.is_object() && sequence_tags.contains(tag))) {
    nlohmann::json merged = sequence_tags.is_object() ? sequence_tags : nlohmann::json::object();
    for (const auto& [key, runs] : frame_tags.keys) {
      if (const std::optional<std::string> v = frame_tags.ValueAt(key, frame)) merged[key] = *v;
    }
    return DerivedCondition(merged);
  }
  if (frame_tags.HasKey(tag)) return frame_tags.ValueAt(tag, frame);
  if (sequence_tags.is_object() && sequence_tags.contains(tag)) {
    const nlohmann::json& v = sequence_tags[tag];
    return v.is_string() ? v.get<std::string>() : v.dump();
  }
  return std::nullopt;
}

std::vector<FrameBreakdownTable> BuildFrameBreakdown(ResultsStore& store, const Leaderboard& lb,
                                                     const std::string& tag) {
  StoredDiagnostics diagnostics(store, false);
  std::vector<FrameBreakdownTable> tables;
  for (const std::string& dataset : lb.datasets) {
    FrameBreakdownTable table;
    table.dataset = dataset;
    table.tag = tag;
    std::vector<std::map<std::string, ValueParts>> per_method;
    std::map<std::string, std::size_t> value_frames;
    bool tagged = false;
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, dataset);
      if (row == nullptr) continue;
      table.methods.push_back(method);
      table.privileged.push_back(row->privileged);
      std::map<std::string, ValueParts>& parts = per_method.emplace_back();
      std::size_t without_pair = 0, without_frame_tags = 0;
      for (const SequenceRow& s : row->per_sequence) {
        if (s.record.status != SequenceStatus::kOk) continue;
        const std::optional<StoredPair> p = LoadStoredPair(store, s, *lb.protocol);
        if (!p) {
          ++without_pair;
          continue;
        }
        const SequenceDiagnostics* d = diagnostics.Find(s.run_id, s.record.sequence_id);
        const FrameTags none;
        const FrameTags& frame_tags = d != nullptr ? d->frame_tags : none;
        if (frame_tags.empty()) ++without_frame_tags;
        std::vector<std::string> row_values;
        row_values.reserve(p->row_frames.size());
        for (std::int64_t frame : p->row_frames) {
          const std::optional<std::string> v = FrameTagValue(frame_tags, s.record.tags, tag, frame);
          tagged = tagged || v.has_value();
          row_values.push_back(v.value_or(kUntaggedFrames));
        }
        const SequenceEvaluation e =
            EvaluateSequence(p->pair.gt, p->pair.est, *lb.protocol, p->alignment, s.record.sequence_id);
        AddSequence(*p, e, row_values, parts);
      }
      for (const auto& [value, v] : parts) value_frames[value] = std::max(value_frames[value], v.frames);
      if (without_pair > 0) {
        table.notes.push_back(method + ": " + std::to_string(without_pair) +
                              " scored sequence(s) without stored trajectories left out (imported results keep "
                              "per-sequence values only)");
      }
      if (without_frame_tags > 0) {
        table.notes.push_back(method + ": " + std::to_string(without_frame_tags) +
                              " sequence(s) stored without frame tags (run without image-derived tags: `vo-bench "
                              "tag` first, or `run --inferred-tags compute`); their frames carry sequence tags only");
      }
    }
    if (!tagged) continue;
    for (const auto& [value, n] : value_frames) table.values.push_back(value);
    std::stable_sort(table.values.begin(), table.values.end(), [&](const std::string& a, const std::string& b) {
      if ((a == kUntaggedFrames) != (b == kUntaggedFrames)) return b == kUntaggedFrames;
      return value_frames[a] > value_frames[b];
    });
    for (const std::string& v : table.values) table.value_frames.push_back(value_frames[v]);
    for (std::size_t m = 0; m < table.methods.size(); ++m) {
      std::vector<FrameSpanCell> span_row;
      std::vector<std::array<ShareBinCell, kShareBins>> bin_row;
      for (const std::string& value : table.values) {
        FrameSpanCell span_cell;
        std::array<ShareBinCell, kShareBins> bins{};
        const auto it = per_method[m].find(value);
        if (it != per_method[m].end()) {
          const ValueParts& v = it->second;
          span_cell.spans = v.spans.size();
          span_cell.frames = v.span_frames;
          if (!v.spans.empty()) span_cell.ate = AggregateDataset(v.spans, *lb.protocol).scores.ate;
          for (std::size_t b = 0; b < kShareBins; ++b) {
            if (v.bins[b].empty()) continue;
            const DatasetEvaluation d = AggregateDataset(v.bins[b], *lb.protocol);
            bins[b] = {d.scores.t_err, d.scores.r_err, d.segments, v.bin_frames[b]};
          }
        }
        span_row.push_back(span_cell);
        bin_row.push_back(bins);
      }
      table.spans.push_back(std::move(span_row));
      table.bins.push_back(std::move(bin_row));
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

}  // namespace vo::reports
