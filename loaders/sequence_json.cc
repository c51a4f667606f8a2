#include "loaders/sequence_json.h"

namespace vo {

nlohmann::json ToJson(const Camera& c) {
  return {{"width", c.width}, {"height", c.height}, {"fx", c.fx},   {"fy", c.fy},
          {"cx", c.cx},       {"cy", c.cy},         {"provenance", ToString(c.provenance)}};
}

nlohmann::json ToJson(const std::optional<CameraHeight>& h) {
  if (!h) return nullptr;
  return {{"metres", h->metres}, {"source", h->source}};
}

nlohmann::json ToJson(const ConditionTag& tag) {
  return {{"key", tag.key}, {"value", tag.value}, {"source", ToString(tag.source)}, {"evidence", tag.evidence}};
}

nlohmann::json ToJson(const std::vector<ConditionTag>& tags) {
  nlohmann::json j = nlohmann::json::array();
  for (const ConditionTag& t : tags) j.push_back(ToJson(t));
  return j;
}

}  // namespace vo
