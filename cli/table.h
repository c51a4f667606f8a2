#pragma once

#include <string>
#include <vector>

namespace vo {
struct MetricDefinition;
}

namespace vo::cli {

// A metric's column header in terminal tables: the label without spaces
// ("t_err[%]", "ATE[m]"), so that columns stay narrow.
std::string MetricHeader(const MetricDefinition& metric);

// A plain-text table for terminals: columns padded to their widest cell,
// numbers right-aligned. Every cell is passed through EscapeControlCharacters
// (util/terminal_text.h) as it is added: cells hold sequence ids, tags and
// reasons from datasets and methods.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header);
  void AddRow(std::vector<std::string> row);
  void AddSeparator() { rows_.emplace_back(); }
  std::string Render() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;  // an empty row is a separator
};

}  // namespace vo::cli
