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
// numbers right-aligned.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) : header_(std::move(header)) {}
  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  void AddSeparator() { rows_.emplace_back(); }
  std::string Render() const;

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;  // an empty row is a separator
};

}  // namespace vo::cli
