#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "loaders/sequence.h"

namespace vo {

// One condition rule over a free-text scene description (nuScenes has no
// weather or lighting field; its descriptions are comma-separated phrases such
// as "Night, after rain, many peds"). The rule fires when one of `words`
// occurs as a whole word (so "rain" never matches "train", "terrain" or
// "brain"), unless one of `unless_after` occurs earlier in the same phrase
// ("after rain" and "after heavy rain" describe a wet road, not rain): such
// an occurrence gives `after_value` instead, when there is one and the rule
// fires nowhere else. A non-empty description that fires no rule gets
// `default_value`. Values are those of loaders/condition_vocabulary.h.
struct DescriptionRule {
  std::string_view key;
  std::string_view value;
  std::vector<std::string_view> words;
  std::vector<std::string_view> unless_after;
  std::string_view after_value;
  std::string_view default_value;
};

// The one table of rules: time_of_day=night (else day); weather=rain, or
// wet_after_rain for "after rain" (else clear).
const std::vector<DescriptionRule>& NuScenesDescriptionRules();

// Lower-cased words of `text`, split at every character that is not a letter
// or a digit.
std::vector<std::string> DescriptionWords(std::string_view text);

// One tag per rule key, with source kParsedDescription and as evidence the
// phrase that fired the rule, or "no '<word>' phrase" for a default. An empty
// description says nothing, so it gives no tags.
std::vector<ConditionTag> TagsFromDescription(std::string_view description);

}  // namespace vo
