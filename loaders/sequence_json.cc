#include "loaders/sequence_json.h"

namespace vo {

nlohmann::json ToJson(const Camera& c) {
  return {{"width", c.width}, {"height", c.height}, {"fx", c.fx},   {"fy", c.fy},
          {"cx", c.cx},       {"cy", c.cy},         {"provenance", ToString(c.provenance)}};
}

nlohmann::json ToJson(const std::vector<ConditionTag>& tags) {
  nlohmann::json j = nlohmann::json::array();
  for (const ConditionTag& t : tags) {
    j.push_back({{"key", t.key}, {"value", t.value}, {"source", ToString(t.source)}, {"evidence", t.evidence}});
  }
  return j;
}

}  // namespace vo
