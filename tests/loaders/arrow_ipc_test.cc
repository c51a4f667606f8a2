#include "loaders/arrow_ipc.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>

#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------------------
// A tiny forward FlatBuffers writer, independent of the reader: every object
// is written after the field that refers to it, so uoffsets are positive and
// vtables precede their tables.

struct FbNode;
using FbPtr = std::shared_ptr<FbNode>;

struct FbField {
  int index = 0;
  Bytes scalar;  // inline bytes, or empty for a reference
  FbPtr ref;
};

struct FbNode {
  enum class Kind { kTable, kString, kStructVector, kTableVector } kind = Kind::kTable;
  std::vector<FbField> fields;  // kTable
  std::string text;             // kString
  Bytes raw;                    // kStructVector elements
  std::uint32_t count = 0;      // kStructVector
  std::vector<FbPtr> tables;    // kTableVector
};

template <typename T>
FbField Scalar(int index, T value) {
  FbField f;
  f.index = index;
  f.scalar.resize(sizeof(T));
  std::memcpy(f.scalar.data(), &value, sizeof(T));
  return f;
}
FbField Ref(int index, FbPtr node) {
  FbField f;
  f.index = index;
  f.ref = std::move(node);
  return f;
}
FbPtr Table(std::vector<FbField> fields) {
  auto n = std::make_shared<FbNode>();
  n->fields = std::move(fields);
  return n;
}
FbPtr String(const std::string& s) {
  auto n = std::make_shared<FbNode>();
  n->kind = FbNode::Kind::kString;
  n->text = s;
  return n;
}
FbPtr Structs(const Bytes& raw, std::uint32_t count) {
  auto n = std::make_shared<FbNode>();
  n->kind = FbNode::Kind::kStructVector;
  n->raw = raw;
  n->count = count;
  return n;
}
FbPtr Tables(std::vector<FbPtr> tables) {
  auto n = std::make_shared<FbNode>();
  n->kind = FbNode::Kind::kTableVector;
  n->tables = std::move(tables);
  return n;
}

template <typename T>
void Put(Bytes& out, T value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}
template <typename T>
void PutAt(Bytes& out, std::size_t pos, T value) {
  std::memcpy(out.data() + pos, &value, sizeof(T));
}
void Align(Bytes& out, std::size_t alignment) {
  while (out.size() % alignment != 0) out.push_back(0);
}

std::size_t Serialize(Bytes& out, const FbNode& node);

void Patch(Bytes& out, std::size_t slot, const FbNode& child) {
  const std::size_t target = Serialize(out, child);
  PutAt(out, slot, static_cast<std::uint32_t>(target - slot));
}

std::size_t Serialize(Bytes& out, const FbNode& node) {
  Align(out, 8);
  switch (node.kind) {
    case FbNode::Kind::kString: {
      const std::size_t pos = out.size();
      Put(out, static_cast<std::uint32_t>(node.text.size()));
      out.insert(out.end(), node.text.begin(), node.text.end());
      out.push_back(0);
      return pos;
    }
    case FbNode::Kind::kStructVector: {
      // Elements 8-aligned: count sits 4 bytes before.
      Put(out, std::uint32_t{0});
      const std::size_t pos = out.size();
      Put(out, node.count);
      out.insert(out.end(), node.raw.begin(), node.raw.end());
      return pos;
    }
    case FbNode::Kind::kTableVector: {
      const std::size_t pos = out.size();
      Put(out, static_cast<std::uint32_t>(node.tables.size()));
      const std::size_t first = out.size();
      out.resize(out.size() + 4 * node.tables.size());
      for (std::size_t i = 0; i < node.tables.size(); ++i) Patch(out, first + 4 * i, *node.tables[i]);
      return pos;
    }
    case FbNode::Kind::kTable: break;
  }
  // Inline layout: soffset, then each field aligned to its own size.
  int max_index = -1;
  for (const FbField& f : node.fields) max_index = std::max(max_index, f.index);
  std::vector<std::uint16_t> slots(static_cast<std::size_t>(max_index + 1), 0);
  std::vector<std::size_t> field_offsets;
  std::size_t inline_size = 4;
  for (const FbField& f : node.fields) {
    const std::size_t size = f.ref ? 4 : f.scalar.size();
    inline_size = (inline_size + size - 1) / size * size;
    field_offsets.push_back(inline_size);
    slots[static_cast<std::size_t>(f.index)] = static_cast<std::uint16_t>(inline_size);
    inline_size += size;
  }
  const std::size_t vtable = out.size();
  Put(out, static_cast<std::uint16_t>(4 + 2 * slots.size()));
  Put(out, static_cast<std::uint16_t>(inline_size));
  for (std::uint16_t s : slots) Put(out, s);
  Align(out, 8);
  const std::size_t table = out.size();
  out.resize(table + inline_size, 0);
  PutAt(out, table, static_cast<std::int32_t>(table - vtable));
  for (std::size_t i = 0; i < node.fields.size(); ++i) {
    const FbField& f = node.fields[i];
    if (!f.ref) std::memcpy(out.data() + table + field_offsets[i], f.scalar.data(), f.scalar.size());
  }
  for (std::size_t i = 0; i < node.fields.size(); ++i) {
    if (node.fields[i].ref) Patch(out, table + field_offsets[i], *node.fields[i].ref);
  }
  return table;
}

