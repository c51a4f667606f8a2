#pragma once

// A small reader for Arrow IPC files (Feather V2), enough for the tables that
// Argoverse 2 ships: flat schemas of integer, floating-point, boolean and
// UTF-8 columns, one or more record batches, buffers raw or compressed with
// LZ4 frame or ZSTD. Everything else (nested, dictionary-encoded, binary,
// temporal, decimal, view types; big-endian files; Feather V1) is refused with
// an InputError naming the file, the column and the type.
//
// The flatbuffer metadata is parsed by hand: every offset, vtable and vector
// length is checked against the bytes it points into before it is used, and
// every allocation is bounded by bytes that exist (in the file or actually
// produced by the decompressor), never by a count read from a header.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace vo {

struct ArrowColumn {
  // Physical type as stored. Integers (and bools, as 0/1) land in `ints`,
  // floating point (float16 and float32 widened exactly) in `doubles`,
  // utf8/large_utf8 in `strings`. The other two vectors stay empty.
  enum class Type {
    kInt8, kInt16, kInt32, kInt64, kUInt8, kUInt16, kUInt32, kUInt64,
    kFloat16, kFloat32, kFloat64, kUtf8, kLargeUtf8, kBool
  };

  std::string name;
  Type type = Type::kInt64;
  std::vector<std::int64_t> ints;
  std::vector<double> doubles;
  std::vector<std::string> strings;
  // One entry per row; false for a null (its value slot holds 0, 0.0 or "").
  std::vector<bool> valid;
  std::int64_t null_count = 0;

  bool is_integer() const;   // any int/uint width or bool
  bool is_floating() const;  // float16/32/64
  bool is_string() const;    // utf8/large_utf8
};

// Arrow's own name for the type: "int64", "uint16", "float", "double", "utf8"...
std::string ToString(ArrowColumn::Type type);

struct ArrowTable {
  std::string source;  // the file name used in error messages
  std::size_t num_rows = 0;
  std::size_t num_record_batches = 0;
  std::vector<ArrowColumn> columns;
  // Throws InputError "SOURCE: missing column 'x'; expected one of: a, b, c".
  const ArrowColumn& Column(std::string_view name) const;
  bool HasColumn(std::string_view name) const;

  // Typed views for the common case of a required column without nulls. Each
  // throws InputError naming the file, the column and its type when the column
  // is missing, has the wrong kind of type, or holds a null.
  const std::vector<std::int64_t>& Int64Column(std::string_view name) const;  // any integer type
  const std::vector<double>& DoubleColumn(std::string_view name) const;       // float16/32/64
  const std::vector<std::string>& StringColumn(std::string_view name) const;  // utf8/large_utf8
};

// Reads a whole Arrow IPC file. Throws InputError for unreadable, malformed or
// unsupported input.
ArrowTable ReadFeather(const std::filesystem::path& path);
// Same, from bytes in memory; `name_for_errors` prefixes every message.
ArrowTable ReadFeatherBuffer(std::span<const std::uint8_t> bytes, const std::string& name_for_errors);

// Bounds on what a file may make the reader allocate. A buffer may not claim
// more than kMaxDecompressedBuffer bytes, all buffers of a file together no
// more than kMaxDecompressedTotal, and a table no more than kMaxCells values.
inline constexpr std::int64_t kArrowMaxDecompressedBuffer = std::int64_t{1} << 30;
inline constexpr std::int64_t kArrowMaxDecompressedTotal = std::int64_t{1} << 30;
inline constexpr std::int64_t kArrowMaxCells = std::int64_t{1} << 27;

}  // namespace vo
