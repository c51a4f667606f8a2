#include "benchmark/store/store_location.h"

#include <cctype>
#include <vector>

namespace vo::store {
namespace {

// [begin, end) of the password in the URL's user info, or npos.
std::pair<std::size_t, std::size_t> UserInfoPassword(const std::string& url) {
  const std::size_t scheme = url.find("://");
  if (scheme == std::string::npos) return {std::string::npos, std::string::npos};
  const std::size_t start = scheme + 3;
  // The authority ends at the first '/', '?' or '#'; a password may hold
  // none of them unescaped, but may hold '@' only escaped, so the last '@'
  // of the authority ends the user info.
  const std::size_t authority_end = url.find_first_of("/?#", start);
  const std::size_t at = url.rfind('@', authority_end == std::string::npos ? std::string::npos : authority_end - 1);
  if (at == std::string::npos || at < start) return {std::string::npos, std::string::npos};
  const std::size_t colon = url.find(':', start);
  if (colon == std::string::npos || colon > at) return {std::string::npos, std::string::npos};
  return {colon + 1, at};
}

// [begin, end) of each password=VALUE value in the query.
std::vector<std::pair<std::size_t, std::size_t>> QueryPasswords(const std::string& url) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  const std::size_t query = url.find('?');
  if (query == std::string::npos) return out;
  std::size_t pos = query + 1;
  while (pos < url.size()) {
    std::size_t end = url.find('&', pos);
    if (end == std::string::npos) end = url.size();
    const std::string key = "password=";
    if (url.compare(pos, key.size(), key) == 0) out.emplace_back(pos + key.size(), end);
    pos = end + 1;
  }
  return out;
}

std::string PercentDecode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// Any scheme://..., so that a mistyped scheme is masked too.
bool LooksLikeUrl(const std::string& text) { return text.find("://") != std::string::npos; }

std::vector<std::string> Passwords(const std::string& url) {
  std::vector<std::string> out;
  if (!LooksLikeUrl(url)) return out;
  const auto [b, e] = UserInfoPassword(url);
  if (b != std::string::npos && e > b) out.push_back(url.substr(b, e - b));
  for (const auto& [qb, qe] : QueryPasswords(url)) {
    if (qe > qb) out.push_back(url.substr(qb, qe - qb));
  }
  return out;
}

void ReplaceAll(std::string& text, const std::string& what) {
  if (what.empty()) return;
  for (std::size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 3)) {
    text.replace(pos, what.size(), "***");
  }
}

}  // namespace

bool IsPostgresUrl(const std::string& location) {
  return location.rfind("postgresql://", 0) == 0 || location.rfind("postgres://", 0) == 0;
}

std::string MaskPassword(const std::string& location) {
  if (!LooksLikeUrl(location)) return location;
  std::string out = location;
  // Right to left, so that earlier offsets stay valid.
  std::vector<std::pair<std::size_t, std::size_t>> spans = QueryPasswords(location);
  const auto user_info = UserInfoPassword(location);
  if (user_info.first != std::string::npos) spans.insert(spans.begin(), user_info);
  for (auto it = spans.rbegin(); it != spans.rend(); ++it) out.replace(it->first, it->second - it->first, "***");
  return out;
}

bool HasPassword(const std::string& location) { return !Passwords(location).empty(); }

std::string RedactPassword(const std::string& text, const std::string& location) {
  std::string out = text;
  for (const std::string& p : Passwords(location)) {
    ReplaceAll(out, p);
    ReplaceAll(out, PercentDecode(p));
  }
  return out;
}

}  // namespace vo::store