Bytes Finish(const FbPtr& root) {
  Bytes out(4, 0);
  PutAt(out, 0, static_cast<std::uint32_t>(Serialize(out, *root)));
  Align(out, 8);
  return out;
}

// ---------------------------------------------------------------------------
// A tiny Arrow IPC file writer on top of it.

struct TestColumn {
  std::string name;
  std::uint8_t type_tag = 0;
  FbPtr type;
  // Per record batch: the raw (uncompressed) buffers of this column.
  std::vector<std::vector<Bytes>> buffers;
  std::vector<std::int64_t> null_counts;
  bool dictionary = false;
};

FbPtr IntType(int bits, bool is_signed) {
  return Table({Scalar<std::int32_t>(0, bits), Scalar<std::uint8_t>(1, is_signed ? 1 : 0)});
}
FbPtr FloatType(std::int16_t precision) { return Table({Scalar<std::int16_t>(0, precision)}); }

enum class Codec { kNone, kLz4, kZstd, kLz4Raw /* compressed layout, every prefix -1 */ };

Bytes Compress(const Bytes& raw, Codec codec) {
  Bytes out;
  if (raw.empty()) return out;
  if (codec == Codec::kNone) return raw;
  Put(out, static_cast<std::int64_t>(codec == Codec::kLz4Raw ? -1 : static_cast<std::int64_t>(raw.size())));
  if (codec == Codec::kLz4Raw) {
    out.insert(out.end(), raw.begin(), raw.end());
  } else if (codec == Codec::kLz4) {
    Bytes frame(LZ4F_compressFrameBound(raw.size(), nullptr));
    const std::size_t n = LZ4F_compressFrame(frame.data(), frame.size(), raw.data(), raw.size(), nullptr);
    EXPECT_FALSE(LZ4F_isError(n));
    out.insert(out.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
  } else {
    Bytes frame(ZSTD_compressBound(raw.size()));
    const std::size_t n = ZSTD_compress(frame.data(), frame.size(), raw.data(), raw.size(), 3);
    EXPECT_FALSE(ZSTD_isError(n));
    out.insert(out.end(), frame.begin(), frame.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return out;
}

Bytes Message(std::uint8_t header_type, const FbPtr& header, std::int64_t body_length) {
  const Bytes fb = Finish(Table({Scalar<std::int16_t>(0, 4), Scalar<std::uint8_t>(1, header_type), Ref(2, header),
                                 Scalar<std::int64_t>(3, body_length)}));
  Bytes out;
  Put(out, std::uint32_t{0xFFFFFFFF});
  Put(out, static_cast<std::int32_t>(fb.size()));
  out.insert(out.end(), fb.begin(), fb.end());
  return out;
}

struct IpcOptions {
  Codec codec = Codec::kNone;
  std::vector<std::int64_t> batch_rows;  // one entry per record batch
  std::int16_t endianness = 0;
};

Bytes BuildIpcFile(const std::vector<TestColumn>& columns, const IpcOptions& options) {
  std::vector<FbPtr> fields;
  for (const TestColumn& c : columns) {
    std::vector<FbField> f = {Ref(0, String(c.name)), Scalar<std::uint8_t>(1, 1), Scalar<std::uint8_t>(2, c.type_tag),
                              Ref(3, c.type)};
    if (c.dictionary) f.push_back(Ref(4, Table({Scalar<std::int64_t>(0, 0), Ref(1, IntType(32, true))})));
    f.push_back(Ref(5, Tables({})));
    fields.push_back(Table(f));
  }
  const FbPtr schema = Table({Scalar<std::int16_t>(0, options.endianness), Ref(1, Tables(fields))});

  Bytes file = {'A', 'R', 'R', 'O', 'W', '1', 0, 0};
  const Bytes schema_message = Message(1, schema, 0);
  file.insert(file.end(), schema_message.begin(), schema_message.end());
  Bytes blocks;
  for (std::size_t b = 0; b < options.batch_rows.size(); ++b) {
    Bytes body;
    Bytes nodes;
    Bytes buffers;
    for (const TestColumn& c : columns) {
      Put(nodes, options.batch_rows[b]);
      Put(nodes, c.null_counts[b]);
      for (const Bytes& raw : c.buffers[b]) {
        const Bytes stored = Compress(raw, options.codec);
        Put(buffers, static_cast<std::int64_t>(body.size()));
        Put(buffers, static_cast<std::int64_t>(stored.size()));
        body.insert(body.end(), stored.begin(), stored.end());
        Align(body, 8);
      }
    }
    std::vector<FbField> batch_fields = {Scalar<std::int64_t>(0, options.batch_rows[b]),
                                         Ref(1, Structs(nodes, static_cast<std::uint32_t>(columns.size()))),
                                         Ref(2, Structs(buffers, static_cast<std::uint32_t>(buffers.size() / 16)))};
    if (options.codec != Codec::kNone) {
      const auto codec = static_cast<std::int8_t>(options.codec == Codec::kZstd ? 1 : 0);
      batch_fields.push_back(Ref(3, Table({Scalar<std::int8_t>(0, codec), Scalar<std::int8_t>(1, 0)})));
    }
    const Bytes message = Message(3, Table(batch_fields), static_cast<std::int64_t>(body.size()));
    Put(blocks, static_cast<std::int64_t>(file.size()));
    Put(blocks, static_cast<std::int32_t>(message.size()));
    Put(blocks, std::int32_t{0});
    Put(blocks, static_cast<std::int64_t>(body.size()));
    file.insert(file.end(), message.begin(), message.end());
    file.insert(file.end(), body.begin(), body.end());
  }
  Put(file, std::uint32_t{0xFFFFFFFF});
  Put(file, std::uint32_t{0});
  const Bytes footer = Finish(Table({Scalar<std::int16_t>(0, 4), Ref(1, schema), Ref(2, Structs({}, 0)),
                                     Ref(3, Structs(blocks, static_cast<std::uint32_t>(blocks.size() / 24)))}));
  file.insert(file.end(), footer.begin(), footer.end());
  Put(file, static_cast<std::int32_t>(footer.size()));
  file.insert(file.end(), {'A', 'R', 'R', 'O', 'W', '1'});
  return file;
}

template <typename T>
Bytes Values(const std::vector<T>& values) {
  Bytes out;
  for (T v : values) Put(out, v);
  return out;
}
Bytes Bitmap(const std::vector<bool>& bits) {
  Bytes out((bits.size() + 7) / 8, 0);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    if (bits[i]) out[i / 8] = static_cast<std::uint8_t>(out[i / 8] | (1u << (i % 8)));
  }
  return out;
}
template <typename Offset>
std::vector<Bytes> StringBuffers(const std::vector<std::string>& values, const std::vector<bool>& valid) {
  Bytes offsets;
  Bytes data;
  Put(offsets, Offset{0});
  for (const std::string& s : values) {
    data.insert(data.end(), s.begin(), s.end());
    Put(offsets, static_cast<Offset>(data.size()));
  }
  return {valid.empty() ? Bytes{} : Bitmap(valid), offsets, data};
}

// Two record batches (3 + 2 rows) covering every supported type, with nulls.
std::vector<TestColumn> AllTypeColumns() {
  std::vector<TestColumn> c;
  c.push_back({"i8", 2, IntType(8, true), {{{}, Values<std::int8_t>({-128, -1, 127})}, {{}, Values<std::int8_t>({5, 6})}},
               {0, 0}});
  c.push_back({"u16", 2, IntType(16, false),
               {{{}, Values<std::uint16_t>({0, 2048, 65535})}, {{}, Values<std::uint16_t>({1550, 7})}}, {0, 0}});
  c.push_back({"i32", 2, IntType(32, true),
               {{Bitmap({true, false, true}), Values<std::int32_t>({-2147483647 - 1, 99, 2147483647})},
                {{}, Values<std::int32_t>({1, 2})}},
               {1, 0}});
  c.push_back({"i64", 2, IntType(64, true),
               {{{}, Values<std::int64_t>({315966253572412942, -1, std::numeric_limits<std::int64_t>::min()})},
                {{}, Values<std::int64_t>({0, 42})}},
               {0, 0}});
  c.push_back({"u64", 2, IntType(64, false),
               {{{}, Values<std::uint64_t>({0, 1, 9223372036854775807ull})}, {{}, Values<std::uint64_t>({3, 4})}},
               {0, 0}});
  c.push_back({"u8", 2, IntType(8, false), {{{}, Values<std::uint8_t>({0, 200, 255})}, {{}, Values<std::uint8_t>({1, 2})}},
               {0, 0}});
  // float16 bit patterns: 1, -2, 65504 (max), 2^-24 (smallest subnormal), +inf.
  c.push_back({"f16", 3, FloatType(0),
               {{{}, Values<std::uint16_t>({0x3C00, 0xC000, 0x7BFF})}, {{}, Values<std::uint16_t>({0x0001, 0x7C00})}},
               {0, 0}});
  c.push_back({"f32", 3, FloatType(1), {{{}, Values<float>({0.1f, -3.5f, 1e30f})}, {{}, Values<float>({0.f, 2.f})}},
               {0, 0}});
  c.push_back({"f64", 3, FloatType(2),
               {{{}, Values<double>({5172.668216028519, -0.0, 1e-300})},
                {Bitmap({false, true}), Values<double>({123.0, 0.5016454083000883})}},
               {0, 1}});
  c.push_back({"flag", 6, Table({}),
               {{{}, Bitmap({true, false, true})}, {Bitmap({true, false}), Bitmap({false, true})}}, {0, 1}});
  c.push_back({"name", 5, Table({}),
               {StringBuffers<std::int32_t>({"ring_front_center", "", "caf\xC3\xA9"}, {true, false, true}),
                StringBuffers<std::int32_t>({"x", "up_lidar"}, {})},
               {1, 0}});
  c.push_back({"large", 20, Table({}),
               {StringBuffers<std::int64_t>({"a", "bb", "ccc"}, {}), StringBuffers<std::int64_t>({"", "d"}, {})},
               {0, 0}});
  return c;
}

void ExpectAllTypeValues(const ArrowTable& t) {
  ASSERT_EQ(t.num_rows, 5u);
  EXPECT_EQ(t.num_record_batches, 2u);
  ASSERT_EQ(t.columns.size(), 12u);
  using T = ArrowColumn::Type;
  EXPECT_EQ(t.Column("i8").type, T::kInt8);
  EXPECT_EQ(t.Column("i8").ints, (std::vector<std::int64_t>{-128, -1, 127, 5, 6}));
  EXPECT_EQ(t.Column("u16").type, T::kUInt16);
  EXPECT_EQ(t.Column("u16").ints, (std::vector<std::int64_t>{0, 2048, 65535, 1550, 7}));
  const ArrowColumn& i32 = t.Column("i32");
  EXPECT_EQ(i32.type, T::kInt32);
  EXPECT_EQ(i32.ints, (std::vector<std::int64_t>{-2147483648LL, 0, 2147483647, 1, 2}));
  EXPECT_EQ(i32.valid, (std::vector<bool>{true, false, true, true, true}));
  EXPECT_EQ(i32.null_count, 1);
  EXPECT_EQ(t.Column("i64").ints,
            (std::vector<std::int64_t>{315966253572412942, -1, std::numeric_limits<std::int64_t>::min(), 0, 42}));
  EXPECT_EQ(t.Column("u64").type, T::kUInt64);
  EXPECT_EQ(t.Column("u64").ints, (std::vector<std::int64_t>{0, 1, std::numeric_limits<std::int64_t>::max(), 3, 4}));
  EXPECT_EQ(t.Column("u8").ints, (std::vector<std::int64_t>{0, 200, 255, 1, 2}));
  EXPECT_EQ(t.Column("f16").type, T::kFloat16);
  EXPECT_EQ(t.Column("f16").doubles,
            (std::vector<double>{1.0, -2.0, 65504.0, std::ldexp(1.0, -24), std::numeric_limits<double>::infinity()}));
  EXPECT_EQ(t.Column("f32").doubles, (std::vector<double>{double{0.1f}, -3.5, double{1e30f}, 0.0, 2.0}));
  const ArrowColumn& f64 = t.Column("f64");
  EXPECT_EQ(f64.doubles[0], 5172.668216028519);
  EXPECT_TRUE(std::signbit(f64.doubles[1]));
  EXPECT_EQ(f64.doubles[2], 1e-300);
  EXPECT_EQ(f64.doubles[4], 0.5016454083000883);
  EXPECT_EQ(f64.valid, (std::vector<bool>{true, true, true, false, true}));
  EXPECT_EQ(f64.doubles[3], 0.0);  // a null's slot is zeroed, not the stored 123
  const ArrowColumn& flag = t.Column("flag");
  EXPECT_EQ(flag.type, T::kBool);
  // Row 4 is null although its value bit is set: the slot reads 0.
  EXPECT_EQ(flag.ints, (std::vector<std::int64_t>{1, 0, 1, 0, 0}));
  EXPECT_EQ(flag.valid, (std::vector<bool>{true, true, true, true, false}));
  const ArrowColumn& name = t.Column("name");
  EXPECT_EQ(name.type, T::kUtf8);
  EXPECT_EQ(name.strings, (std::vector<std::string>{"ring_front_center", "", "caf\xC3\xA9", "x", "up_lidar"}));
  EXPECT_EQ(name.valid, (std::vector<bool>{true, false, true, true, true}));
  EXPECT_EQ(t.Column("large").type, T::kLargeUtf8);
  EXPECT_EQ(t.StringColumn("large"), (std::vector<std::string>{"a", "bb", "ccc", "", "d"}));
}

ArrowTable ReadBytes(const Bytes& bytes) { return ReadFeatherBuffer(bytes, "test.feather"); }

// The InputError message, or "" when the read succeeds. Any other exception
// escapes and fails the test.
std::string ErrorOf(const Bytes& bytes) {
  try {
    ReadBytes(bytes);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ArrowIpc, ReadsEveryTypeUncompressed) {
  ExpectAllTypeValues(ReadBytes(BuildIpcFile(AllTypeColumns(), {Codec::kNone, {3, 2}})));
}
// The feather_fuzzer's seeds (tests/fuzz/corpus/feather_fuzzer) are the
// files this builder writes: every column type, two record batches, raw, LZ4
// and ZSTD. They must stay valid files of the reader, so that fuzzing starts
// from inputs that reach the decoders. VO_BENCH_WRITE_FUZZ_SEEDS=1 rewrites
// them from the builder.
TEST(ArrowIpc, FuzzSeedsAreValidFiles) {
  const fs::path corpus = fs::path(VO_BENCH_FUZZ_CORPUS) / "feather_fuzzer";
  const std::vector<std::pair<std::string, Codec>> seeds = {
      {"all_types_raw.feather", Codec::kNone}, {"all_types_lz4.feather", Codec::kLz4}, {"all_types_zstd.feather", Codec::kZstd}};
  for (const auto& [name, codec] : seeds) {
    const Bytes built = BuildIpcFile(AllTypeColumns(), {codec, {3, 2}});
    if (const char* write = std::getenv("VO_BENCH_WRITE_FUZZ_SEEDS"); write != nullptr && std::string(write) == "1") {
      fs::create_directories(corpus);
      std::ofstream(corpus / name, std::ios::binary).write(reinterpret_cast<const char*>(built.data()),
                                                           static_cast<std::streamsize>(built.size()));
    }
    ASSERT_TRUE(fs::is_regular_file(corpus / name)) << corpus / name << " is missing: VO_BENCH_WRITE_FUZZ_SEEDS=1";
    ExpectAllTypeValues(ReadFeather(corpus / name));
  }
}

TEST(ArrowIpc, ReadsEveryTypeLz4) { ExpectAllTypeValues(ReadBytes(BuildIpcFile(AllTypeColumns(), {Codec::kLz4, {3, 2}}))); }
TEST(ArrowIpc, ReadsEveryTypeZstd) {
  ExpectAllTypeValues(ReadBytes(BuildIpcFile(AllTypeColumns(), {Codec::kZstd, {3, 2}})));
}
TEST(ArrowIpc, ReadsCompressedLayoutWithUncompressedBuffers) {
  ExpectAllTypeValues(ReadBytes(BuildIpcFile(AllTypeColumns(), {Codec::kLz4Raw, {3, 2}})));
}

TEST(ArrowIpc, TypedAccessorsCheckTypeAndNulls) {
  const ArrowTable t = ReadBytes(BuildIpcFile(AllTypeColumns(), {Codec::kNone, {3, 2}}));
  EXPECT_EQ(t.Int64Column("u16")[1], 2048);
  EXPECT_EQ(t.DoubleColumn("f16")[2], 65504.0);
  try {
    t.Column("tx_m");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("test.feather: missing column 'tx_m'; expected one of: i8, u16, i32"));
  }
  try {
    t.DoubleColumn("i64");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "test.feather: column 'i64' has type int64; expected a floating-point type");
  }
  try {
    t.Int64Column("i32");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "test.feather: column 'i32' is null in row 1; expected a value in every row");
  }
  EXPECT_FALSE(t.HasColumn("qw"));
  EXPECT_TRUE(t.HasColumn("flag"));
}

