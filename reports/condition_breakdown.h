#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "reports/leaderboard.h"

namespace vo::reports {

// Methods x tag values for one dataset and one metric (the paper's
// Day/Night/Rainy/Light table). A column is one value of the tag, or one
// combination when several tags are given ("night, rain").
struct ConditionCell {
  std::optional<double> value;
  std::size_t sequences = 0;  // scored sequences with this tag value
  std::size_t defined = 0;    // of those, with the metric defined
};

struct ConditionTable {
  std::string dataset;
  std::vector<std::string> tags;     // the --by keys
  std::string metric;                // ate, t_err, r_err, s_err
  std::vector<std::string> values;   // column order (most sequences first)
  std::vector<std::size_t> value_sequences;  // sequences per value over all methods' datasets (max over methods)
  std::vector<std::string> methods;  // rows
  std::vector<bool> privileged;      // per row
  std::vector<std::vector<ConditionCell>> cells;  // [method][value]
  std::vector<std::string> notes;
  // Whether cells[row][column] is the smallest defined value of its column
  // among non-privileged rows (bold in every format).
  bool IsBest(std::size_t row, std::size_t column) const;
};

// A tag value found on fewer sequences than this is marked (still shown).
inline constexpr std::size_t kFewSequences = 5;

// Sequences without the tag fall under "(untagged)". One table per dataset
// on which any sequence carries one of the tags.
std::vector<ConditionTable> BuildConditionBreakdown(const Leaderboard& leaderboard, const std::vector<std::string>& tags,
                                                    const std::string& metric);

// `--by condition`, when a sequence has no stored "condition" tag: one label
// per sequence in the spirit of the paper's Day / Night / Rainy / Light
// split, from its tags, first rule that applies: lens raindrops|dirt|corrupted
// -> "lens <value>"; time_of_day night|dusk|dawn -> that; weather
// rain|snow|fog -> that, wet|wet_after_rain -> "wet"; visibility fog ->
// "fog"; lighting strong_light|low_sun|dark -> that; glare yes ->
// "strong_light" (the paper's Light); road off_road -> "off_road"; any other
// tagged sequence -> "day". nullopt without any of these tags. Frame-level
// breakdowns derive it per frame (frame_breakdown.h).
inline constexpr const char* kDerivedConditionTag = "condition";
std::optional<std::string> DerivedCondition(const nlohmann::json& tags);

// The keys DerivedCondition reads: lens, time_of_day, weather, visibility,
// lighting, glare, road (what a span's or a frame's condition is made of).
const std::vector<std::string>& ConditionTagKeys();

// The value of tags (joined with ", ") on one sequence.
std::string ConditionKey(const SequenceRecord& record, const std::vector<std::string>& tags);

}  // namespace vo::reports
