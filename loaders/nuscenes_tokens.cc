#include "loaders/nuscenes_tokens.h"

#include <algorithm>

namespace vo::nuscenes_tokens {
namespace {

struct HexTable {
  std::int8_t value[256];
  constexpr HexTable() : value() {
    for (int i = 0; i < 256; ++i) value[i] = -1;
    for (int i = 0; i < 10; ++i) value['0' + i] = static_cast<std::int8_t>(i);
    for (int i = 0; i < 6; ++i) {
      value['a' + i] = static_cast<std::int8_t>(10 + i);
      value['A' + i] = static_cast<std::int8_t>(10 + i);
    }
  }
};
constexpr HexTable kHex;

int HexValue(char c) { return kHex.value[static_cast<unsigned char>(c)]; }

}  // namespace

TokenKey ParseToken(std::string_view text, const json_rows::RowContext& context, std::string_view field) {
  TokenKey key;
  if (text.empty() || text.size() > 64) {
    context.Fail("field '" + std::string(field) + "' is '" + std::string(text.substr(0, 80)) +
                 "'; expected a token of 1 to 64 hex digits");
  }
  for (std::size_t i = 0; i < text.size(); ++i) {
    const int v = HexValue(text[i]);
    if (v < 0) {
      context.Fail("field '" + std::string(field) + "' is '" + std::string(text.substr(0, 80)) +
                   "'; expected a token of hex digits");
    }
    key.w[i / 16] = (key.w[i / 16] << 4) | static_cast<std::uint64_t>(v);
  }
  key.digits = static_cast<std::uint32_t>(text.size());
  return key;
}

std::string TokenText(const TokenKey& key) {
  static const char* digits = "0123456789abcdef";
  std::string text;
  for (std::uint32_t i = 0; i < key.digits; ++i) {
    const std::uint32_t in_word = std::min<std::uint32_t>(16, key.digits - (i / 16) * 16);
    const std::uint32_t shift = 4 * (in_word - 1 - i % 16);
    text.push_back(digits[(key.w[i / 16] >> shift) & 0xF]);
  }
  return text;
}

}  // namespace vo::nuscenes_tokens
