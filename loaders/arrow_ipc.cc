#include "loaders/arrow_ipc.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <new>
#include <limits>
#include <memory>
#include <optional>

#include <lz4frame.h>
#include <zstd.h>

#include "util/input_error.h"
#include "util/input_file.h"

// Layout references: Arrow columnar format ("IPC File Format", "Encapsulated
// message format", "Compression"), format/{File,Message,Schema}.fbs for the
// field indices, and the FlatBuffers internals page for the binary layout.

namespace vo {
namespace {

static_assert(std::endian::native == std::endian::little, "the reader maps little-endian bytes directly");

using Type = ArrowColumn::Type;

[[noreturn]] void Fail(const std::string& context, const std::string& what) { throw InputError(context + ": " + what); }

template <typename T>
T Load(const std::uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

// ---------------------------------------------------------------------------
// FlatBuffers, read defensively. `context` names the file and the message so
// that an error says where the bad offset was.

class FlatBuffer;

class FbTable {
 public:
  FbTable(const FlatBuffer& fb, std::size_t pos);

  bool Has(int field) const { return FieldPos(field, 1) != 0; }
  template <typename T>
  T Scalar(int field, T default_value) const;
  std::optional<FbTable> Table(int field) const;
  std::string_view String(int field) const;  // "" when absent

  // A vector of `elem_size`-byte elements: position of element 0 and count,
  // checked to lie inside the buffer. count 0 when absent.
  struct Vec {
    std::size_t start = 0;
    std::size_t count = 0;
  };
  Vec Vector(int field, std::size_t elem_size) const;
  FbTable TableAt(const Vec& vec, std::size_t i) const;
  const std::uint8_t* ElementAt(const Vec& vec, std::size_t i, std::size_t elem_size) const;

 private:
  // Absolute position of the field's inline slot (after checking that `size`
  // bytes fit in the table), or 0 when the field is absent.
  std::size_t FieldPos(int field, std::size_t size) const;
  // Absolute position a reference field points to, with 4 bytes available there.
  std::optional<std::size_t> RefTarget(int field) const;

  const FlatBuffer* fb_;
  std::size_t pos_ = 0;
  std::size_t vtable_ = 0;
  std::size_t vtable_size_ = 0;
  std::size_t inline_size_ = 0;
};

class FlatBuffer {
 public:
  FlatBuffer(std::span<const std::uint8_t> data, std::string context) : data_(data), context_(std::move(context)) {}

  FbTable Root() const {
    Need(0, 4, "root offset");
    return FbTable(*this, Load<std::uint32_t>(data_.data()));
  }
  // Throws unless [pos, pos + size) lies inside the buffer.
  void Need(std::size_t pos, std::size_t size, const char* what) const {
    if (pos > data_.size() || size > data_.size() - pos) {
      Fail(context_, std::string(what) + " at byte " + std::to_string(pos) + " (+" + std::to_string(size) +
                         ") lies outside the " + std::to_string(data_.size()) + "-byte flatbuffer");
    }
  }
  const std::uint8_t* At(std::size_t pos) const { return data_.data() + pos; }
  std::size_t size() const { return data_.size(); }
  const std::string& context() const { return context_; }

 private:
  std::span<const std::uint8_t> data_;
  std::string context_;
};

FbTable::FbTable(const FlatBuffer& fb, std::size_t pos) : fb_(&fb), pos_(pos) {
  fb.Need(pos, 4, "table");
  const std::int64_t vtable = static_cast<std::int64_t>(pos) - Load<std::int32_t>(fb.At(pos));
  if (vtable < 0) Fail(fb.context(), "vtable of the table at byte " + std::to_string(pos) + " lies before the buffer");
  vtable_ = static_cast<std::size_t>(vtable);
  fb.Need(vtable_, 4, "vtable");
  vtable_size_ = Load<std::uint16_t>(fb.At(vtable_));
  inline_size_ = Load<std::uint16_t>(fb.At(vtable_ + 2));
  if (vtable_size_ < 4 || inline_size_ < 4) Fail(fb.context(), "malformed vtable at byte " + std::to_string(vtable_));
  fb.Need(vtable_, vtable_size_, "vtable");
  fb.Need(pos_, inline_size_, "table");
}

std::size_t FbTable::FieldPos(int field, std::size_t size) const {
  const std::size_t slot = 4 + 2 * static_cast<std::size_t>(field);
  if (slot + 2 > vtable_size_) return 0;
  const std::size_t offset = Load<std::uint16_t>(fb_->At(vtable_ + slot));
  if (offset == 0) return 0;
  if (offset < 4 || offset + size > inline_size_) {
    Fail(fb_->context(), "field " + std::to_string(field) + " of the table at byte " + std::to_string(pos_) +
                             " lies outside the table");
  }
  return pos_ + offset;
}

template <typename T>
T FbTable::Scalar(int field, T default_value) const {
  const std::size_t p = FieldPos(field, sizeof(T));
  return p == 0 ? default_value : Load<T>(fb_->At(p));
}

std::optional<std::size_t> FbTable::RefTarget(int field) const {
  const std::size_t p = FieldPos(field, 4);
  if (p == 0) return std::nullopt;
  const std::size_t target = p + Load<std::uint32_t>(fb_->At(p));
  fb_->Need(target, 4, "referenced object");
  return target;
}

std::optional<FbTable> FbTable::Table(int field) const {
  const std::optional<std::size_t> target = RefTarget(field);
  if (!target) return std::nullopt;
  return FbTable(*fb_, *target);
}

std::string_view FbTable::String(int field) const {
  const std::optional<std::size_t> target = RefTarget(field);
  if (!target) return {};
  const std::size_t length = Load<std::uint32_t>(fb_->At(*target));
  fb_->Need(*target + 4, length, "string");
  return std::string_view(reinterpret_cast<const char*>(fb_->At(*target + 4)), length);
}

FbTable::Vec FbTable::Vector(int field, std::size_t elem_size) const {
  const std::optional<std::size_t> target = RefTarget(field);
  if (!target) return {};
  const std::size_t count = Load<std::uint32_t>(fb_->At(*target));
  // count < 2^32 and elem_size <= 24, so the product cannot overflow.
  fb_->Need(*target + 4, count * elem_size, "vector");
  return {*target + 4, count};
}

FbTable FbTable::TableAt(const Vec& vec, std::size_t i) const {
  const std::size_t p = vec.start + 4 * i;
  return FbTable(*fb_, p + Load<std::uint32_t>(fb_->At(p)));
}

const std::uint8_t* FbTable::ElementAt(const Vec& vec, std::size_t i, std::size_t elem_size) const {
  return fb_->At(vec.start + i * elem_size);
}

// ---------------------------------------------------------------------------
// Schema.

// Type union tags of Schema.fbs, for error messages.
std::string TypeTagName(std::uint8_t tag) {
  static const char* const kNames[] = {"NONE",         "Null",          "Int",          "FloatingPoint", "Binary",
                                       "Utf8",         "Bool",          "Decimal",      "Date",          "Time",
                                       "Timestamp",    "Interval",      "List",         "Struct",        "Union",
                                       "FixedSizeBinary", "FixedSizeList", "Map",       "Duration",      "LargeBinary",
                                       "LargeUtf8",    "LargeList",     "RunEndEncoded", "BinaryView",   "Utf8View",
                                       "ListView",     "LargeListView"};
  if (tag < std::size(kNames)) return kNames[tag];
  return "unknown type tag " + std::to_string(tag);
}

constexpr const char* kSupportedTypes =
    "int8/16/32/64, uint8/16/32/64, float16/32/64, bool, utf8, large_utf8 (not nested, not dictionary-encoded)";

struct FieldSpec {
  std::string name;
  Type type;
};

Type ParseFieldType(const FbTable& field, const std::string& column, const std::string& context) {
  const auto type_tag = field.Scalar<std::uint8_t>(2, 0);
  const std::optional<FbTable> type = field.Table(3);
  const auto unsupported = [&](const std::string& what) -> Type {
    Fail(context, "column '" + column + "' has unsupported Arrow type " + what + "; supported: " + kSupportedTypes);
  };
  switch (type_tag) {
    case 2: {  // Int {bitWidth: int32, is_signed: bool}
      if (!type) unsupported("Int without its type table");
      const auto bits = type->Scalar<std::int32_t>(0, 0);
      const bool is_signed = type->Scalar<std::uint8_t>(1, 0) != 0;
      switch (bits) {
        case 8: return is_signed ? Type::kInt8 : Type::kUInt8;
        case 16: return is_signed ? Type::kInt16 : Type::kUInt16;
        case 32: return is_signed ? Type::kInt32 : Type::kUInt32;
        case 64: return is_signed ? Type::kInt64 : Type::kUInt64;
        default: return unsupported("Int with bitWidth " + std::to_string(bits));
      }
    }
    case 3: {  // FloatingPoint {precision: HALF, SINGLE, DOUBLE}
      if (!type) unsupported("FloatingPoint without its type table");
      switch (type->Scalar<std::int16_t>(0, 0)) {
        case 0: return Type::kFloat16;
        case 1: return Type::kFloat32;
        case 2: return Type::kFloat64;
        default: return unsupported("FloatingPoint with precision " + std::to_string(type->Scalar<std::int16_t>(0, 0)));
      }
    }
    case 5: return Type::kUtf8;
    case 6: return Type::kBool;
    case 20: return Type::kLargeUtf8;
    default: return unsupported(TypeTagName(type_tag));
  }
}

std::vector<FieldSpec> ParseSchema(const FbTable& schema, const std::string& context) {
  if (schema.Scalar<std::int16_t>(0, 0) != 0) Fail(context, "big-endian Arrow file; expected little-endian");
  const FbTable::Vec fields = schema.Vector(1, 4);
  std::vector<FieldSpec> specs;
  specs.reserve(fields.count);
  for (std::size_t i = 0; i < fields.count; ++i) {
    const FbTable field = schema.TableAt(fields, i);
    std::string name(field.String(0));
    if (field.Has(4)) {
      Fail(context, "column '" + name + "' is dictionary-encoded; supported: " + kSupportedTypes);
    }
    const Type type = ParseFieldType(field, name, context);
    for (const FieldSpec& other : specs) {
      if (other.name == name) Fail(context, "column name '" + name + "' appears twice; expected unique column names");
    }
    specs.push_back({std::move(name), type});
  }
  return specs;
}

// ---------------------------------------------------------------------------
// Record batches.

struct Block {
  std::int64_t offset = 0;
  std::int32_t metadata_length = 0;
  std::int64_t body_length = 0;
};

// Where the bytes come from: a span in memory (ReadFeatherBuffer, the fuzzer)
// or a file read by offset (ReadFeather), so that a file's footer is checked
// before its body is read, and only the buffers that are decoded are read, one
// at a time: memory follows what is decoded, never the file's size.
class ByteSource {
 public:
  virtual ~ByteSource() = default;
  virtual std::uint64_t size() const = 0;
  // Bytes [offset, offset + count), which the caller has checked lie inside
  // size(); `storage` holds them when they had to be read.
  virtual std::span<const std::uint8_t> Read(std::uint64_t offset, std::size_t count,
                                             std::vector<std::uint8_t>& storage) const = 0;
};

class MemorySource final : public ByteSource {
 public:
  explicit MemorySource(std::span<const std::uint8_t> bytes) : bytes_(bytes) {}
  std::uint64_t size() const override { return bytes_.size(); }
  std::span<const std::uint8_t> Read(std::uint64_t offset, std::size_t count,
                                     std::vector<std::uint8_t>&) const override {
    return bytes_.subspan(static_cast<std::size_t>(offset), count);
  }

 private:
  std::span<const std::uint8_t> bytes_;
};

class FileSource final : public ByteSource {
 public:
  explicit FileSource(ReadableFile file) : file_(std::move(file)) {}
  std::uint64_t size() const override { return file_.size(); }
  std::span<const std::uint8_t> Read(std::uint64_t offset, std::size_t count,
                                     std::vector<std::uint8_t>& storage) const override {
    storage.resize(count);
    file_.ReadAt(offset, storage.data(), count);
    return storage;
  }

 private:
  ReadableFile file_;
};

struct BatchMeta {
  std::int64_t length = 0;
  std::vector<std::pair<std::int64_t, std::int64_t>> nodes;    // length, null_count
  std::vector<std::pair<std::int64_t, std::int64_t>> buffers;  // offset, length (relative to the body)
  int codec = -1;                                              // -1 none, 0 LZ4_FRAME, 1 ZSTD
  const ByteSource* source = nullptr;
  std::uint64_t body_offset = 0;  // in the source
  std::string context;
};

std::size_t BuffersPerField(Type type) { return (type == Type::kUtf8 || type == Type::kLargeUtf8) ? 3 : 2; }

BatchMeta ParseRecordBatch(const ByteSource& bytes, std::size_t data_end, const Block& block, std::size_t index,
                           const std::vector<FieldSpec>& fields, const std::string& source) {
  BatchMeta meta;
  meta.context = source + ": record batch " + std::to_string(index);
  const std::int64_t end = static_cast<std::int64_t>(data_end);
  if (block.offset < 8 || block.offset > end || block.metadata_length < 8 || block.body_length < 0 ||
      block.metadata_length > end - block.offset || block.body_length > end - block.offset - block.metadata_length) {
    Fail(meta.context, "block (offset " + std::to_string(block.offset) + ", metadata " +
                           std::to_string(block.metadata_length) + " bytes, body " + std::to_string(block.body_length) +
                           " bytes) does not lie inside the " + std::to_string(data_end) + " bytes before the footer");
  }
  const auto start = static_cast<std::size_t>(block.offset);
  const auto metadata_length = static_cast<std::size_t>(block.metadata_length);
  // The block's metadata, relative positions from here on.
  std::vector<std::uint8_t> storage;
  const std::span<const std::uint8_t> metadata = bytes.Read(start, metadata_length, storage);
  // Encapsulated message: 0xFFFFFFFF, int32 flatbuffer size, flatbuffer; streams
  // before Arrow 0.15 omit the continuation marker.
  std::size_t fb_start = 4;
  std::int32_t fb_size = Load<std::int32_t>(metadata.data());
  if (Load<std::uint32_t>(metadata.data()) == 0xFFFFFFFFu) {
    fb_start = 8;
    fb_size = Load<std::int32_t>(metadata.data() + 4);
  }
  if (fb_size <= 0 || static_cast<std::size_t>(fb_size) > metadata_length - fb_start) {
    Fail(meta.context, "message metadata size " + std::to_string(fb_size) + " does not fit the block's " +
                           std::to_string(metadata_length) + " metadata bytes");
  }
  const FlatBuffer fb(metadata.subspan(fb_start, static_cast<std::size_t>(fb_size)), meta.context + " metadata");
  const FbTable message = fb.Root();
  const auto header_type = message.Scalar<std::uint8_t>(1, 0);
  if (header_type != 3) {
    Fail(meta.context, "message header type " + std::to_string(header_type) + "; expected 3 (RecordBatch)");
  }
  if (message.Scalar<std::int64_t>(3, 0) != block.body_length) {
    Fail(meta.context, "message body length " + std::to_string(message.Scalar<std::int64_t>(3, 0)) +
                           " differs from the footer's " + std::to_string(block.body_length));
  }
  const std::optional<FbTable> batch = message.Table(2);
  if (!batch) Fail(meta.context, "RecordBatch header missing");
  meta.source = &bytes;
  meta.body_offset = start + metadata_length;

  meta.length = batch->Scalar<std::int64_t>(0, 0);
  if (meta.length < 0 || meta.length > kArrowMaxCells) {
    Fail(meta.context, "row count " + std::to_string(meta.length) + "; expected 0.." + std::to_string(kArrowMaxCells));
  }
  const FbTable::Vec nodes = batch->Vector(1, 16);
  const FbTable::Vec buffers = batch->Vector(2, 16);
  if (nodes.count != fields.size()) {
    Fail(meta.context, std::to_string(nodes.count) + " field nodes; expected one per column (" +
                           std::to_string(fields.size()) + ")");
  }
  std::size_t expected_buffers = 0;
  for (const FieldSpec& f : fields) expected_buffers += BuffersPerField(f.type);
  if (buffers.count != expected_buffers) {
    Fail(meta.context, std::to_string(buffers.count) + " buffers; expected " + std::to_string(expected_buffers) +
                           " for these column types");
  }
  for (std::size_t i = 0; i < nodes.count; ++i) {
    const std::uint8_t* p = batch->ElementAt(nodes, i, 16);
    const auto length = Load<std::int64_t>(p);
    const auto null_count = Load<std::int64_t>(p + 8);
    if (length != meta.length || null_count < 0 || null_count > length) {
      Fail(meta.context, "column '" + fields[i].name + "' node has length " + std::to_string(length) + " and " +
                             std::to_string(null_count) + " nulls; expected length " + std::to_string(meta.length) +
                             " and 0..length nulls");
    }
    meta.nodes.emplace_back(length, null_count);
  }
  for (std::size_t i = 0; i < buffers.count; ++i) {
    const std::uint8_t* p = batch->ElementAt(buffers, i, 16);
    const auto offset = Load<std::int64_t>(p);
    const auto length = Load<std::int64_t>(p + 8);
    if (offset < 0 || length < 0 || offset > block.body_length || length > block.body_length - offset) {
      Fail(meta.context, "buffer " + std::to_string(i) + " (offset " + std::to_string(offset) + ", length " +
                             std::to_string(length) + ") lies outside the " + std::to_string(block.body_length) +
                             "-byte body");
    }
    meta.buffers.emplace_back(offset, length);
  }
  if (const std::optional<FbTable> compression = batch->Table(3)) {
    const auto codec = compression->Scalar<std::int8_t>(0, 0);
    const auto method = compression->Scalar<std::int8_t>(1, 0);
    if ((codec != 0 && codec != 1) || method != 0) {
      Fail(meta.context, "body compression codec " + std::to_string(codec) + ", method " + std::to_string(method) +
                             "; expected codec 0 (LZ4_FRAME) or 1 (ZSTD) with method 0 (BUFFER)");
    }
    meta.codec = codec;
  }
  if (batch->Vector(4, 8).count != 0) Fail(meta.context, "variadic buffer counts present; expected none");
  return meta;
}

// ---------------------------------------------------------------------------
// Buffer decompression. The output grows only as the decoder produces bytes,
// so a forged uncompressed length costs nothing until real data backs it.

template <typename Step>
std::vector<std::uint8_t> Decompress(std::span<const std::uint8_t> src, std::size_t expected, const char* codec_name,
                                     const std::string& context, Step step) {
  std::vector<std::uint8_t> out(std::min(expected, 4 * src.size() + 65536));
  std::size_t produced = 0;
  std::size_t consumed = 0;
  for (;;) {
    if (produced == out.size()) {
      if (out.size() > expected) break;  // one byte past the declared size: caught below
      out.resize(std::min(expected + 1, std::max<std::size_t>(2 * out.size(), 65536)));
    }
    std::size_t dst_size = out.size() - produced;
    std::size_t src_size = src.size() - consumed;
    std::string error;
    const bool done = step(out.data() + produced, &dst_size, src.data() + consumed, &src_size, &error);
    if (!error.empty()) Fail(context, std::string(codec_name) + " data is corrupt (" + error + ")");
    produced += dst_size;
    consumed += src_size;
    if (done) break;
    if (dst_size == 0 && src_size == 0 && produced < out.size()) {
      Fail(context, std::string(codec_name) + " frame is truncated");
    }
  }
  if (produced > expected) {
    Fail(context, std::string(codec_name) + " frame decompresses to more bytes than the " + std::to_string(expected) +
                      " the buffer prefix declares");
  }
  if (produced != expected) {
    Fail(context, std::string(codec_name) + " frame decompresses to " + std::to_string(produced) +
                      " bytes; the buffer prefix declares " + std::to_string(expected));
  }
  if (consumed != src.size()) {
    Fail(context, std::to_string(src.size() - consumed) + " bytes follow the " + codec_name + " frame in the buffer");
  }
  out.resize(produced);
  return out;
}

std::vector<std::uint8_t> DecompressLz4(std::span<const std::uint8_t> src, std::size_t expected,
                                        const std::string& context) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) Fail(context, "cannot create an LZ4 decoder");
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> dctx(raw, LZ4F_freeDecompressionContext);
  return Decompress(src, expected, "LZ4", context,
                    [&](std::uint8_t* dst, std::size_t* dst_size, const std::uint8_t* in, std::size_t* in_size,
                        std::string* error) {
                      const std::size_t ret = LZ4F_decompress(dctx.get(), dst, dst_size, in, in_size, nullptr);
                      if (LZ4F_isError(ret)) {
                        *error = LZ4F_getErrorName(ret);
                        return true;
                      }
                      return ret == 0;
                    });
}

std::vector<std::uint8_t> DecompressZstd(std::span<const std::uint8_t> src, std::size_t expected,
                                         const std::string& context) {
  const std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(), ZSTD_freeDCtx);
  if (!dctx) Fail(context, "cannot create a ZSTD decoder");
  return Decompress(src, expected, "ZSTD", context,
                    [&](std::uint8_t* dst, std::size_t* dst_size, const std::uint8_t* in, std::size_t* in_size,
                        std::string* error) {
                      ZSTD_outBuffer output{dst, *dst_size, 0};
                      ZSTD_inBuffer input{in, *in_size, 0};
                      const std::size_t ret = ZSTD_decompressStream(dctx.get(), &output, &input);
                      *dst_size = output.pos;
                      *in_size = input.pos;
                      if (ZSTD_isError(ret)) {
                        *error = ZSTD_getErrorName(ret);
                        return true;
                      }
                      return ret == 0;
                    });
}

