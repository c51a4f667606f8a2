#pragma once

// The compact binary index the nuScenes loader builds on first open and reads
// on every later open, so that the 1-2 GB JSON tables are parsed once.
//
// File layout (little-endian; every count and length is checked against the
// bytes that are really there before anything is allocated):
//   header, kHeaderBytes:
//     char[8] magic "VOBNUSCI", u32 format version, u32 byte-order mark 0x01020304,
//     u64 file size, u64 directory offset, u64 directory size, u64 directory checksum
//   frame blocks, one per (scene, camera channel), frames in time order:
//     i64 t_ns, f64 ego translation[3], f64 ego rotation[4] (w,x,y,z),
//     u32 calibrated sensor (index into the directory's calibs), u32 width, u32 height,
//     u32 flags (bit 0: key frame), then strings (u32 length + bytes): sample_data token,
//     timestamp text, filename
//   directory:
//     u32 counts: sources, channels, calibs, scenes, blocks (in that order, first 20 bytes)
//     sources: string table file name, u64 size, i64 mtime (ns), u64 content hash
//     channels: string
//     calibs: u32 channel, f64 translation[3], f64 rotation[4] (w,x,y,z), f64 camera_intrinsic[9]
//     scenes: strings token, name, description, log_token, logfile, vehicle, date_captured,
//             location; u32 nbr_samples
//     blocks: u32 scene, u32 channel, u32 frames, u32 key frames, u64 offset, u64 size, u64 checksum

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace vo::nuscenes_index {

// 2: sources carry a content hash (an index of version 1 is rebuilt).
inline constexpr std::uint32_t kFormatVersion = 2;
inline constexpr std::size_t kHeaderBytes = 48;

// Size, modification time and content hash of one source table when the
// index was built; any difference invalidates the index. The hash is what
// catches a table edited in place and given back its size and mtime.
struct SourceStamp {
  std::string name;  // e.g. "sample_data.json"
  std::uint64_t size = 0;
  std::int64_t mtime_ns = 0;
  std::uint64_t content_hash = 0;  // ContentHash of the table
  bool operator==(const SourceStamp&) const = default;
};

// Tables up to this size are hashed whole (64 MiB: ~30 ms from the page
// cache; v1.0-mini's largest table is 15 MB).
inline constexpr std::uint64_t kFullHashBytes = std::uint64_t{64} << 20;
// Larger ones (trainval's sample_data.json is ~1.5 GB) are hashed over their
// first and last MiB and kSampledChunks - 2 chunks of 64 KiB spread evenly
// between them, 5 MiB in all: an edit that changes neither size nor mtime and
// falls entirely between the sampled chunks is missed (rebuild_index=true
// rebuilds unconditionally).
inline constexpr std::uint64_t kEdgeHashBytes = std::uint64_t{1} << 20;
inline constexpr std::uint64_t kChunkHashBytes = std::uint64_t{64} << 10;
inline constexpr std::size_t kSampledChunks = 50;

// The content hash of a table: Checksum over the bytes described above, and
// the size. Throws InputError naming the file when it cannot be read.
std::uint64_t ContentHash(const std::filesystem::path& table);

struct Calib {
  std::uint32_t channel = 0;
  double translation[3] = {0, 0, 0};
  double rotation[4] = {1, 0, 0, 0};  // w, x, y, z
  double camera_intrinsic[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // row-major 3x3
};

struct Scene {
  std::string token, name, description, log_token, logfile, vehicle, date_captured, location;
  std::uint32_t nbr_samples = 0;
};

struct Block {
  std::uint32_t scene = 0;
  std::uint32_t channel = 0;
  std::uint32_t frames = 0;
  std::uint32_t key_frames = 0;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint64_t checksum = 0;
};

struct Directory {
  std::vector<SourceStamp> sources;
  std::vector<std::string> channels;
  std::vector<Calib> calibs;
  std::vector<Scene> scenes;
  std::vector<Block> blocks;
};

// One camera sample_data row with the ego pose it references.
struct Frame {
  std::int64_t t_ns = 0;
  double ego_translation[3] = {0, 0, 0};
  double ego_rotation[4] = {1, 0, 0, 0};  // w, x, y, z
  std::uint32_t calib = 0;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  bool key_frame = false;
  std::string_view token, time_text, filename;  // views into the builder's or decoder's storage
};

// Frames decoded from one block; `frames` views point into `storage`.
struct DecodedBlock {
  std::string storage;
  std::vector<Frame> frames;
};

std::uint64_t Checksum(const char* data, std::size_t size);

// Appends the encoding of `frame` to `out`.
void AppendFrame(const Frame& frame, std::string& out);

// Decodes `count` frames from a block's bytes (taken over by the result).
// Throws InputError naming `origin` when the bytes do not hold exactly
// `count` well-formed frames or a frame references a calib >= `calibs`.
DecodedBlock DecodeFrames(std::string bytes, std::size_t count, std::size_t calibs, const std::string& origin);

// Writes the index to `path` through a temporary file and a rename, filling
// in the offset, size and checksum of every block; `encode_block(i)` returns
// the bytes of block i. Returns an empty string on success, else why not
// (the caller falls back to another place or to no cache; nothing throws).
std::string WriteIndex(const std::filesystem::path& path, Directory& directory,
                       const std::function<std::string(std::size_t)>& encode_block);

// Reads and checks the header and directory. Throws InputError naming the
// file for anything unexpected: bad magic or version, sizes that do not match
// the file, a checksum mismatch, a count larger than the bytes present, an
// index out of range.
Directory ReadDirectory(const std::filesystem::path& path);

// Reads one block's bytes and checks its checksum (InputError on mismatch).
std::string ReadBlock(const std::filesystem::path& path, const Block& block);

}  // namespace vo::nuscenes_index
