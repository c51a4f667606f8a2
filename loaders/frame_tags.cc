#include "loaders/frame_tags.h"

#include <algorithm>

#include "util/input_error.h"

namespace vo {

std::optional<std::string> FrameTags::ValueAt(const std::string& key, std::int64_t frame) const {
  const auto it = keys.find(key);
  if (it == keys.end()) return std::nullopt;
  const std::vector<FrameTagRun>& runs = it->second;
  // The first run that ends at or after the frame.
  const auto run = std::lower_bound(runs.begin(), runs.end(), frame,
                                    [](const FrameTagRun& r, std::int64_t f) { return r.last < f; });
  if (run == runs.end() || run->first > frame) return std::nullopt;
  return run->value;
}

FrameTags MakeFrameTags(const std::string& tagger, const std::vector<std::int64_t>& frame_indices,
                        const std::map<std::string, std::vector<std::string>>& values) {
  for (std::size_t i = 1; i < frame_indices.size(); ++i) {
    if (frame_indices[i] <= frame_indices[i - 1]) {
      throw InputError("frame tags: frame " + std::to_string(frame_indices[i]) + " follows frame " +
                       std::to_string(frame_indices[i - 1]) + "; expected increasing frame indices");
    }
  }
  FrameTags tags;
  tags.tagger = tagger;
  tags.frames = frame_indices.size();
  for (const auto& [key, per_frame] : values) {
    if (per_frame.size() != frame_indices.size()) {
      throw InputError("frame tags: key " + key + " has " + std::to_string(per_frame.size()) + " values for " +
                       std::to_string(frame_indices.size()) + " frames; expected one per frame");
    }
    std::vector<FrameTagRun> runs;
    for (std::size_t i = 0; i < per_frame.size(); ++i) {
      if (per_frame[i].empty()) continue;
      // Consecutive listed frames with one value are one run.
      if (!runs.empty() && i > 0 && runs.back().last == frame_indices[i - 1] && runs.back().value == per_frame[i]) {
        runs.back().last = frame_indices[i];
      } else {
        runs.push_back({frame_indices[i], frame_indices[i], per_frame[i]});
      }
    }
    if (!runs.empty()) tags.keys[key] = std::move(runs);
  }
  return tags;
}

nlohmann::json ToJson(const FrameTags& tags) {
  if (tags.empty()) return nlohmann::json::object();
  nlohmann::json keys = nlohmann::json::object();
  for (const auto& [key, runs] : tags.keys) {
    nlohmann::json list = nlohmann::json::array();
    for (const FrameTagRun& r : runs) list.push_back(nlohmann::json::array({r.first, r.last, r.value}));
    keys[key] = std::move(list);
  }
  return {{"tagger", tags.tagger}, {"frames", tags.frames}, {"keys", std::move(keys)}};
}

FrameTags FrameTagsFromJson(const nlohmann::json& j, const std::string& where) {
  FrameTags tags;
  if (j.is_null() || (j.is_object() && j.empty())) return tags;
  if (!j.is_object() || !j.contains("keys") || !j["keys"].is_object()) {
    throw InputError(where + ": frame tags without a 'keys' object; expected {\"tagger\", \"frames\", \"keys\"}");
  }
  if (j.contains("tagger") && j["tagger"].is_string()) tags.tagger = j["tagger"].get<std::string>();
  if (j.contains("frames") && j["frames"].is_number_unsigned()) tags.frames = j["frames"].get<std::size_t>();
  for (const auto& [key, list] : j["keys"].items()) {
    const std::string at = where + ": frame tags key " + key;
    if (!list.is_array()) throw InputError(at + ": expected a list of [first, last, value] runs");
    std::vector<FrameTagRun> runs;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const nlohmann::json& r = list[i];
      if (!r.is_array() || r.size() != 3 || !r[0].is_number_integer() || !r[1].is_number_integer() ||
          !r[2].is_string()) {
        throw InputError(at + ", run " + std::to_string(i) + ": " + r.dump() + "; expected [first, last, value]");
      }
      FrameTagRun run{r[0].get<std::int64_t>(), r[1].get<std::int64_t>(), r[2].get<std::string>()};
      if (run.last < run.first || (!runs.empty() && run.first <= runs.back().last)) {
        throw InputError(at + ", run " + std::to_string(i) + ": frames " + std::to_string(run.first) + ".." +
                         std::to_string(run.last) + "; expected runs in frame order that do not overlap");
      }
      runs.push_back(std::move(run));
    }
    tags.keys[key] = std::move(runs);
  }
  return tags;
}

}  // namespace vo
