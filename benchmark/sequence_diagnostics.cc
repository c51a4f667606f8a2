#include "benchmark/sequence_diagnostics.h"

#include <algorithm>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "loaders/conditions/image_input.h"
#include "util/input_error.h"

namespace vo {

nlohmann::json ToJson(const std::vector<WorstSpan>& spans) {
  nlohmann::json out = nlohmann::json::array();
  for (const WorstSpan& s : spans) {
    out.push_back({{"first_frame", s.first_frame},
                   {"last_frame", s.last_frame},
                   {"peak_frame", s.peak_frame},
                   {"rate", s.rate},
                   {"path_m", s.path_m}});
  }
  return out;
}

std::vector<WorstSpan> WorstSpansFromJson(const nlohmann::json& j, const std::string& where) {
  std::vector<WorstSpan> spans;
  if (j.is_null()) return spans;
  if (!j.is_array()) throw InputError(where + ": worst spans are " + j.dump() + "; expected a list");
  for (std::size_t i = 0; i < j.size(); ++i) {
    const nlohmann::json& s = j[i];
    const std::string at = where + ": worst span " + std::to_string(i);
    auto integer = [&](const char* key) {
      if (!s.is_object() || !s.contains(key) || !s[key].is_number_integer()) {
        throw InputError(at + ": field '" + key + "' missing or not an integer");
      }
      return s[key].get<std::int64_t>();
    };
    auto number = [&](const char* key) {
      if (!s.contains(key) || !s[key].is_number()) throw InputError(at + ": field '" + key + "' missing or not a number");
      return s[key].get<double>();
    };
    WorstSpan span;
    span.first_frame = integer("first_frame");
    span.last_frame = integer("last_frame");
    span.peak_frame = integer("peak_frame");
    span.rate = number("rate");
    span.path_m = number("path_m");
    spans.push_back(span);
  }
  return spans;
}

TrajectoryPair PairForScoring(const Trajectory& gt, const Trajectory& estimate, const std::string& sequence_id) {
  Trajectory gt_for_pairing = gt, est_for_pairing = estimate;
  if (estimate.has_frame_ids()) {
    gt_for_pairing.t_ns.clear();
    est_for_pairing.t_ns.clear();
  } else if (estimate.has_stamps()) {
    gt_for_pairing.frame_ids.clear();
  } else {
    gt_for_pairing.t_ns.clear();
    gt_for_pairing.frame_ids.clear();
  }
  return PairTrajectories(gt_for_pairing, est_for_pairing, PairingOptions{}, "GT of " + sequence_id, "estimate");
}

std::vector<std::int64_t> RowFrames(const Trajectory& gt, const TrajectoryPair& pair) {
  const std::size_t n = pair.gt.size();
  if (pair.gt.frame_ids.size() == n) return pair.gt.frame_ids;
  std::vector<std::int64_t> frames(n);
  if (pair.gt.t_ns.size() == n && gt.t_ns.size() == gt.size()) {
    std::map<std::int64_t, std::int64_t> by_stamp;
    for (std::size_t i = 0; i < gt.size(); ++i) {
      by_stamp.emplace(gt.t_ns[i], gt.has_frame_ids() ? gt.frame_ids[i] : static_cast<std::int64_t>(i));
    }
    for (std::size_t r = 0; r < n; ++r) {
      const auto it = by_stamp.find(pair.gt.t_ns[r]);
      if (it == by_stamp.end()) {
        throw InputError("paired GT row " + std::to_string(r) + " has a stamp the GT does not; expected rows of that GT");
      }
      frames[r] = it->second;
    }
    return frames;
  }
  for (std::size_t r = 0; r < n; ++r) {
    frames[r] = gt.frame_ids.size() == gt.size() && r < gt.size() ? gt.frame_ids[r] : static_cast<std::int64_t>(r);
  }
  return frames;
}

SequenceDiagnostics ComputeDiagnostics(const TrajectoryPair& pair, const SequenceEvaluation& scored,
                                       const Protocol& protocol, Alignment alignment,
                                       const std::vector<std::int64_t>& row_frames) {
  if (row_frames.size() != pair.gt.size()) {
    throw InputError(scored.sequence + ": " + std::to_string(row_frames.size()) + " row frames for " +
                     std::to_string(pair.gt.size()) + " paired poses; expected one per row");
  }
  SequenceDiagnostics d;
  EvaluationOptions options;
  options.alignment.mode = alignment;
  d.attribution = AttributeSequenceDrift(pair.gt, pair.est, protocol, options, scored);
  const PreparedPair prepared = PrepareForScoring(pair.gt, pair.est, protocol, options.alignment, scored.sequence);
  const ErrorGrowth growth = ComputeErrorGrowth(prepared.gt, prepared.est);
  for (const ErrorSpan& s : WorstSpans(prepared.gt, growth, kWorstSpansKept)) {
    d.worst_spans.push_back({row_frames[s.first], row_frames[s.last], row_frames[s.peak], s.rate, s.path_m});
  }
  return d;
}

std::vector<SpanThumbnail> SpanThumbnails(const Sequence& sequence, const std::vector<WorstSpan>& spans) {
  std::vector<SpanThumbnail> out;
  conditions::FrameDecoder decoder;
  for (std::size_t k = 0; k < spans.size(); ++k) {
    const auto frame = std::find_if(sequence.frames.begin(), sequence.frames.end(),
                                    [&](const Frame& f) { return f.index == spans[k].peak_frame; });
    if (frame == sequence.frames.end() || frame->image_path.empty()) continue;
    try {
      const conditions::DecodedFrame decoded = decoder.Read(*frame);
      if (decoded.bgr.empty() || decoded.bgr.cols <= 0) continue;
      const int height = std::max(1, decoded.bgr.rows * kThumbnailWidth / decoded.bgr.cols);
      cv::Mat small;
      cv::resize(decoded.bgr, small, cv::Size(kThumbnailWidth, height), 0, 0, cv::INTER_AREA);
      SpanThumbnail t;
      t.span = k;
      t.frame = frame->index;
      if (cv::imencode(".jpg", small, t.jpeg, {cv::IMWRITE_JPEG_QUALITY, 80})) out.push_back(std::move(t));
    } catch (const InputError&) {
      // An unreadable image has no thumbnail; the scores stand.
    }
  }
  return out;
}

}  // namespace vo