// The bytes of one buffer: a view into the file, or into `storage` when the
// batch is compressed.
class BufferReader {
 public:
  BufferReader(const BatchMeta& meta, std::int64_t* decompressed_total)
      : meta_(meta), decompressed_total_(decompressed_total) {}

  std::span<const std::uint8_t> Get(std::size_t index, const std::string& column, const char* role) {
    const auto [offset, length] = meta_.buffers[index];
    const std::string context = meta_.context + ", column '" + column + "', " + role + " buffer";
    // Raw buffers are bounded like decompressed ones: they are read into memory.
    if (length > kArrowMaxDecompressedBuffer) {
      Fail(context, std::to_string(length) + " bytes; expected at most " + std::to_string(kArrowMaxDecompressedBuffer));
    }
    storage_.emplace_back();
    const std::span<const std::uint8_t> raw = meta_.source->Read(
        meta_.body_offset + static_cast<std::uint64_t>(offset), static_cast<std::size_t>(length), storage_.back());
    if (meta_.codec < 0 || raw.empty()) return raw;
    if (raw.size() < 8) Fail(context, std::to_string(raw.size()) + " bytes; a compressed buffer needs an 8-byte length");
    const auto declared = Load<std::int64_t>(raw.data());
    if (declared == -1) return raw.subspan(8);
    if (declared < 0 || declared > kArrowMaxDecompressedBuffer ||
        declared > kArrowMaxDecompressedTotal - *decompressed_total_) {
      Fail(context, "declared uncompressed length " + std::to_string(declared) + "; expected -1 or 0.." +
                        std::to_string(std::min(kArrowMaxDecompressedBuffer,
                                                kArrowMaxDecompressedTotal - *decompressed_total_)));
    }
    *decompressed_total_ += declared;
    const auto expected = static_cast<std::size_t>(declared);
    storage_.push_back(meta_.codec == 0 ? DecompressLz4(raw.subspan(8), expected, context)
                                        : DecompressZstd(raw.subspan(8), expected, context));
    return storage_.back();
  }