TEST(ArrowIpc, EmptyTableAndZeroRowBatch) {
  std::vector<TestColumn> c;
  c.push_back({"t", 2, IntType(64, true), {{{}, {}}}, {0}});
  c.push_back({"s", 5, Table({}), {{{}, {}, {}}}, {0}});
  const ArrowTable t = ReadBytes(BuildIpcFile(c, {Codec::kLz4, {0}}));
  EXPECT_EQ(t.num_rows, 0u);
  EXPECT_TRUE(t.Column("t").ints.empty());
  EXPECT_TRUE(t.Column("s").strings.empty());
  const ArrowTable none = ReadBytes(BuildIpcFile(c, {Codec::kNone, {}}));
  EXPECT_EQ(none.num_rows, 0u);
  EXPECT_EQ(none.num_record_batches, 0u);
}

TEST(ArrowIpc, RejectsUnsupportedTypesNamingFileColumnAndType) {
  std::vector<TestColumn> c;
  c.push_back({"timestamp", 10, Table({Scalar<std::int16_t>(0, 3)}), {{{}, Values<std::int64_t>({1})}}, {0}});
  EXPECT_EQ(ErrorOf(BuildIpcFile(c, {Codec::kNone, {1}})),
            "test.feather: column 'timestamp' has unsupported Arrow type Timestamp; supported: int8/16/32/64, "
            "uint8/16/32/64, float16/32/64, bool, utf8, large_utf8 (not nested, not dictionary-encoded)");
  c[0] = {"points", 12, Table({}), {{{}, {}}}, {0}};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {0}})), HasSubstr("column 'points' has unsupported Arrow type List"));
  c[0] = {"blob", 4, Table({}), {{{}, {}, {}}}, {0}};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {0}})), HasSubstr("column 'blob' has unsupported Arrow type Binary"));
  c[0] = {"odd", 2, IntType(24, true), {{{}, {}}}, {0}};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {0}})), HasSubstr("column 'odd' has unsupported Arrow type Int with bitWidth 24"));
  c[0] = {"category", 5, Table({}), {{{}, {}, {}}}, {0}, true};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {0}})), HasSubstr("column 'category' is dictionary-encoded"));
}

