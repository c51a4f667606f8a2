#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "loaders/json_rows.h"

// nuScenes tokens as fixed-size keys, and the hash map the index build looks
// them up in. Internal to the nuScenes loader (loaders/nuscenes.cc); its own
// header so that the map can be read and tested on its own.
namespace vo::nuscenes_tokens {

// A token (hex, at most 64 digits: nuScenes uses 32, Lyft 64) packed into 32
// bytes, so that the big maps hold no strings.
struct TokenKey {
  std::uint64_t w[4] = {0, 0, 0, 0};
  std::uint32_t digits = 0;
  bool operator==(const TokenKey&) const = default;
};
struct TokenHash {
  std::size_t operator()(const TokenKey& k) const {
    std::uint64_t h = (k.w[0] ^ (k.w[1] * 0x9E3779B97F4A7C15ull) ^ (k.w[2] * 0xC2B2AE3D27D4EB4Full) ^ k.w[3]) + k.digits;
    h ^= h >> 31;
    return static_cast<std::size_t>(h * 0x94D049BB133111EBull);
  }
};
// Open-addressing hash table from token to a small value: the ego_pose and
// sample lookups run millions of times, and node-based maps chase pointers.
// Slots are 8 bytes (hash fingerprint, entry index); entries are dense, so
// that the table touches little memory.
template <typename V>
class TokenMap {
 public:
  struct Entry {
    TokenKey first;
    V second;
  };
  void reserve(std::size_t n) {
    entries_.reserve(n);
    if (2 * n > slots_.size()) Rehash(RoundUp(2 * n));
  }
  // The entry of `key`, or nullptr; valid until the next insertion.
  const Entry* find(const TokenKey& key) const {
    if (slots_.empty()) return nullptr;
    const std::uint64_t h = TokenHash()(key);
    const std::uint64_t fingerprint = h >> 32;
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      const std::uint64_t slot = slots_[i];
      if (slot == 0) return nullptr;
      if ((slot >> 32) == fingerprint) {
        const Entry& entry = entries_[(slot & 0xFFFFFFFFu) - 1];
        if (entry.first == key) return &entry;
      }
    }
  }
  const Entry* end() const { return nullptr; }
  // Inserts (key, value) unless the key is there; returns the entry and whether it was inserted.
  std::pair<Entry*, bool> try_emplace(const TokenKey& key, const V& value) {
    if (2 * (entries_.size() + 1) > slots_.size()) Rehash(RoundUp(4 * (entries_.size() + 1)));
    const std::uint64_t h = TokenHash()(key);
    const std::uint64_t fingerprint = h >> 32;
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      const std::uint64_t slot = slots_[i];
      if (slot == 0) {
        entries_.push_back(Entry{key, value});
        slots_[i] = (fingerprint << 32) | entries_.size();
        return {&entries_.back(), true};
      }
      if ((slot >> 32) == fingerprint) {
        Entry& entry = entries_[(slot & 0xFFFFFFFFu) - 1];
        if (entry.first == key) return {&entry, false};
      }
    }
  }
  V& operator[](const TokenKey& key) { return try_emplace(key, V{}).first->second; }
  template <typename F>
  void for_each(F f) const {
    for (const Entry& entry : entries_) f(entry.first, entry.second);
  }

 private:
  static std::size_t RoundUp(std::size_t n) {
    std::size_t p = 16;
    while (p < n) p *= 2;
    return p;
  }
  void Rehash(std::size_t capacity) {
    slots_.assign(capacity, 0);
    mask_ = capacity - 1;
    for (std::size_t e = 0; e < entries_.size(); ++e) {
      const std::uint64_t h = TokenHash()(entries_[e].first);
      std::size_t i = h & mask_;
      while (slots_[i] != 0) i = (i + 1) & mask_;
      slots_[i] = ((h >> 32) << 32) | (e + 1);
    }
  }
  std::vector<Entry> entries_;
  std::vector<std::uint64_t> slots_;
  std::size_t mask_ = 0;
};

// A token's text as a key; throws through `context` (naming the row and the
// field) for an empty token, more than 64 digits or a non-hex character.
TokenKey ParseToken(std::string_view text, const json_rows::RowContext& context, std::string_view field);
// The key back as lower-case hex text.
std::string TokenText(const TokenKey& key);

}  // namespace vo::nuscenes_tokens