 private:
  const BatchMeta& meta_;
  std::int64_t* decompressed_total_;
  std::vector<std::vector<std::uint8_t>> storage_;
};

std::size_t TypeWidth(Type type) {
  switch (type) {
    case Type::kInt8: case Type::kUInt8: return 1;
    case Type::kInt16: case Type::kUInt16: case Type::kFloat16: return 2;
    case Type::kInt32: case Type::kUInt32: case Type::kFloat32: return 4;
    case Type::kInt64: case Type::kUInt64: case Type::kFloat64: return 8;
    case Type::kUtf8: case Type::kLargeUtf8: case Type::kBool: return 0;
  }
  return 0;
}

double DoubleFromFloat16(std::uint16_t h) {
  const int exponent = (h >> 10) & 0x1f;
  const int mantissa = h & 0x3ff;
  double value = 0;
  if (exponent == 0) {
    value = std::ldexp(mantissa, -24);  // subnormal: mantissa * 2^-24
  } else if (exponent == 31) {
    value = mantissa == 0 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  } else {
    value = std::ldexp(mantissa + 1024, exponent - 25);  // (1 + m/1024) * 2^(e-15)
  }
  return (h & 0x8000) != 0 ? -value : value;
}

bool IsValidUtf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1Fu;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0Fu;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07u;
    } else {
      return false;
    }
    if (s.size() - i <= n) return false;  // needs n continuation bytes
    for (std::size_t k = 1; k <= n; ++k) {
      const auto cc = static_cast<unsigned char>(s[i + k]);
      if ((cc & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (cc & 0x3Fu);
    }
    // Reject overlong forms, surrogates and values past U+10FFFF.
    static constexpr std::uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
    if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += n + 1;
  }
  return true;
}