TEST(ArrowIpc, RejectsBigEndianFiles) {
  std::vector<TestColumn> c = {{"t", 2, IntType(64, true), {{{}, Values<std::int64_t>({1})}}, {0}}};
  IpcOptions options{Codec::kNone, {1}};
  options.endianness = 1;
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, options)), HasSubstr("big-endian"));
}

TEST(ArrowIpc, RejectsWrongMagicFeatherV1AndTruncation) {
  const Bytes good = BuildIpcFile(AllTypeColumns(), {Codec::kLz4, {3, 2}});
  Bytes bad = good;
  bad[0] = 'X';
  EXPECT_EQ(ErrorOf(bad), "test.feather: not an Arrow IPC file: it does not start with the magic ARROW1");
  Bytes v1 = {'F', 'E', 'A', '1', 0, 0, 0, 0};
  EXPECT_THAT(ErrorOf(v1), HasSubstr("Feather V1 file"));
  EXPECT_THAT(ErrorOf({}), HasSubstr("does not start with the magic ARROW1"));
  // Every proper prefix is refused (the footer and end magic are gone).
  for (std::size_t n = 0; n < good.size(); ++n) {
    const Bytes prefix(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(ErrorOf(prefix).empty()) << "prefix of " << n << " bytes";
  }
  const Bytes prefix(good.begin(), good.end() - 1);
  EXPECT_THAT(ErrorOf(prefix), HasSubstr("truncated Arrow IPC file"));
}

TEST(ArrowIpc, RefusesForgedSizesWithoutAllocating) {
  // Row count of 2^40 in the record batch.
  std::vector<TestColumn> c = {{"t", 2, IntType(64, true), {{{}, Values<std::int64_t>({1})}}, {0}}};
  Bytes huge = BuildIpcFile(c, {Codec::kNone, {std::int64_t{1} << 40}});
  EXPECT_THAT(ErrorOf(huge), HasSubstr("record batch 0: row count 1099511627776"));
  // Values buffer shorter than the row count needs.
  Bytes shorter = BuildIpcFile(c, {Codec::kNone, {2}});
  EXPECT_THAT(ErrorOf(shorter), HasSubstr("column 't' (int64): values buffer has 8 bytes; expected 16 for 2 rows"));
  // Node length differs from the batch length.
  c[0].null_counts = {5};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {1}})), HasSubstr("node has length 1 and 5 nulls"));
}

