#include "loaders/nuscenes_index.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "util/input_error.h"
#include "util/input_file.h"
#include "util/output_file.h"

namespace vo::nuscenes_index {
namespace {

constexpr char kMagic[8] = {'V', 'O', 'B', 'N', 'U', 'S', 'C', 'I'};
constexpr std::uint32_t kByteOrderMark = 0x01020304;
// Smallest encodings, used to bound counts before allocating.
constexpr std::uint64_t kMinSourceBytes = 4 + 8 + 8 + 8;
constexpr std::uint64_t kMinChannelBytes = 4;
constexpr std::uint64_t kCalibBytes = 4 + 16 * 8;
constexpr std::uint64_t kMinSceneBytes = 8 * 4 + 4;
constexpr std::uint64_t kBlockBytes = 4 * 4 + 3 * 8;
constexpr std::uint64_t kMinFrameBytes = 8 + 7 * 8 + 4 * 4 + 3 * 4;

template <typename T>
void Put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

void PutString(std::string& out, std::string_view s) {
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out.append(s.data(), s.size());
}

// Bounds-checked reading of a byte range; every failure names `origin`.
class Reader {
 public:
  Reader(std::string_view bytes, const std::string& origin) : bytes_(bytes), origin_(origin) {}

  template <typename T>
  T Get(const char* what) {
    Need(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return value;
  }
  std::string_view GetString(const char* what) {
    const std::uint32_t length = Get<std::uint32_t>(what);
    Need(length, what);
    const std::string_view s = bytes_.substr(pos_, length);
    pos_ += length;
    return s;
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(origin_ + ": " + what + " at byte " + std::to_string(pos_) +
                     "; expected a vo-bench nuScenes index (delete it to rebuild)");
  }

 private:
  void Need(std::size_t n, const char* what) const {
    if (n > remaining()) {
      Fail(std::string(what) + " needs " + std::to_string(n) + " bytes but only " + std::to_string(remaining()) +
           " remain");
    }
  }
  std::string_view bytes_;
  std::string origin_;
  std::size_t pos_ = 0;
};

bool ReadAt(int fd, std::uint64_t offset, char* out, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::pread(fd, out + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::string EncodeDirectory(const Directory& d) {
  std::string out;
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(d.sources.size()));
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(d.channels.size()));
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(d.calibs.size()));
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(d.scenes.size()));
  Put<std::uint32_t>(out, static_cast<std::uint32_t>(d.blocks.size()));
  for (const SourceStamp& s : d.sources) {
    PutString(out, s.name);
    Put(out, s.size);
    Put(out, s.mtime_ns);
    Put(out, s.content_hash);
  }
  for (const std::string& c : d.channels) PutString(out, c);
  for (const Calib& c : d.calibs) {
    Put(out, c.channel);
    for (double x : c.translation) Put(out, x);
    for (double x : c.rotation) Put(out, x);
    for (double x : c.camera_intrinsic) Put(out, x);
  }
  for (const Scene& s : d.scenes) {
    for (const std::string* f : {&s.token, &s.name, &s.description, &s.log_token, &s.logfile, &s.vehicle,
                                 &s.date_captured, &s.location}) {
      PutString(out, *f);
    }
    Put(out, s.nbr_samples);
  }
  for (const Block& b : d.blocks) {
    Put(out, b.scene);
    Put(out, b.channel);
    Put(out, b.frames);
    Put(out, b.key_frames);
    Put(out, b.offset);
    Put(out, b.size);
    Put(out, b.checksum);
  }
  return out;
}

}  // namespace

std::uint64_t Checksum(const char* data, std::size_t size) {
  std::uint64_t h = 0x243F6A8885A308D3ull ^ size;
  std::size_t i = 0;
  for (; i + 8 <= size; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + i, 8);
    h = (h ^ w) * 0x9E3779B97F4A7C15ull;
    h ^= h >> 29;
  }
  std::uint64_t tail = 0;
  std::memcpy(&tail, data + i, size - i);
  h = (h ^ tail) * 0x9E3779B97F4A7C15ull;
  return h ^ (h >> 32);
}