void DecodeColumn(const BatchMeta& meta, std::size_t field_index, std::size_t first_buffer, BufferReader& reader,
                  ArrowColumn& column) {
  const auto n = static_cast<std::size_t>(meta.length);
  const std::int64_t null_count = meta.nodes[field_index].second;
  const std::string& name = column.name;
  const std::string context = meta.context + ", column '" + name + "' (" + ToString(column.type) + ")";
  const std::size_t bitmap_bytes = (n + 7) / 8;

  // Validity bitmap, LSB first; may be empty when there are no nulls.
  const std::span<const std::uint8_t> validity = reader.Get(first_buffer, name, "validity");
  std::vector<bool> valid(n, true);
  if (!validity.empty() || null_count != 0) {
    if (validity.size() < bitmap_bytes) {
      Fail(context, "validity bitmap has " + std::to_string(validity.size()) + " bytes; expected at least " +
                        std::to_string(bitmap_bytes) + " for " + std::to_string(n) + " rows");
    }
    std::int64_t nulls = 0;
    for (std::size_t i = 0; i < n; ++i) {
      valid[i] = ((validity[i / 8] >> (i % 8)) & 1) != 0;
      nulls += valid[i] ? 0 : 1;
    }
    if (nulls != null_count) {
      Fail(context, "validity bitmap marks " + std::to_string(nulls) + " nulls; the field node declares " +
                        std::to_string(null_count));
    }
  }
  column.valid.insert(column.valid.end(), valid.begin(), valid.end());
  column.null_count += null_count;

  const Type type = column.type;
  if (type == Type::kUtf8 || type == Type::kLargeUtf8) {
    const std::size_t width = type == Type::kUtf8 ? 4 : 8;
    const std::span<const std::uint8_t> offsets = reader.Get(first_buffer + 1, name, "offsets");
    const std::span<const std::uint8_t> data = reader.Get(first_buffer + 2, name, "data");
    if (n == 0) return;
    if (offsets.size() / width < n + 1) {
      Fail(context, "offsets buffer has " + std::to_string(offsets.size()) + " bytes; expected " +
                        std::to_string((n + 1) * width) + " for " + std::to_string(n) + " rows");
    }
    const auto offset_at = [&](std::size_t i) -> std::int64_t {
      return width == 4 ? Load<std::int32_t>(offsets.data() + 4 * i) : Load<std::int64_t>(offsets.data() + 8 * i);
    };
    std::int64_t previous = offset_at(0);
    if (previous < 0 || offset_at(n) > static_cast<std::int64_t>(data.size())) {
      Fail(context, "string offsets run from " + std::to_string(previous) + " to " + std::to_string(offset_at(n)) +
                        "; expected them inside the " + std::to_string(data.size()) + "-byte data buffer");
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::int64_t next = offset_at(i + 1);
      if (next < previous || next > static_cast<std::int64_t>(data.size())) {
        Fail(context, "string offset " + std::to_string(i + 1) + " is " + std::to_string(next) +
                          "; expected non-decreasing offsets inside the data buffer");
      }
      if (valid[i]) {
        std::string value(reinterpret_cast<const char*>(data.data()) + previous,
                          static_cast<std::size_t>(next - previous));
        if (!IsValidUtf8(value)) Fail(context, "row " + std::to_string(i) + " is not valid UTF-8");
        column.strings.push_back(std::move(value));
      } else {
        column.strings.emplace_back();
      }
      previous = next;
    }
    return;
  }

  const std::span<const std::uint8_t> values = reader.Get(first_buffer + 1, name, "values");
  if (type == Type::kBool) {
    if (values.size() < bitmap_bytes) {
      Fail(context, "values bitmap has " + std::to_string(values.size()) + " bytes; expected " +
                        std::to_string(bitmap_bytes) + " for " + std::to_string(n) + " rows");
    }
    for (std::size_t i = 0; i < n; ++i) {
      column.ints.push_back(valid[i] ? (values[i / 8] >> (i % 8)) & 1 : 0);
    }
    return;
  }
  const std::size_t width = TypeWidth(type);
  if (values.size() / width < n) {
    Fail(context, "values buffer has " + std::to_string(values.size()) + " bytes; expected " +
                      std::to_string(n * width) + " for " + std::to_string(n) + " rows");
  }
  const std::uint8_t* p = values.data();
  for (std::size_t i = 0; i < n; ++i, p += width) {
    if (!valid[i]) {
      if (column.is_floating()) {
        column.doubles.push_back(0.0);
      } else {
        column.ints.push_back(0);
      }
      continue;
    }
    switch (type) {
      case Type::kInt8: column.ints.push_back(Load<std::int8_t>(p)); break;
      case Type::kInt16: column.ints.push_back(Load<std::int16_t>(p)); break;
      case Type::kInt32: column.ints.push_back(Load<std::int32_t>(p)); break;
      case Type::kInt64: column.ints.push_back(Load<std::int64_t>(p)); break;
      case Type::kUInt8: column.ints.push_back(Load<std::uint8_t>(p)); break;
      case Type::kUInt16: column.ints.push_back(Load<std::uint16_t>(p)); break;
      case Type::kUInt32: column.ints.push_back(Load<std::uint32_t>(p)); break;
      case Type::kUInt64: {
        const auto v = Load<std::uint64_t>(p);
        if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
          Fail(context, "row " + std::to_string(i) + " holds " + std::to_string(v) + "; expected at most 2^63-1");
        }
        column.ints.push_back(static_cast<std::int64_t>(v));
        break;
      }
      case Type::kFloat16: column.doubles.push_back(DoubleFromFloat16(Load<std::uint16_t>(p))); break;
      case Type::kFloat32: column.doubles.push_back(Load<float>(p)); break;
      case Type::kFloat64: column.doubles.push_back(Load<double>(p)); break;
      case Type::kUtf8: case Type::kLargeUtf8: case Type::kBool: break;  // handled above
    }
  }
}

}  // namespace