TEST(ArrowIpc, RefusesForgedUncompressedLengths) {
  std::vector<TestColumn> c = {{"t", 2, IntType(64, true), {{{}, Values<std::int64_t>({7, 8})}}, {0}}};
  const Bytes good = BuildIpcFile(c, {Codec::kLz4, {2}});
  ASSERT_EQ(ReadBytes(good).Column("t").ints, (std::vector<std::int64_t>{7, 8}));
  // The only non-empty buffer starts with int64 16: find it and forge it.
  const Bytes prefix16 = Values<std::int64_t>({16});
  auto it = std::search(good.begin() + 8, good.end(), prefix16.begin(), prefix16.end());
  // Skip matches inside metadata: the body prefix is followed by the LZ4 magic 04 22 4D 18.
  while (it != good.end() && !(it[8] == 0x04 && it[9] == 0x22 && it[10] == 0x4D && it[11] == 0x18)) {
    it = std::search(it + 1, good.end(), prefix16.begin(), prefix16.end());
  }
  ASSERT_NE(it, good.end());
  const auto pos = static_cast<std::size_t>(it - good.begin());
  Bytes forged = good;
  PutAt(forged, pos, std::int64_t{1} << 50);
  EXPECT_THAT(ErrorOf(forged), HasSubstr("declared uncompressed length 1125899906842624"));
  PutAt(forged, pos, std::int64_t{24});
  EXPECT_THAT(ErrorOf(forged), HasSubstr("LZ4 frame decompresses to 16 bytes; the buffer prefix declares 24"));
  PutAt(forged, pos, std::int64_t{8});
  EXPECT_THAT(ErrorOf(forged), HasSubstr("LZ4 frame decompresses to more bytes than the 8 the buffer prefix declares"));
  PutAt(forged, pos, std::int64_t{-5});
  EXPECT_THAT(ErrorOf(forged), HasSubstr("declared uncompressed length -5"));
}

