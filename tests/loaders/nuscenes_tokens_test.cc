#include "loaders/nuscenes_tokens.h"

#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <unordered_map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/support/fixtures.h"
#include "util/input_error.h"

namespace vo::nuscenes_tokens {
namespace {

namespace testing = vo::testing;

// A row of a real (tiny) table file: errors name the file and its line.
json_rows::RowContext Context() {
  static const std::filesystem::path file = [] {
    const std::filesystem::path f = testing::MakeTempDir("nuscenes_tokens") / "sample_data.json";
    std::ofstream(f) << "[\n{}\n]\n";
    return f;
  }();
  json_rows::RowContext c;
  c.file = &file;
  c.row = 0;
  c.byte_offset = 2;
  return c;
}

TEST(NuScenesTokens, TextRoundTripsForNuScenesAndLyftLengths) {
  // nuScenes tokens have 32 hex digits, Lyft's 64; odd lengths pack too.
  for (const std::string& text : {std::string("e3d495d4ac534d54b321f50006683844"), std::string(64, 'f'), std::string("a0b"),
                                 std::string("0")}) {
    EXPECT_EQ(TokenText(ParseToken(text, Context(), "token")), text);
  }
  // Upper case reads as the same key and prints in lower case.
  EXPECT_EQ(ParseToken("ABCDEF", Context(), "token"), ParseToken("abcdef", Context(), "token"));
  // Leading zeros are digits, not padding: "0a" and "a" are different tokens.
  EXPECT_FALSE(ParseToken("0a", Context(), "token") == ParseToken("a", Context(), "token"));
}

TEST(NuScenesTokens, BadTokensNameTheRowAndField) {
  for (const std::string& text : {std::string(""), std::string(65, 'a'), std::string("12g4")}) {
    try {
      ParseToken(text, Context(), "ego_pose_token");
      ADD_FAILURE() << "expected an error for '" << text << "'";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("field 'ego_pose_token'"));
      EXPECT_THAT(e.what(), ::testing::HasSubstr("sample_data.json"));
    }
  }
}

TEST(NuScenesTokens, MapAgreesWithStdUnorderedMap) {
  // The open-addressing map against the standard one on random tokens,
  // through several rehashes.
  std::mt19937_64 rng(5);
  TokenMap<std::uint32_t> map;
  std::unordered_map<std::string, std::uint32_t> reference;
  for (std::uint32_t i = 0; i < 20000; ++i) {
    char text[33];
    std::snprintf(text, sizeof text, "%016llx%016llx", static_cast<unsigned long long>(rng() % 5000),
                  static_cast<unsigned long long>(rng() % 3));
    const TokenKey key = ParseToken(text, Context(), "token");
    const auto [entry, inserted] = map.try_emplace(key, i);
    const auto [it, ref_inserted] = reference.try_emplace(text, i);
    EXPECT_EQ(inserted, ref_inserted);
    EXPECT_EQ(entry->second, it->second);
  }
  std::size_t entries = 0;
  map.for_each([&](const TokenKey& key, std::uint32_t value) {
    ++entries;
    EXPECT_EQ(reference.at(TokenText(key)), value);
  });
  EXPECT_EQ(entries, reference.size());
  EXPECT_EQ(map.find(ParseToken("ffffffffffffffffffffffffffffffff", Context(), "token")), map.end());
}

}  // namespace
}  // namespace vo::nuscenes_tokens