bool ArrowColumn::is_integer() const { return !is_floating() && !is_string(); }
bool ArrowColumn::is_floating() const {
  return type == Type::kFloat16 || type == Type::kFloat32 || type == Type::kFloat64;
}
bool ArrowColumn::is_string() const { return type == Type::kUtf8 || type == Type::kLargeUtf8; }

std::string ToString(ArrowColumn::Type type) {
  switch (type) {
    case Type::kInt8: return "int8";
    case Type::kInt16: return "int16";
    case Type::kInt32: return "int32";
    case Type::kInt64: return "int64";
    case Type::kUInt8: return "uint8";
    case Type::kUInt16: return "uint16";
    case Type::kUInt32: return "uint32";
    case Type::kUInt64: return "uint64";
    case Type::kFloat16: return "float16";
    case Type::kFloat32: return "float32";
    case Type::kFloat64: return "float64";
    case Type::kUtf8: return "utf8";
    case Type::kLargeUtf8: return "large_utf8";
    case Type::kBool: return "bool";
  }
  return "unknown";
}

bool ArrowTable::HasColumn(std::string_view name) const {
  return std::any_of(columns.begin(), columns.end(), [&](const ArrowColumn& c) { return c.name == name; });
}

const ArrowColumn& ArrowTable::Column(std::string_view name) const {
  for (const ArrowColumn& column : columns) {
    if (column.name == name) return column;
  }
  std::string names;
  for (const ArrowColumn& column : columns) names += (names.empty() ? "" : ", ") + column.name;
  throw InputError(source + ": missing column '" + std::string(name) + "'; expected one of: " +
                   (names.empty() ? "(no columns)" : names));
}