TEST(ArrowIpc, RefusesInconsistentBitmapsOffsetsAndUtf8) {
  std::vector<TestColumn> c = {{"v", 3, FloatType(2), {{Bitmap({true, false}), Values<double>({1, 2})}}, {0}}};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {2}})),
              HasSubstr("validity bitmap marks 1 nulls; the field node declares 0"));
  c = {{"s", 5, Table({}), {StringBuffers<std::int32_t>({"ab", "c"}, {})}, {0}}};
  Bytes offsets = Values<std::int32_t>({0, 2, 1});
  c[0].buffers[0][1] = offsets;
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {2}})), HasSubstr("expected non-decreasing offsets"));
  c[0].buffers[0][1] = Values<std::int32_t>({0, 2, 9});
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {2}})), HasSubstr("string offsets run from 0 to 9"));
  c = {{"s", 5, Table({}), {StringBuffers<std::int32_t>({"\xC3\x28", "\xED\xA0\x80"}, {})}, {0}}};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {2}})), HasSubstr("column 's' (utf8): row 0 is not valid UTF-8"));
  c = {{"u", 2, IntType(64, false), {{{}, Values<std::uint64_t>({1ull << 63})}}, {0}}};
  EXPECT_THAT(ErrorOf(BuildIpcFile(c, {Codec::kNone, {1}})), HasSubstr("expected at most 2^63-1"));
}