std::uint64_t ContentHash(const std::filesystem::path& table) {
  const ReadableFile file = ReadableFile::Open(table, "a nuScenes JSON table");
  const std::uint64_t size = file.size();
  // (offset, length) of the ranges hashed, in file order.
  std::vector<std::pair<std::uint64_t, std::uint64_t>> ranges;
  if (size <= kFullHashBytes) {
    ranges.emplace_back(0, size);
  } else {
    ranges.emplace_back(0, kEdgeHashBytes);
    const std::uint64_t inner_begin = kEdgeHashBytes;
    const std::uint64_t inner_span = size - 2 * kEdgeHashBytes - kChunkHashBytes;
    for (std::size_t i = 0; i + 2 < kSampledChunks; ++i) {
      ranges.emplace_back(inner_begin + inner_span * i / (kSampledChunks - 3), kChunkHashBytes);
    }
    ranges.emplace_back(size - kEdgeHashBytes, kEdgeHashBytes);
  }
  std::uint64_t h = Checksum(reinterpret_cast<const char*>(&size), sizeof(size));
  std::string buffer;
  for (const auto& [offset, length] : ranges) {
    constexpr std::uint64_t kStep = std::uint64_t{4} << 20;
    for (std::uint64_t done = 0; done < length; done += kStep) {
      buffer.resize(static_cast<std::size_t>(std::min(kStep, length - done)));
      file.ReadAt(offset + done, buffer.data(), buffer.size());
      const std::uint64_t part = Checksum(buffer.data(), buffer.size());
      h = (h ^ part) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 31;
    }
  }
  return h;
}

void AppendFrame(const Frame& frame, std::string& out) {
  // One resize and fixed-size copies: this runs for every camera frame of the
  // dataset, and per-field appends cost a library call each.
  const std::size_t size = kMinFrameBytes + frame.token.size() + frame.time_text.size() + frame.filename.size();
  const std::size_t start = out.size();
  out.resize(start + size);
  char* p = out.data() + start;
  const auto put = [&p](auto value) {
    std::memcpy(p, &value, sizeof(value));
    p += sizeof(value);
  };
  const auto put_string = [&](std::string_view s) {
    put(static_cast<std::uint32_t>(s.size()));
    std::memcpy(p, s.data(), s.size());
    p += s.size();
  };
  put(frame.t_ns);
  for (double x : frame.ego_translation) put(x);
  for (double x : frame.ego_rotation) put(x);
  put(frame.calib);
  put(frame.width);
  put(frame.height);
  put(static_cast<std::uint32_t>(frame.key_frame ? 1u : 0u));
  put_string(frame.token);
  put_string(frame.time_text);
  put_string(frame.filename);
}

DecodedBlock DecodeFrames(std::string bytes, std::size_t count, std::size_t calibs, const std::string& origin) {
  DecodedBlock block;
  block.storage = std::move(bytes);
  Reader reader(block.storage, origin);
  if (count > block.storage.size() / kMinFrameBytes) {
    reader.Fail("frame count " + std::to_string(count) + " exceeds what the block's " +
                std::to_string(block.storage.size()) + " bytes can hold");
  }
  block.frames.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    Frame f;
    f.t_ns = reader.Get<std::int64_t>("t_ns");
    for (double& x : f.ego_translation) x = reader.Get<double>("ego translation");
    for (double& x : f.ego_rotation) x = reader.Get<double>("ego rotation");
    f.calib = reader.Get<std::uint32_t>("calib");
    f.width = reader.Get<std::uint32_t>("width");
    f.height = reader.Get<std::uint32_t>("height");
    f.key_frame = (reader.Get<std::uint32_t>("flags") & 1u) != 0;
    f.token = reader.GetString("token");
    f.time_text = reader.GetString("timestamp");
    f.filename = reader.GetString("filename");
    if (f.calib >= calibs) reader.Fail("frame " + std::to_string(i) + " references calib " + std::to_string(f.calib));
    block.frames.push_back(f);
  }
  if (reader.remaining() != 0) reader.Fail(std::to_string(reader.remaining()) + " unexpected bytes after the frames");
  return block;
}