namespace {

const ArrowColumn& TypedColumn(const ArrowTable& table, std::string_view name, bool ok_type(const ArrowColumn&),
                               const char* expected) {
  const ArrowColumn& column = table.Column(name);
  if (!ok_type(column)) {
    throw InputError(table.source + ": column '" + column.name + "' has type " + ToString(column.type) +
                     "; expected " + expected);
  }
  if (column.null_count != 0) {
    const auto row = std::find(column.valid.begin(), column.valid.end(), false) - column.valid.begin();
    throw InputError(table.source + ": column '" + column.name + "' is null in row " + std::to_string(row) +
                     "; expected a value in every row");
  }
  return column;
}

}  // namespace

const std::vector<std::int64_t>& ArrowTable::Int64Column(std::string_view name) const {
  return TypedColumn(*this, name, [](const ArrowColumn& c) { return c.is_integer(); }, "an integer type").ints;
}
const std::vector<double>& ArrowTable::DoubleColumn(std::string_view name) const {
  return TypedColumn(*this, name, [](const ArrowColumn& c) { return c.is_floating(); }, "a floating-point type")
      .doubles;
}
const std::vector<std::string>& ArrowTable::StringColumn(std::string_view name) const {
  return TypedColumn(*this, name, [](const ArrowColumn& c) { return c.is_string(); }, "utf8 or large_utf8").strings;
}