// With VO_BENCH_FUZZ_SEED_DIR set, also writes the hand-built files there as
// seeds for tests/fuzz/feather_fuzzer (the fixtures only cover LZ4).
TEST(ArrowIpc, HandBuiltFilesRoundTripAndSeedTheFuzzer) {
  const char* dir = std::getenv("VO_BENCH_FUZZ_SEED_DIR");
  const std::pair<const char*, Codec> codecs[] = {
      {"none", Codec::kNone}, {"lz4", Codec::kLz4}, {"zstd", Codec::kZstd}, {"lz4raw", Codec::kLz4Raw}};
  for (const auto& [name, codec] : codecs) {
    const Bytes bytes = BuildIpcFile(AllTypeColumns(), {codec, {3, 2}});
    EXPECT_EQ(ReadBytes(bytes).num_rows, 5u) << name;
    if (dir != nullptr && *dir != '\0') {
      std::ofstream out(fs::path(dir) / (std::string("all_types_") + name + ".feather"), std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
  }
}

// ---------------------------------------------------------------------------
// Real Argoverse 2 files against the independently decoded CSV dumps.

std::vector<std::vector<std::string>> ReadCsv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // the dumps have CRLF line ends
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

Bytes ReadBytesFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::vector<fs::path> FixtureFeathers() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(vo::testing::FixturesDir() / "argoverse2")) {
    if (entry.path().extension() == ".feather") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ArrowIpcFixtures, EveryDecodedCsvIsReproducedExactly) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path base = vo::testing::FixturesDir() / "argoverse2";
  std::size_t files = 0;
  std::size_t cells = 0;
  for (const auto& entry : fs::recursive_directory_iterator(base / "decoded_csv")) {
    if (entry.path().extension() != ".csv") continue;
    const fs::path feather =
        base / fs::relative(entry.path(), base / "decoded_csv").replace_extension(".feather");
    SCOPED_TRACE(feather.string());
    const std::vector<std::vector<std::string>> csv = ReadCsv(entry.path());
    const ArrowTable table = ReadFeather(feather);
    ASSERT_EQ(table.columns.size(), csv[0].size());
    ASSERT_EQ(table.num_rows + 1, csv.size());
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      const ArrowColumn& column = table.columns[c];
      ASSERT_EQ(column.name, csv[0][c]);
      EXPECT_EQ(column.null_count, 0);
      for (std::size_t r = 0; r < table.num_rows; ++r) {
        const std::string& text = csv[r + 1][c];
        const char* first = text.data();
        const char* last = text.data() + text.size();
        if (column.is_string()) {
          EXPECT_EQ(column.strings[r], text);
        } else if (column.is_floating()) {
          // The dump prints the shortest text that round-trips (at most 17
          // significant digits), so parsing it gives the stored double exactly.
          double expected = 0;
          ASSERT_EQ(std::from_chars(first, last, expected).ptr, last) << text;
          EXPECT_EQ(column.doubles[r], expected) << column.name << " row " << r;
        } else {
          std::int64_t expected = 0;
          ASSERT_EQ(std::from_chars(first, last, expected).ptr, last) << text;
          EXPECT_EQ(column.ints[r], expected) << column.name << " row " << r;
        }
        ++cells;
      }
    }
    ++files;
  }
  EXPECT_EQ(files, 7u);
  EXPECT_EQ(cells, 2706u * 8 + 11 * 8 + 9 * 10 + 2637 * 8 + 11 * 8 + 11 * 8 + 9 * 10);
}