std::string WriteIndex(const std::filesystem::path& path, Directory& directory,
                       const std::function<std::string(std::size_t)>& encode_block) {
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  try {
    AtomicFile out(path);
    // The header goes first as a placeholder; its sizes and checksum are
    // known once the blocks and the directory are written.
    std::string header(kHeaderBytes, '\0');
    out.Write(header);
    std::uint64_t offset = kHeaderBytes;
    for (std::size_t i = 0; i < directory.blocks.size(); ++i) {
      const std::string bytes = encode_block(i);
      directory.blocks[i].offset = offset;
      directory.blocks[i].size = bytes.size();
      directory.blocks[i].checksum = Checksum(bytes.data(), bytes.size());
      out.Write(bytes);
      offset += bytes.size();
    }
    const std::string dir = EncodeDirectory(directory);
    out.Write(dir);
    header.clear();
    header.append(kMagic, sizeof(kMagic));
    Put(header, kFormatVersion);
    Put(header, kByteOrderMark);
    Put<std::uint64_t>(header, offset + dir.size());
    Put<std::uint64_t>(header, offset);
    Put<std::uint64_t>(header, dir.size());
    Put<std::uint64_t>(header, Checksum(dir.data(), dir.size()));
    out.WriteAt(0, header);
    out.Commit();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Directory ReadDirectory(const std::filesystem::path& path) {
  const std::string origin = path.string();
  const ReadableFile file = ReadableFile::Open(path, "a vo-bench nuScenes index");
  const std::uint64_t file_size = file.size();
  std::string header(kHeaderBytes, '\0');
  if (file_size < kHeaderBytes || !ReadAt(file.fd(), 0, header.data(), header.size())) {
    throw InputError(origin + ": " + std::to_string(file_size) + " bytes; expected at least the " +
                     std::to_string(kHeaderBytes) + "-byte header of a vo-bench nuScenes index");
  }
  if (std::memcmp(header.data(), kMagic, sizeof(kMagic)) != 0) {
    throw InputError(origin + ": bad magic; expected a vo-bench nuScenes index (VOBNUSCI)");
  }
  Reader h(std::string_view(header).substr(sizeof(kMagic)), origin);
  const auto version = h.Get<std::uint32_t>("format version");
  const auto mark = h.Get<std::uint32_t>("byte-order mark");
  const auto stored_size = h.Get<std::uint64_t>("file size");
  const auto dir_offset = h.Get<std::uint64_t>("directory offset");
  const auto dir_size = h.Get<std::uint64_t>("directory size");
  const auto dir_checksum = h.Get<std::uint64_t>("directory checksum");
  if (version != kFormatVersion) {
    throw InputError(origin + ": index format version " + std::to_string(version) + "; expected " +
                     std::to_string(kFormatVersion));
  }
  if (mark != kByteOrderMark) throw InputError(origin + ": written with another byte order");
  if (stored_size != file_size || dir_offset < kHeaderBytes || dir_offset > file_size ||
      dir_size != file_size - dir_offset) {
    throw InputError(origin + ": header says " + std::to_string(stored_size) + " bytes with the directory at " +
                     std::to_string(dir_offset) + " (+" + std::to_string(dir_size) + "), the file has " +
                     std::to_string(file_size) + "; expected consistent sizes (truncated or corrupted index)");
  }
  std::string bytes(static_cast<std::size_t>(dir_size), '\0');
  if (!ReadAt(file.fd(), dir_offset, bytes.data(), bytes.size())) throw InputError(origin + ": read error");
  if (Checksum(bytes.data(), bytes.size()) != dir_checksum) {
    throw InputError(origin + ": directory checksum mismatch; expected an intact index (corrupted)");
  }
  Reader r(bytes, origin);
  Directory d;
  const auto n_sources = r.Get<std::uint32_t>("source count");
  const auto n_channels = r.Get<std::uint32_t>("channel count");
  const auto n_calibs = r.Get<std::uint32_t>("calib count");
  const auto n_scenes = r.Get<std::uint32_t>("scene count");
  const auto n_blocks = r.Get<std::uint32_t>("block count");
  const std::uint64_t needed = n_sources * kMinSourceBytes + n_channels * kMinChannelBytes + n_calibs * kCalibBytes +
                               n_scenes * kMinSceneBytes + n_blocks * kBlockBytes;
  if (needed > r.remaining()) {
    r.Fail("counts (sources " + std::to_string(n_sources) + ", channels " + std::to_string(n_channels) +
           ", calibs " + std::to_string(n_calibs) + ", scenes " + std::to_string(n_scenes) + ", blocks " +
           std::to_string(n_blocks) + ") need at least " + std::to_string(needed) + " bytes, the directory has " +
           std::to_string(r.remaining()));
  }
  d.sources.resize(n_sources);
  for (SourceStamp& s : d.sources) {
    s.name = std::string(r.GetString("source name"));
    s.size = r.Get<std::uint64_t>("source size");
    s.mtime_ns = r.Get<std::int64_t>("source mtime");
    s.content_hash = r.Get<std::uint64_t>("source content hash");
  }
  d.channels.resize(n_channels);
  for (std::string& c : d.channels) c = std::string(r.GetString("channel"));
  d.calibs.resize(n_calibs);
  for (Calib& c : d.calibs) {
    c.channel = r.Get<std::uint32_t>("calib channel");
    if (c.channel >= n_channels) r.Fail("calib channel " + std::to_string(c.channel) + " out of range");
    for (double& x : c.translation) x = r.Get<double>("calib translation");
    for (double& x : c.rotation) x = r.Get<double>("calib rotation");
    for (double& x : c.camera_intrinsic) x = r.Get<double>("camera_intrinsic");
  }
  d.scenes.resize(n_scenes);
  for (Scene& s : d.scenes) {
    for (std::string* f : {&s.token, &s.name, &s.description, &s.log_token, &s.logfile, &s.vehicle,
                           &s.date_captured, &s.location}) {
      *f = std::string(r.GetString("scene string"));
    }
    s.nbr_samples = r.Get<std::uint32_t>("nbr_samples");
  }
  d.blocks.resize(n_blocks);
  for (Block& b : d.blocks) {
    b.scene = r.Get<std::uint32_t>("block scene");
    b.channel = r.Get<std::uint32_t>("block channel");
    b.frames = r.Get<std::uint32_t>("block frames");
    b.key_frames = r.Get<std::uint32_t>("block key frames");
    b.offset = r.Get<std::uint64_t>("block offset");
    b.size = r.Get<std::uint64_t>("block size");
    b.checksum = r.Get<std::uint64_t>("block checksum");
    if (b.scene >= n_scenes || b.channel >= n_channels || b.key_frames > b.frames ||
        b.offset < kHeaderBytes || b.offset > dir_offset || b.size > dir_offset - b.offset ||
        b.frames > b.size / kMinFrameBytes) {
      r.Fail("block (scene " + std::to_string(b.scene) + ", channel " + std::to_string(b.channel) + ", " +
             std::to_string(b.frames) + " frames at " + std::to_string(b.offset) + " +" + std::to_string(b.size) +
             ") out of range");
    }
  }
  if (r.remaining() != 0) r.Fail(std::to_string(r.remaining()) + " unexpected bytes after the directory");
  return d;
}

std::string ReadBlock(const std::filesystem::path& path, const Block& block) {
  const std::string origin = path.string();
  const ReadableFile file = ReadableFile::Open(path, "a vo-bench nuScenes index");
  if (block.offset > file.size() || block.size > file.size() - block.offset) {
    throw InputError(origin + ": block at " + std::to_string(block.offset) + " +" + std::to_string(block.size) +
                     " lies outside the file; expected an intact index (changed since it was opened?)");
  }
  std::string bytes(static_cast<std::size_t>(block.size), '\0');
  if (!ReadAt(file.fd(), block.offset, bytes.data(), bytes.size())) throw InputError(origin + ": read error");
  if (Checksum(bytes.data(), bytes.size()) != block.checksum) {
    throw InputError(origin + ": checksum mismatch in the block at byte " + std::to_string(block.offset) +
                     "; expected an intact index (corrupted: delete it to rebuild)");
  }
  return bytes;
}

}  // namespace vo::nuscenes_index
