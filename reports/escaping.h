#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "util/number_format.h"

namespace vo::reports {

// The one place where strings from datasets and methods (sequence ids,
// descriptions, method names, failure reasons) become safe for an output
// format. Writers never paste such a string without one of these.
std::string EscapeHtml(std::string_view text);      // & < > " ' ; newlines kept (inside <pre>) or as is
std::string EscapeLatex(std::string_view text);     // \ { } $ & # ^ _ % ~ < > |, newlines -> space
std::string EscapeMarkdown(std::string_view text);  // table-cell safe: | \ * _ ` [ ] < > & #, newlines -> <br>
std::string EscapeCsv(std::string_view text);       // RFC 4180: quoted when it holds , " CR LF, quotes doubled
// Bytes as base64 (RFC 4648, padded): figures and images inline in HTML as
// data: URLs.
std::string EncodeBase64(std::string_view bytes);
inline std::string EncodeBase64(const std::vector<std::uint8_t>& bytes) {
  return EncodeBase64(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

// Numbers. Full: shortest text that reads back to the same double (for csv,
// json). Fixed-point text is util/number_format.h.
std::string FormatFull(double value);

}  // namespace vo::reports