namespace {

ArrowTable ReadArrowTable(const ByteSource& bytes, const std::string& source) {
  static constexpr char kMagic[] = {'A', 'R', 'R', 'O', 'W', '1'};
  const std::uint64_t file_size = bytes.size();
  std::vector<std::uint8_t> head_storage, tail_storage, footer_storage;
  const std::span<const std::uint8_t> head =
      bytes.Read(0, static_cast<std::size_t>(std::min<std::uint64_t>(file_size, 6)), head_storage);
  if (head.size() >= 4 && std::memcmp(head.data(), "FEA1", 4) == 0) {
    Fail(source, "Feather V1 file (magic FEA1); expected a Feather V2 / Arrow IPC file (magic ARROW1)");
  }
  if (head.size() < 6 || std::memcmp(head.data(), kMagic, 6) != 0) {
    Fail(source, "not an Arrow IPC file: it does not start with the magic ARROW1");
  }
  // "ARROW1" + 2 padding bytes + at least one message + footer + int32 size + "ARROW1".
  if (file_size < 8 + 4 + 6) {
    Fail(source, "truncated Arrow IPC file (" + std::to_string(file_size) +
                     " bytes): it does not end with the footer and the magic ARROW1");
  }
  const std::span<const std::uint8_t> tail = bytes.Read(file_size - 10, 10, tail_storage);
  if (std::memcmp(tail.data() + 4, kMagic, 6) != 0) {
    Fail(source, "truncated Arrow IPC file (" + std::to_string(file_size) +
                     " bytes): it does not end with the footer and the magic ARROW1");
  }
  if (file_size > std::numeric_limits<std::size_t>::max() / 2) Fail(source, "file too large");
  const auto footer_end = static_cast<std::size_t>(file_size - 10);
  const auto footer_length = Load<std::int32_t>(tail.data());
  if (footer_length <= 0 || static_cast<std::size_t>(footer_length) > footer_end - 8) {
    Fail(source, "footer length " + std::to_string(footer_length) + "; expected 1.." + std::to_string(footer_end - 8));
  }
  const std::size_t footer_start = footer_end - static_cast<std::size_t>(footer_length);
  const FlatBuffer footer_fb(bytes.Read(footer_start, static_cast<std::size_t>(footer_length), footer_storage),
                             source + ": footer");
  const FbTable footer = footer_fb.Root();
  // MetadataVersion: V4 = 3 (Arrow 0.8+), V5 = 4 (Arrow 1.0+).
  const auto version = footer.Scalar<std::int16_t>(0, 0);
  if (version < 3 || version > 4) {
    Fail(source, "Arrow metadata version V" + std::to_string(version + 1) + "; expected V4 or V5");
  }
  const std::optional<FbTable> schema = footer.Table(1);
  if (!schema) Fail(source, "footer has no schema");
  const std::vector<FieldSpec> fields = ParseSchema(*schema, source);

  const FbTable::Vec blocks = footer.Vector(3, 24);
  std::vector<BatchMeta> batches;
  batches.reserve(blocks.count);
  std::int64_t total_rows = 0;
  for (std::size_t i = 0; i < blocks.count; ++i) {
    const std::uint8_t* p = footer.ElementAt(blocks, i, 24);
    const Block block{Load<std::int64_t>(p), Load<std::int32_t>(p + 8), Load<std::int64_t>(p + 16)};
    batches.push_back(ParseRecordBatch(bytes, footer_start, block, i, fields, source));
    total_rows += batches.back().length;
    // Bounded before anything is allocated for the values.
    if (total_rows > kArrowMaxCells / static_cast<std::int64_t>(std::max<std::size_t>(fields.size(), 1))) {
      Fail(source, "more than " + std::to_string(kArrowMaxCells) + " values in the table; expected a smaller file");
    }
  }

  ArrowTable table;
  table.source = source;
  table.num_rows = static_cast<std::size_t>(total_rows);
  table.num_record_batches = batches.size();
  table.columns.resize(fields.size());
  for (std::size_t f = 0; f < fields.size(); ++f) {
    ArrowColumn& column = table.columns[f];
    column.name = fields[f].name;
    column.type = fields[f].type;
    column.valid.reserve(table.num_rows);
    if (column.is_string()) {
      column.strings.reserve(table.num_rows);
    } else if (column.is_floating()) {
      column.doubles.reserve(table.num_rows);
    } else {
      column.ints.reserve(table.num_rows);
    }
  }
  std::int64_t decompressed_total = 0;
  for (const BatchMeta& batch : batches) {
    BufferReader reader(batch, &decompressed_total);
    std::size_t buffer = 0;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      DecodeColumn(batch, f, buffer, reader, table.columns[f]);
      buffer += BuffersPerField(fields[f].type);
    }
  }
  return table;
}

}  // namespace

ArrowTable ReadFeatherBuffer(std::span<const std::uint8_t> bytes, const std::string& name_for_errors) {
  return ReadArrowTable(MemorySource(bytes), name_for_errors);
}

ArrowTable ReadFeather(const std::filesystem::path& path) {
  try {
    return ReadArrowTable(FileSource(ReadableFile::Open(path, "an Arrow IPC (Feather V2) file")), path.string());
  } catch (const std::bad_alloc&) {
    throw InputError(path.string() + ": not enough memory to decode the table; expected a table this machine can hold");
  }
}

}  // namespace vo
