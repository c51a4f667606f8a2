#include "loaders/condition_vocabulary.h"

#include <algorithm>

namespace vo {

const std::vector<ConditionKey>& ConditionVocabulary() {
  // Values the loaders emit today: KITTI/KITTI raw fixed tags (day, clear),
  // nuScenes description rules (night/day, rain/clear), GTA capture tags
  // (gta_capture_format/capture_io.h: wet_after_rain, suburban, desert, ...),
  // and the image-derived tags (loaders/conditions/frame_measures.h:
  // time_of_day day/dusk/night, lens clean/raindrops/dirt, glare, visibility,
  // motion_blur).
  // Keep this table and docs/datasets.md in step.
  static const std::vector<ConditionKey> vocabulary = {
      {"time_of_day", {"day", "night", "dawn", "dusk"}, "sun position / clock at capture"},
      {"weather", {"clear", "cloudy", "rain", "snow", "fog", "wet", "wet_after_rain"}, "weather at capture"},
      {"lighting", {"normal", "strong_light", "low_sun", "dark"}, "illumination the camera sees"},
      {"road", {"on_road", "off_road"}, "whether the vehicle drives on a paved road"},
      {"terrain",
       {"urban", "suburban", "residential", "highway", "rural", "offroad", "desert", "mountain", "forest", "beach",
        "dirt_track", "tunnel", "snowfield"},
       "surroundings of the road"},
      {"lens", {"clean", "raindrops", "dirt", "corrupted"}, "state of the lens / windshield"},
      // Inferred from the images (loaders/conditions, docs/conditions.md).
      {"glare", {"yes", "no"}, "a light source or its reflection washes out part of the view (inferred)"},
      {"visibility", {"clear", "fog"}, "fog, haze or dense precipitation veils the scene (inferred)"},
      {"motion_blur", {"yes", "no"}, "edges smeared by motion during the exposure (inferred)"},
      {"location", {}, "city or map area (free text)"},
      {"camera_kind", {}, "kind of camera: dashcam, rig camera, game camera (free text)"},
      {"area", {}, "nation or area, OpenDV-YouTube list (inferred by GPT; free text)"},
      {"state", {}, "state, province or city, OpenDV-YouTube list (inferred; free text)"},
  };
  return vocabulary;
}

const ConditionKey* FindConditionKey(std::string_view key) {
  for (const ConditionKey& entry : ConditionVocabulary()) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

TagCheck CheckConditionTag(std::string_view key, std::string_view value) {
  const ConditionKey* entry = FindConditionKey(key);
  if (entry == nullptr) return TagCheck::kUnknownKey;
  if (entry->values.empty()) return value.empty() ? TagCheck::kUnknownValue : TagCheck::kKnown;
  const bool known = std::find(entry->values.begin(), entry->values.end(), value) != entry->values.end();
  return known ? TagCheck::kKnown : TagCheck::kUnknownValue;
}

}  // namespace vo
