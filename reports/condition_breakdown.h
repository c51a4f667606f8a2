#pragma once

#include <optional>
#include <string>
#include <vector>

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
};

// A tag value found on fewer sequences than this is marked (still shown).
inline constexpr std::size_t kFewSequences = 5;

// Sequences without the tag fall under "(untagged)". One table per dataset
// on which any sequence carries one of the tags.
std::vector<ConditionTable> BuildConditionBreakdown(const Leaderboard& leaderboard, const std::vector<std::string>& tags,
                                                    const std::string& metric);

// The value of tags (joined with ", ") on one sequence.
std::string ConditionKey(const SequenceRecord& record, const std::vector<std::string>& tags);

}  // namespace vo::reports
