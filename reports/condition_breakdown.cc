#include "reports/condition_breakdown.h"

#include <algorithm>
#include <map>

namespace vo::reports {
namespace {

std::string TagText(const nlohmann::json& value) {
  if (value.is_string()) return value.get<std::string>();
  return value.dump();
}

std::string Tag(const nlohmann::json& tags, const char* key) {
  return tags.is_object() && tags.contains(key) ? TagText(tags[key]) : "";
}

// The value of one --by tag on a sequence: the stored tag, or for
// "condition" (when not stored) the derived one.
std::optional<std::string> TagValue(const SequenceRecord& record, const std::string& tag) {
  if (record.tags.is_object() && record.tags.contains(tag)) return TagText(record.tags[tag]);
  if (tag == kDerivedConditionTag) return DerivedCondition(record.tags);
  return std::nullopt;
}

}  // namespace

bool ConditionTable::IsBest(std::size_t row, std::size_t column) const {
  const std::optional<double>& value = cells[row][column].value;
  if (privileged[row] || !value) return false;
  for (std::size_t o = 0; o < methods.size(); ++o) {
    const std::optional<double>& other = cells[o][column].value;
    if (!privileged[o] && other && PrintedValue(*other) < PrintedValue(*value)) return false;
  }
  return true;
}

std::optional<std::string> DerivedCondition(const nlohmann::json& tags) {
  const std::string lens = Tag(tags, "lens"), time = Tag(tags, "time_of_day"), weather = Tag(tags, "weather"),
                    lighting = Tag(tags, "lighting"), road = Tag(tags, "road"), visibility = Tag(tags, "visibility"),
                    glare = Tag(tags, "glare");
  if (lens == "raindrops" || lens == "dirt" || lens == "corrupted") return "lens " + lens;
  if (time == "night" || time == "dusk" || time == "dawn") return time;
  if (weather == "rain" || weather == "snow" || weather == "fog") return weather;
  if (weather == "wet" || weather == "wet_after_rain") return std::string("wet");
  // The image-derived tags (docs/conditions.md) say the same of a frame.
  if (visibility == "fog") return visibility;
  if (lighting == "strong_light" || lighting == "low_sun" || lighting == "dark") return lighting;
  if (glare == "yes") return std::string("strong_light");
  if (road == "off_road") return road;
  if (!time.empty() || !weather.empty() || !lighting.empty() || !lens.empty() || !road.empty() ||
      !visibility.empty() || !glare.empty()) {
    return std::string("day");
  }
  return std::nullopt;
}

const std::vector<std::string>& ConditionTagKeys() {
  static const std::vector<std::string> keys = {"lens", "time_of_day", "weather", "visibility", "lighting", "glare", "road"};
  return keys;
}

std::string ConditionKey(const SequenceRecord& record, const std::vector<std::string>& tags) {
  std::string key;
  for (const std::string& tag : tags) {
    if (!key.empty()) key += ", ";
    key += TagValue(record, tag).value_or("(untagged)");
  }
  return key;
}

std::vector<ConditionTable> BuildConditionBreakdown(const Leaderboard& lb, const std::vector<std::string>& tags,
                                                    const std::string& metric) {
  std::vector<ConditionTable> tables;
  for (const std::string& dataset : lb.datasets) {
    ConditionTable table;
    table.dataset = dataset;
    table.tags = tags;
    table.metric = metric;
    bool tagged = false;
    // method -> value -> sequences
    std::map<std::string, std::map<std::string, std::vector<const SequenceRow*>>> groups;
    std::map<std::string, std::size_t> value_count;
    for (const std::string& method : lb.methods) {
      const LeaderboardRow* row = lb.Find(method, dataset);
      if (row == nullptr) continue;
      table.methods.push_back(method);
      table.privileged.push_back(row->privileged);
      auto& by_value = groups[method];
      for (const SequenceRow& s : row->per_sequence) {
        if (s.record.status != SequenceStatus::kOk) continue;
        for (const std::string& tag : tags) tagged = tagged || TagValue(s.record, tag).has_value();
        by_value[ConditionKey(s.record, tags)].push_back(&s);
      }
      for (const auto& [value, seqs] : by_value) value_count[value] = std::max(value_count[value], seqs.size());
    }
    if (!tagged) continue;
    for (const auto& [value, n] : value_count) table.values.push_back(value);
    std::stable_sort(table.values.begin(), table.values.end(),
                     [&](const std::string& a, const std::string& b) { return value_count[a] > value_count[b]; });
    for (const std::string& v : table.values) table.value_sequences.push_back(value_count[v]);
    for (const std::string& method : table.methods) {
      std::vector<ConditionCell> row;
      for (const std::string& value : table.values) {
        ConditionCell cell;
        const auto& by_value = groups[method];
        if (const auto it = by_value.find(value); it != by_value.end()) {
          cell.sequences = it->second.size();
          for (const SequenceRow* s : it->second) cell.defined += MetricOf(s->record, metric).has_value() ? 1 : 0;
          std::string note;
          const DatasetEvaluation d = AggregateRows(it->second, *lb.protocol, &note);
          cell.value = ScoreOf(d.scores, metric);
          if (!note.empty() && std::find(table.notes.begin(), table.notes.end(), method + ": " + note) == table.notes.end()) {
            table.notes.push_back(method + ": " + note);
          }
        }
        row.push_back(cell);
      }
      table.cells.push_back(std::move(row));
    }
    // One line per sequence count, not one per value.
    std::map<std::size_t, std::vector<std::string>> few;
    for (std::size_t i = 0; i < table.values.size(); ++i) {
      if (table.value_sequences[i] < kFewSequences) few[table.value_sequences[i]].push_back("'" + table.values[i] + "'");
    }
    for (const auto& [count, values] : few) {
      std::string list;
      for (std::size_t i = 0; i < values.size(); ++i) {
        list += (i == 0 ? "" : i + 1 == values.size() ? " and " : ", ") + values[i];
      }
      table.notes.push_back(list + (values.size() == 1 ? " is" : " are") + " on only " + std::to_string(count) +
                            " sequence(s)" + (values.size() == 1 ? "" : " each") + ": a small sample");
    }
    tables.push_back(std::move(table));
  }
  return tables;
}

}  // namespace vo::reports
