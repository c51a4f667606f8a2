#include "util/did_you_mean.h"

#include <algorithm>
#include <utility>

namespace vo {
namespace {

std::string_view WithoutLeadingDashes(std::string_view s) {
  while (!s.empty() && s.front() == '-') s.remove_prefix(1);
  return s;
}

bool StartsWith(std::string_view text, std::string_view prefix) {
  return text.size() >= prefix.size() && text.substr(0, prefix.size()) == prefix;
}

}  // namespace

std::string CanonicalName(std::string_view name) {
  std::string out(name);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (c == '_') c = '-';
  }
  return out;
}

std::size_t EditDistance(std::string_view a_text, std::string_view b_text) {
  const std::string a = CanonicalName(a_text);
  const std::string b = CanonicalName(b_text);
  const std::size_t n = a.size(), m = b.size();
  // Three rows: the transposition looks two rows back.
  std::vector<std::size_t> before(m + 1), previous(m + 1), current(m + 1);
  for (std::size_t j = 0; j <= m; ++j) previous[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    current[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t substitution = previous[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      current[j] = std::min({previous[j] + 1, current[j - 1] + 1, substitution});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        current[j] = std::min(current[j], before[j - 2] + 1);
      }
    }
    std::swap(before, previous);
    std::swap(previous, current);
  }
  return previous[m];
}

std::vector<std::string> ClosestNames(std::string_view typed, const std::vector<std::string>& candidates,
                                      std::size_t max) {
  const std::string word = CanonicalName(WithoutLeadingDashes(typed));
  const std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
  std::vector<std::pair<std::size_t, std::size_t>> scored;  // (distance, candidate index)
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const std::string name = CanonicalName(WithoutLeadingDashes(candidates[i]));
    if (name.empty() || word.empty()) continue;
    const std::size_t d = EditDistance(word, name);
    const bool prefix = std::min(word.size(), name.size()) >= 3 && (StartsWith(word, name) || StartsWith(name, word));
    if (d <= limit || prefix) scored.emplace_back(d, i);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (const auto& [d, i] : scored) {
    if (out.size() == max) break;
    if (std::find(out.begin(), out.end(), candidates[i]) == out.end()) out.push_back(candidates[i]);
  }
  return out;
}

std::string JoinAlternatives(const std::vector<std::string>& names, std::string_view last) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " " + std::string(last) + " " : ", ";
    out += names[i];
  }
  return out;
}

std::string DidYouMean(std::string_view typed, const std::vector<std::string>& candidates, bool quote) {
  std::vector<std::string> close = ClosestNames(typed, candidates);
  if (close.empty()) return "";
  if (quote) {
    for (std::string& c : close) c = "'" + c + "'";
  }
  return "did you mean " + JoinAlternatives(close) + "?";
}

std::string ExpectedNames(std::string_view typed, const std::vector<std::string>& known) {
  std::string message = "expected " + (known.empty() ? std::string("(none known)") : JoinAlternatives(known));
  const std::string hint = DidYouMean(typed, known);
  if (!hint.empty()) message += "; " + hint;
  return message;
}

std::string UnknownNameMessage(std::string_view what, std::string_view typed, const std::vector<std::string>& known) {
  return "unknown " + std::string(what) + " '" + std::string(typed) + "'; " + ExpectedNames(typed, known);
}

}  // namespace vo
