#pragma once

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders/sequence.h"

namespace vo {

// The JSON form of a sequence's camera and tags, as `vo-bench datasets info`
// and the manifest of `vo-bench convert` write them and the Python module
// returns them: one definition of the keys.
// {"width", "height", "fx", "fy", "cx", "cy", "provenance"}
nlohmann::json ToJson(const Camera& camera);
// The camera's height above the road and where it comes from, {"metres",
// "source"}; null when the dataset does not say.
nlohmann::json ToJson(const std::optional<CameraHeight>& height);
// {"key", "value", "source", "evidence"}; `vo-bench tag --format json` writes its tags so too.
nlohmann::json ToJson(const ConditionTag& tag);
// [ToJson(tag), ...] in the sequence's order.
nlohmann::json ToJson(const std::vector<ConditionTag>& tags);

}  // namespace vo
