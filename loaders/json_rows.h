#pragma once

// Streaming reader for tables stored as one JSON array of objects (the
// nuScenes layout), in bounded memory: the file is read in blocks, a cheap
// scan finds the boundaries of complete top-level objects, and each batch of
// complete objects is parsed with simdjson on-demand. Memory is one block plus
// simdjson's structural index for it, whatever the file size (1 MB blocks: the
// block stays in cache between the boundary scan and the parse). On-demand
// parsing validates the structure of every row and the values it reads;
// fields a callback skips are not checked further. Internal to vo_loaders (it
// exposes simdjson types: a target that includes it links simdjson::simdjson
// too, for the same compile definitions).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <simdjson.h>

namespace vo::json_rows {

// Where a row is, for error messages. The line number is found only when an
// error is reported (by rescanning the file up to the row's byte offset).
struct RowContext {
  const std::filesystem::path* file = nullptr;
  std::size_t row = 0;             // 0-based index in the array
  std::uint64_t byte_offset = 0;   // of the row's '{'

  // Throws InputError "FILE:LINE: row N: what".
  [[noreturn]] void Fail(const std::string& what) const;
};

using RowCallback = std::function<void(simdjson::ondemand::object& row, const RowContext& context)>;

// Calls `callback` once per top-level object of `file`, in file order.
// Throws InputError naming the file (and the line) when the file is missing,
// truncated, not an array of objects, or not valid JSON.
void ForEachRow(const std::filesystem::path& file, const RowCallback& callback,
                std::size_t block_bytes = std::size_t{1} << 20);

// 1-based line of `byte_offset` in `file` (0 when the file cannot be read).
std::size_t LineOfOffset(const std::filesystem::path& file, std::uint64_t byte_offset);

// Field accessors that turn simdjson errors into InputError naming the table,
// the row, its token (when known) and the field.
std::string_view GetString(simdjson::ondemand::value& value, const RowContext& context, std::string_view field);
double GetDouble(simdjson::ondemand::value& value, const RowContext& context, std::string_view field);
std::uint64_t GetUint(simdjson::ondemand::value& value, const RowContext& context, std::string_view field);
bool GetBool(simdjson::ondemand::value& value, const RowContext& context, std::string_view field);
// A field's key as written, without unescaping (keys with escapes do not
// match plain names; no nuScenes key has one). Fast: no copy.
std::string_view RawKey(simdjson::ondemand::field& field, const RowContext& context);
// A string value as written, for tokens: no copy, and InputError when it has
// a backslash escape (tokens are hex digits).
std::string_view GetRawString(simdjson::ondemand::value& value, const RowContext& context, std::string_view field);
// The number's text exactly as written (no surrounding whitespace).
std::string_view GetNumberText(simdjson::ondemand::value& value, const RowContext& context, std::string_view field);
// An array of exactly `count` numbers.
void GetDoubles(simdjson::ondemand::value& value, const RowContext& context, std::string_view field, double* out,
                std::size_t count);

}  // namespace vo::json_rows
