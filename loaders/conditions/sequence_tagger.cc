#include "loaders/conditions/sequence_tagger.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>

#include "loaders/conditions/image_input.h"
#include "util/input_error.h"

namespace vo::conditions {
namespace {

std::size_t KeyOrder(std::string_view key) {
  const std::vector<std::string_view>& keys = InferredTagKeys();
  return static_cast<std::size_t>(std::find(keys.begin(), keys.end(), key) - keys.begin());
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string Fixed2(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", v);
  return buffer;
}

}  // namespace

FrameDecisions FrameConditions::Decide() const {
  FrameDecisions d;
  if (!error.empty()) return d;
  d = DecideFrame(measures);
  if (lens) {
    if (const std::optional<TagDecision> tag = DecideLens(*lens)) d.tags.push_back(*tag);
    for (MeasureReport& r : ReportLens(*lens)) d.measures.push_back(std::move(r));
  }
  std::stable_sort(d.tags.begin(), d.tags.end(),
                   [](const TagDecision& a, const TagDecision& b) { return KeyOrder(a.key) < KeyOrder(b.key); });
  return d;
}

std::size_t SequenceConditions::failed_frames() const {
  return static_cast<std::size_t>(
      std::count_if(frames.begin(), frames.end(), [](const FrameConditions& f) { return !f.error.empty(); }));
}

std::vector<TagShare> SequenceConditions::Shares() const {
  std::vector<TagShare> shares;
  for (std::string_view key : InferredTagKeys()) {
    TagShare share;
    share.key = std::string(key);
    for (std::string_view value : InferredTagValues(key)) share.counts.emplace_back(std::string(value), 0);
    shares.push_back(std::move(share));
  }
  for (const FrameConditions& frame : frames) {
    for (const TagDecision& tag : frame.Decide().tags) {
      TagShare& share = shares[KeyOrder(tag.key)];
      for (auto& [value, count] : share.counts) count += value == tag.value ? 1 : 0;
      ++share.frames;
    }
  }
  for (TagShare& share : shares) {
    std::size_t best = 0;
    for (const auto& [value, count] : share.counts) {
      if (count > best) {
        best = count;
        share.majority = value;
      }
    }
    share.share = share.frames > 0 ? static_cast<double>(best) / static_cast<double>(share.frames) : 0;
  }
  return shares;
}

std::vector<ConditionTag> SequenceConditions::SequenceTags() const {
  std::vector<ConditionTag> tags;
  for (const TagShare& share : Shares()) {
    if (share.frames == 0) continue;
    std::string evidence = "inferred from " + std::to_string(share.frames) + " of " + std::to_string(frames.size()) +
                           " frames (" + tagger + "):";
    for (const auto& [value, count] : share.counts) {
      if (count == 0) continue;
      evidence += " " + value + " " + Fixed2(static_cast<double>(count) / static_cast<double>(share.frames));
    }
    tags.push_back({share.key, share.majority, TagSource::kInferred, evidence});
  }
  return tags;
}

SequenceConditions TagSequence(const Sequence& sequence) {
  SequenceConditions out;
  out.sequence = sequence.id;
  out.frames.reserve(sequence.frames.size());
  FrameDecoder decoder;
  LensTracker lens;
  std::vector<std::size_t> position;  // position in out.frames of the k-th frame through the lens window
  auto store_lens = [&](const std::vector<std::pair<std::size_t, LensMeasures>>& ready) {
    for (const auto& [k, measures] : ready) out.frames[position[k]].lens = measures;
  };
  for (const Frame& frame : sequence.frames) {
    FrameConditions conditions;
    conditions.frame = frame.index;
    conditions.image = frame.image_path;
    try {
      const DecodedFrame decoded = decoder.Read(frame);
      const AnalysisFrame analysis = PrepareAnalysisFrame(decoded.bgr);
      conditions.measures = MeasureFrame(analysis);
      out.frames.push_back(std::move(conditions));
      position.push_back(out.frames.size() - 1);
      lens.Push(analysis);
      store_lens(lens.TakeReady());
    } catch (const InputError& e) {
      conditions.error = "frame " + std::to_string(frame.index) + ": " + e.what();
      out.frames.push_back(std::move(conditions));
    } catch (const cv::Exception& e) {
      conditions.error = "frame " + std::to_string(frame.index) + ": " + frame.image_path + ": OpenCV: " + e.what();
      out.frames.push_back(std::move(conditions));
    }
  }
  store_lens(lens.Finish());
  if (lens.frames() < static_cast<std::size_t>(kLensWindow)) {
    std::string which = std::to_string(lens.frames()) + " readable frames";
    if (!position.empty()) {
      which += " (between frames " + std::to_string(out.frames[position.front()].frame) + " and " +
               std::to_string(out.frames[position.back()].frame) + ")";
    }
    out.warnings.push_back("sequence " + sequence.id + ": " + which + ", fewer than the " +
                           std::to_string(kLensWindow) +
                           "-frame window of the lens measure: lens not measured for any frame");
  } else if (std::none_of(out.frames.begin(), out.frames.end(),
                          [](const FrameConditions& f) { return f.lens && f.lens->decided; })) {
    out.warnings.push_back("sequence " + sequence.id + ": the scene did not move in any " +
                           std::to_string(kLensWindow) + "-frame window (vehicle standing?): lens not decided");
  }
  return out;
}

nlohmann::json FrameJson(const FrameConditions& frame) {
  nlohmann::json j = {{"frame", frame.frame}, {"image", frame.image}};
  if (!frame.error.empty()) {
    j["error"] = frame.error;
    return j;
  }
  const FrameDecisions d = frame.Decide();
  nlohmann::json tags = nlohmann::json::object(), confidence = nlohmann::json::object();
  for (const TagDecision& t : d.tags) {
    tags[std::string(t.key)] = std::string(t.value);
    confidence[std::string(t.key)] = t.confidence;
  }
  nlohmann::json measures = nlohmann::json::object();
  for (const MeasureReport& m : d.measures) {
    nlohmann::json thresholds = nlohmann::json::object();
    for (const auto& [name, value] : m.thresholds) thresholds[std::string(name)] = value;
    measures[std::string(m.name)] = {{"value", Number(m.value)},
                                     {"thresholds", thresholds},
                                     {"confidence", m.confidence},
                                     {"tag", std::string(m.tag)},
                                     {"source", ToString(TagSource::kInferred)}};
  }
  j["tags"] = tags;
  j["confidence"] = confidence;
  j["measures"] = measures;
  return j;
}

nlohmann::json SharesJson(const std::vector<TagShare>& shares) {
  nlohmann::json j = nlohmann::json::object();
  for (const TagShare& share : shares) {
    if (share.frames == 0) continue;
    nlohmann::json counts = nlohmann::json::object();
    for (const auto& [value, count] : share.counts) counts[value] = count;
    j[share.key] = {{"value", share.majority}, {"share", share.share}, {"frames", share.frames}, {"counts", counts}};
  }
  return j;
}

}  // namespace vo::conditions
