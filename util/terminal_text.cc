#include "util/terminal_text.h"

#include <cstdint>

namespace vo {
namespace {

// Length of the valid UTF-8 sequence starting at text[i] (1 for ASCII), or 0
// when the bytes there are not valid UTF-8 (stray continuation byte, overlong
// form, surrogate, beyond U+10FFFF, truncated).
std::size_t Utf8Length(std::string_view text, std::size_t i, std::uint32_t* code_point) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char lead = byte(i);
  if (lead < 0x80) {
    *code_point = lead;
    return 1;
  }
  std::size_t length = 0;
  std::uint32_t value = 0;
  std::uint32_t minimum = 0;
  if ((lead & 0xE0) == 0xC0) {
    length = 2, value = lead & 0x1Fu, minimum = 0x80;
  } else if ((lead & 0xF0) == 0xE0) {
    length = 3, value = lead & 0x0Fu, minimum = 0x800;
  } else if ((lead & 0xF8) == 0xF0) {
    length = 4, value = lead & 0x07u, minimum = 0x10000;
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    value = (value << 6) | (byte(i + k) & 0x3Fu);
  }
  if (value < minimum || value > 0x10FFFF || (value >= 0xD800 && value <= 0xDFFF)) return 0;
  *code_point = value;
  return length;
}

bool IsControl(std::uint32_t code_point, bool keep_newlines) {
  if (keep_newlines && (code_point == '\n' || code_point == '\r' || code_point == '\t')) return false;
  return code_point < 0x20 || (code_point >= 0x7F && code_point <= 0x9F);
}

void AppendHex(std::string* out, unsigned char byte) {
  static const char kDigits[] = "0123456789abcdef";
  *out += "\\x";
  *out += kDigits[byte >> 4];
  *out += kDigits[byte & 0xF];
}

}  // namespace

bool IsCleanText(std::string_view text, bool keep_newlines) {
  for (std::size_t i = 0; i < text.size();) {
    std::uint32_t code_point = 0;
    const std::size_t length = Utf8Length(text, i, &code_point);
    if (length == 0 || IsControl(code_point, keep_newlines)) return false;
    i += length;
  }
  return true;
}

std::string EscapeControlCharacters(std::string_view text, bool keep_newlines) {
  if (IsCleanText(text, keep_newlines)) return std::string(text);
  std::string out;
  out.reserve(text.size() + 16);
  for (std::size_t i = 0; i < text.size();) {
    std::uint32_t code_point = 0;
    const std::size_t length = Utf8Length(text, i, &code_point);
    if (length == 0) {
      AppendHex(&out, static_cast<unsigned char>(text[i]));
      ++i;
      continue;
    }
    if (IsControl(code_point, keep_newlines)) {
      if (code_point < 0x80) {
        AppendHex(&out, static_cast<unsigned char>(code_point));
      } else {
        out += "\\u00";  // a C1 control, written as its code point
        static const char kDigits[] = "0123456789abcdef";
        out += kDigits[(code_point >> 4) & 0xF];
        out += kDigits[code_point & 0xF];
      }
    } else {
      out.append(text.substr(i, length));
    }
    i += length;
  }
  return out;
}

}  // namespace vo
