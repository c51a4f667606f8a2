#include "loaders/condition_phrases.h"

#include <algorithm>

namespace vo {
namespace {

bool IsWordChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\n' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\n' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

bool Contains(const std::vector<std::string_view>& list, const std::string& word) {
  return std::find(list.begin(), list.end(), word) != list.end();
}

// Phrases are separated by commas, semicolons or full stops.
std::vector<std::string_view> Phrases(std::string_view description) {
  std::vector<std::string_view> phrases;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= description.size(); ++i) {
    if (i == description.size() || description[i] == ',' || description[i] == ';' || description[i] == '.') {
      const std::string_view phrase = Trim(description.substr(start, i - start));
      if (!phrase.empty()) phrases.push_back(phrase);
      start = i + 1;
    }
  }
  return phrases;
}

}  // namespace

const std::vector<DescriptionRule>& NuScenesDescriptionRules() {
  static const std::vector<DescriptionRule> rules = {
      {"time_of_day", "night", {"night"}, {}, "", "day"},
      {"weather", "rain", {"rain", "rainy", "raining"}, {"after"}, "wet_after_rain", "clear"},
  };
  return rules;
}

std::vector<std::string> DescriptionWords(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  for (const char c : text) {
    if (IsWordChar(c)) {
      word.push_back(c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c);
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(word);
  return words;
}

std::vector<ConditionTag> TagsFromDescription(std::string_view description) {
  std::vector<ConditionTag> tags;
  if (Trim(description).empty()) return tags;
  const std::vector<std::string_view> phrases = Phrases(description);
  for (const DescriptionRule& rule : NuScenesDescriptionRules()) {
    std::string_view fired, fired_after;
    for (const std::string_view phrase : phrases) {
      bool negated = false;
      for (const std::string& word : DescriptionWords(phrase)) {
        if (Contains(rule.unless_after, word)) negated = true;
        if (!Contains(rule.words, word)) continue;
        if (!negated) {
          fired = phrase;
          break;
        }
        if (fired_after.empty()) fired_after = phrase;
      }
      if (!fired.empty()) break;
    }
    ConditionTag tag;
    tag.key = std::string(rule.key);
    tag.source = TagSource::kParsedDescription;
    if (!fired.empty()) {
      tag.value = std::string(rule.value);
      tag.evidence = std::string(fired);
    } else if (!fired_after.empty() && !rule.after_value.empty()) {
      tag.value = std::string(rule.after_value);
      tag.evidence = std::string(fired_after);
    } else {
      tag.value = std::string(rule.default_value);
      tag.evidence = "no '" + std::string(rule.words.front()) + "' phrase";
    }
    tags.push_back(std::move(tag));
  }
  return tags;
}

}  // namespace vo
