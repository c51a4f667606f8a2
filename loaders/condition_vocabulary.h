#pragma once

// The controlled vocabulary of condition tags: the one table every loader's
// tags, label files and `vo-bench validate` are checked against. docs/datasets.md
// explains each key and where each loader's tags come from.

#include <string>
#include <string_view>
#include <vector>

namespace vo {

struct ConditionKey {
  std::string_view key;
  // The allowed values; empty for a free-text key (location, area, state, camera_kind).
  std::vector<std::string_view> values;
  std::string_view meaning;
};

// Every known key, in the order reports list them.
const std::vector<ConditionKey>& ConditionVocabulary();

// nullptr when `key` is not in the vocabulary.
const ConditionKey* FindConditionKey(std::string_view key);

enum class TagCheck { kKnown, kUnknownKey, kUnknownValue };

// kKnown when the key is known and the value is one of its values (any
// non-empty value for a free-text key).
TagCheck CheckConditionTag(std::string_view key, std::string_view value);

}  // namespace vo