TEST(ArrowIpcFixtures, FixtureSchemas) {
  VO_SKIP_WITHOUT_FIXTURES();
  using T = ArrowColumn::Type;
  const fs::path log = vo::testing::FixturesDir() / "argoverse2/sensor/val/7fab2350-7eaf-3b7e-a39d-6937a4c1bede";
  const ArrowTable intrinsics = ReadFeather(log / "calibration/intrinsics.feather");
  EXPECT_EQ(intrinsics.Column("height_px").type, T::kUInt16);
  EXPECT_EQ(intrinsics.Column("sensor_name").type, T::kUtf8);
  EXPECT_EQ(intrinsics.Column("fx_px").type, T::kFloat64);
  const ArrowTable poses = ReadFeather(log / "city_SE3_egovehicle.feather");
  EXPECT_EQ(poses.Column("timestamp_ns").type, T::kInt64);

  // The lidar sweep has no CSV dump: check its layout (two record batches of
  // 65536 and 33693 rows, float16 coordinates) and physical plausibility.
  const ArrowTable sweep = ReadFeather(log / "sensors/lidar/315966265259836000.feather");
  EXPECT_EQ(sweep.num_rows, 65536u + 33693u);
  EXPECT_EQ(sweep.num_record_batches, 2u);
  EXPECT_EQ(sweep.Column("x").type, T::kFloat16);
  EXPECT_EQ(sweep.Column("intensity").type, T::kUInt8);
  EXPECT_EQ(sweep.Column("laser_number").type, T::kUInt8);
  EXPECT_EQ(sweep.Column("offset_ns").type, T::kInt32);
  for (const char* axis : {"x", "y", "z"}) {
    for (double v : sweep.DoubleColumn(axis)) ASSERT_LT(std::abs(v), 400.0) << axis;
  }
  for (std::int64_t laser : sweep.Int64Column("laser_number")) ASSERT_LT(laser, 64);
  for (std::int64_t offset : sweep.Int64Column("offset_ns")) {
    ASSERT_GE(offset, 0);
    ASSERT_LT(offset, 200'000'000);  // one 10 Hz sweep
  }

  // Pose tables without a CSV dump: increasing stamps and unit quaternions.
  for (const char* id : {"3b3570b4-7b0b-3268-a571-b0889dbf40b6", "3bffdcff-c3a7-38b6-a0f2-64196d130958"}) {
    const ArrowTable t =
        ReadFeather(vo::testing::FixturesDir() / "argoverse2/scenario_mining" / id / "city_SE3_egovehicle.feather");
    const auto& stamps = t.Int64Column("timestamp_ns");
    ASSERT_GT(stamps.size(), 2600u);
    for (std::size_t i = 1; i < stamps.size(); ++i) ASSERT_GT(stamps[i], stamps[i - 1]);
    for (std::size_t i = 0; i < stamps.size(); ++i) {
      const double qw = t.DoubleColumn("qw")[i], qx = t.DoubleColumn("qx")[i];
      const double qy = t.DoubleColumn("qy")[i], qz = t.DoubleColumn("qz")[i];
      ASSERT_NEAR(std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz), 1.0, 1e-9);
    }
  }
}

TEST(ArrowIpcFixtures, FlippedBytesGiveAnErrorOrAValidRead) {
  VO_SKIP_WITHOUT_FIXTURES();
  std::size_t errors = 0;
  std::size_t reads = 0;
  for (const fs::path& path : FixtureFeathers()) {
    Bytes bytes = ReadBytesFile(path);
    ASSERT_NO_THROW(ReadFeatherBuffer(bytes, path.string()));
    // Every 97th byte; in the 1 MB lidar sweep only in the first 8 KiB and
    // the last 4 KiB (metadata, first buffers, footer), every 4999th between.
    const std::size_t size = bytes.size();
    for (std::size_t pos = 0; pos < size;) {
      // A second, one-bit flip where the metadata sits (the first 4 KiB).
      const Bytes masks = pos < 4096 ? Bytes{0xFF, 0x01} : Bytes{0xFF};
      for (std::uint8_t mask : masks) {
        bytes[pos] = static_cast<std::uint8_t>(bytes[pos] ^ mask);
        try {
          const ArrowTable t = ReadFeatherBuffer(bytes, path.string());
          for (const ArrowColumn& c : t.columns) {
            ASSERT_EQ(c.valid.size(), t.num_rows);
            ASSERT_EQ(c.ints.size() + c.doubles.size() + c.strings.size(), t.num_rows);
          }
          ++reads;
        } catch (const InputError& e) {
          ASSERT_THAT(e.what(), HasSubstr(path.string()));
          ++errors;
        }
        bytes[pos] = static_cast<std::uint8_t>(bytes[pos] ^ mask);
      }
      const bool dense = size < 500'000 || pos < 8192 || pos + 4096 > size;
      pos += dense ? 97 : 4999;
    }
  }
  // Both outcomes occur: flips in value bytes of raw buffers read fine, flips
  // in metadata or compressed frames are caught.
  EXPECT_GT(errors, 100u);
  EXPECT_GT(reads, 0u);
  std::printf("flipped-byte reads: %zu refused with InputError, %zu read\n", errors, reads);
}

TEST(ArrowIpcFixtures, TruncatedFixturesAreRefused) {
  VO_SKIP_WITHOUT_FIXTURES();
  for (const fs::path& path : FixtureFeathers()) {
    const Bytes original = ReadBytesFile(path);
    for (std::size_t n = 0; n < original.size(); n += 211) {
      const Bytes prefix(original.begin(), original.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_THROW(ReadFeatherBuffer(prefix, path.string()), InputError) << path << " cut at " << n;
    }
  }
}

TEST(ArrowIpcFixtures, MissingFileIsAnInputError) {
  try {
    ReadFeather("/nonexistent/city_SE3_egovehicle.feather");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/city_SE3_egovehicle.feather: cannot open: No such file or directory; expected an Arrow IPC (Feather V2) file"));
  }
}

}  // namespace
}  // namespace vo
