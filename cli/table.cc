#include "cli/table.h"

#include <algorithm>

#include "metrics/scores.h"
#include "util/terminal_text.h"

namespace vo::cli {

std::string MetricHeader(const MetricDefinition& metric) {
  std::string header(metric.label);
  header.erase(std::remove(header.begin(), header.end(), ' '), header.end());
  return header;
}

TextTable::TextTable(std::vector<std::string> header) : header_(std::move(header)) {
  for (std::string& cell : header_) cell = EscapeControlCharacters(cell);
}

void TextTable::AddRow(std::vector<std::string> row) {
  for (std::string& cell : row) cell = EscapeControlCharacters(cell);
  rows_.push_back(std::move(row));
}

std::string TextTable::Render() const {
  std::vector<std::size_t> width(header_.size(), 0);
  for (std::size_t c = 0; c < header_.size(); ++c) width[c] = header_[c].size();
  for (const auto& row : rows_) {
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& row) {
    std::string out;
    for (std::size_t c = 0; c < width.size(); ++c) {
      const std::string cell = c < row.size() ? row[c] : "";
      const std::string pad(width[c] - cell.size(), ' ');
      out += c == 0 ? cell + pad : "  " + pad + cell;
    }
    return out + "\n";
  };
  std::size_t total = 0;
  for (std::size_t w : width) total += w + 2;
  const std::string rule(total > 2 ? total - 2 : 0, '-');
  std::string out = line(header_) + rule + "\n";
  for (const auto& row : rows_) out += row.empty() ? rule + "\n" : line(row);
  return out;
}

}  // namespace vo::cli
