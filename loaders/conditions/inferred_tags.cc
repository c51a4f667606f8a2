#include "loaders/conditions/inferred_tags.h"

#include <algorithm>
#include <cstdio>
#include <map>

#include "loaders/condition_vocabulary.h"
#include "loaders/conditions/tag_cache.h"
#include "util/input_error.h"

namespace vo::conditions {
namespace {

std::string Percent(double share) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "%.0f%%", 100.0 * share);
  return buffer;
}

const TagShare* FindShare(const std::vector<TagShare>& shares, std::string_view key) {
  for (const TagShare& s : shares) {
    if (s.key == key) return s.frames > 0 ? &s : nullptr;
  }
  return nullptr;
}

std::size_t Count(const TagShare& share, std::string_view value) {
  for (const auto& [v, n] : share.counts) {
    if (v == value) return n;
  }
  return 0;
}

// The majority value of a key, when more than half of the deciding frames agree.
std::optional<std::string> Majority(const TagShare* share) {
  if (share == nullptr || share->share <= 0.5) return std::nullopt;
  return share->majority;
}

std::string Describe(const ConditionTag& label) {
  std::string text = label.key + "=" + label.value + " (" + ToString(label.source);
  if (!label.evidence.empty()) text += ", " + label.evidence;
  return text + ")";
}

std::string Measured(const TagShare& share, std::string_view value) {
  return std::to_string(Count(share, value)) + " of " + std::to_string(share.frames) + " frames (" +
         Percent(static_cast<double>(Count(share, value)) / static_cast<double>(share.frames)) + ") measure " +
         share.key + "=" + std::string(value) + " (inferred)";
}

nlohmann::json InferredMetadata(const SequenceConditions& c) {
  return {{"tagger", c.tagger}, {"frames", c.frames.size()}, {"shares", SharesJson(c.Shares())}};
}

}  // namespace

InferredTagsMode ParseInferredTagsMode(const std::string& text) {
  if (text == "off") return InferredTagsMode::kOff;
  if (text == "cached") return InferredTagsMode::kCached;
  if (text == "compute") return InferredTagsMode::kCompute;
  throw InputError("--inferred-tags " + text + ": expected off, cached or compute");
}

std::string ToString(InferredTagsMode mode) {
  switch (mode) {
    case InferredTagsMode::kOff: return "off";
    case InferredTagsMode::kCached: return "cached";
    case InferredTagsMode::kCompute: return "compute";
  }
  return "cached";
}

std::optional<SequenceConditions> ConditionsFor(const Sequence& sequence, InferredTagsMode mode,
                                                const std::filesystem::path& cache_dir, std::string* note) {
  if (mode == InferredTagsMode::kOff) return std::nullopt;
  std::string why = "no tag cache folder (no --cache-dir and no HOME)";
  if (!cache_dir.empty()) {
    std::optional<SequenceConditions> cached = ReadTagCache(cache_dir, sequence.id, &why);
    if (cached && SameFrames(*cached, sequence)) return cached;
    if (cached) why = TagCacheFile(cache_dir, sequence.id).string() + ": lists other frames than the sequence has now";
  }
  if (mode == InferredTagsMode::kCached) {
    if (note != nullptr) *note = why;
    return std::nullopt;
  }
  SequenceConditions computed = TagSequence(sequence);
  if (!cache_dir.empty()) WriteTagCache(cache_dir, computed);
  return computed;
}

void AddInferredTags(Sequence& sequence, const SequenceConditions& conditions) {
  for (ConditionTag& tag : conditions.SequenceTags()) sequence.tags.push_back(std::move(tag));
  sequence.metadata["inferred_conditions"] = InferredMetadata(conditions);
}

void AddInferredTags(SequenceInfo& info, const SequenceConditions& conditions) {
  for (ConditionTag& tag : conditions.SequenceTags()) info.tags.push_back(std::move(tag));
}

std::vector<LabelCheck> CompareWithLabels(const std::vector<ConditionTag>& labels,
                                          const SequenceConditions& conditions) {
  std::vector<LabelCheck> checks;
  const std::vector<TagShare> shares = conditions.Shares();
  const std::string where = "sequence " + conditions.sequence + ": ";
  for (const ConditionTag& label : labels) {
    if (label.source == TagSource::kInferred) continue;
    // The keys the rules below compare, and the inferred keys themselves
    // (a dataset that labels glare or visibility).
    const bool relevant = label.key == "weather" || label.key == "lighting" || !InferredTagValues(label.key).empty();
    if (!relevant) continue;
    if (CheckConditionTag(label.key, label.value) != TagCheck::kKnown) {
      std::string allowed;
      if (const ConditionKey* key = FindConditionKey(label.key)) {
        for (std::string_view v : key->values) allowed += (allowed.empty() ? "" : ", ") + std::string(v);
      }
      checks.push_back({label.key,
                        where + "tag vocabulary clash: " + Describe(label) + " is not a value of " + label.key + " (" +
                            allowed + "); it is kept, and not compared with the inferred tags",
                        true});
      continue;
    }
    auto disagree = [&](const TagShare& share, std::string_view measured) {
      checks.push_back({label.key, where + Describe(label) + " but " + Measured(share, measured), false});
    };
    if (label.key == "time_of_day") {
      const TagShare* share = FindShare(shares, kTimeOfDayKey);
      const std::optional<std::string> majority = Majority(share);
      if (majority && ((label.value == "day" && *majority == kNight) || (label.value == "night" && *majority == kDay))) {
        disagree(*share, *majority);
      }
    } else if (label.key == "weather") {
      const TagShare* share = FindShare(shares, kVisibilityKey);
      const std::optional<std::string> majority = Majority(share);
      if (majority && ((label.value == "fog" && *majority == kClear) || (label.value == "clear" && *majority == kFog))) {
        disagree(*share, *majority);
      }
    } else if (label.key == "lens") {
      const TagShare* share = FindShare(shares, kLensKey);
      const std::optional<std::string> majority = Majority(share);
      if (!majority) continue;
      const bool label_clean = label.value == "clean";
      const bool measured_clean = *majority == kClean;
      const bool kinds_differ = (label.value == "raindrops" && *majority == kDirt) ||
                                (label.value == "dirt" && *majority == kRaindrops);
      if (label_clean != measured_clean || kinds_differ) disagree(*share, *majority);
    } else if (label.key == "lighting") {
      const TagShare* share = FindShare(shares, kGlareKey);
      if (share == nullptr) continue;
      if ((label.value == "strong_light" || label.value == "low_sun") && Count(*share, kYes) == 0) {
        disagree(*share, kNo);
      } else if (label.value == "normal" && Majority(share) == std::optional<std::string>(std::string(kYes))) {
        disagree(*share, kYes);
      }
    }
  }
  return checks;
}

}  // namespace vo::conditions

namespace vo::conditions {

FrameTags ToFrameTags(const SequenceConditions& conditions) {
  std::vector<std::int64_t> frames;
  std::map<std::string, std::vector<std::string>> values;
  for (std::string_view key : InferredTagKeys()) values[std::string(key)].assign(conditions.frames.size(), "");
  frames.reserve(conditions.frames.size());
  for (std::size_t i = 0; i < conditions.frames.size(); ++i) {
    frames.push_back(conditions.frames[i].frame);
    for (const TagDecision& d : conditions.frames[i].Decide().tags) values[std::string(d.key)][i] = std::string(d.value);
  }
  return MakeFrameTags(conditions.tagger, frames, values);
}

}  // namespace vo::conditions
