#pragma once

// The one rule for opening files that users and datasets name, used by every
// reader and validator:
//  - containment: a path that comes from a dataset (built by a loader or read
//    from its metadata) is resolved after symlinks and ".." and refused when it
//    lands outside the dataset root (ResolveInsideRoot, RequireInsideRoot);
//  - regular files only: a FIFO, device, socket or directory is refused before
//    anything blocks on it (ReadableFile::Open), so a named pipe given as a
//    trajectory, an image or a table never hangs a command;
//  - sizes are known before reading: ReadWholeFile refuses a file above the
//    caller's bound instead of allocating for it.
// Every refusal is an InputError naming the path and what was expected.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <new>
#include <optional>
#include <string>
#include <string_view>

#include "util/input_error.h"

namespace vo {

// An open regular file, read by offset (pread), closed on destruction.
class ReadableFile {
 public:
  // Opens `path` read-only. `expected` completes the message when the path is
  // not a regular file ("expected a trajectory file"); empty: "a regular file".
  static ReadableFile Open(const std::filesystem::path& path, const std::string& expected = "");

  ReadableFile(ReadableFile&& other) noexcept;
  ReadableFile& operator=(ReadableFile&& other) noexcept;
  ReadableFile(const ReadableFile&) = delete;
  ReadableFile& operator=(const ReadableFile&) = delete;
  ~ReadableFile();

  const std::string& name() const { return name_; }
  // The descriptor, for sequential readers (read(2), posix_fadvise).
  int fd() const { return fd_; }
  // The size fstat gave when the file was opened.
  std::uint64_t size() const { return size_; }
  // Up to `count` bytes at `offset`; fewer only at the end of the file.
  std::size_t ReadSomeAt(std::uint64_t offset, void* buffer, std::size_t count) const;
  // Exactly `count` bytes at `offset`; InputError when the file is shorter
  // (it shrank while being read) or the read fails.
  void ReadAt(std::uint64_t offset, void* buffer, std::size_t count) const;

 private:
  ReadableFile(int fd, std::string name, std::uint64_t size) : fd_(fd), name_(std::move(name)), size_(size) {}
  int fd_ = -1;
  std::string name_;
  std::uint64_t size_ = 0;
};

// The whole of a regular file of at most `max_bytes` (InputError "N bytes;
// expected at most M (what)" above). `what` names the kind of file for the
// messages ("a KITTI calibration file").
std::string ReadWholeFile(const std::filesystem::path& path, std::uint64_t max_bytes, const std::string& what);

// Up to the first `count` bytes of `path` when it is a readable regular file,
// "" otherwise (missing, a FIFO, a device, unreadable): for format detection,
// which looks at a file's start, must never block and never throws.
std::string FileHeadOrEmpty(const std::filesystem::path& path, std::size_t count);

// Runs `read` and turns an allocation failure into an InputError naming
// `file`: what a reader allocates is bounded by its input, so running out of
// memory means the input is too large for this machine, and the message says
// which input (never "internal error: std::bad_alloc").
template <typename Read>
auto ReadWithinMemory(const std::string& file, Read&& read) -> decltype(read()) {
  try {
    return read();
  } catch (const std::bad_alloc&) {
    throw InputError(file + ": not enough memory to read it; expected an input this machine can hold");
  }
}

// `text` without a leading UTF-8 byte order mark. Editors on Windows write
// one; every text reader accepts it the same way (and nothing else unusual).
std::string_view WithoutUtf8Bom(std::string_view text);

// The dataset root as every containment check sees it: absolute, with every
// symlink resolved. InputError when the root cannot be resolved.
std::filesystem::path CanonicalRoot(const std::filesystem::path& root);

// Resolves `relative` (a path read from dataset metadata) against `root` and
// returns the absolute, symlink-resolved result. Throws InputError naming
// `origin` (the file and field the path came from) when the path is empty,
// absolute, escapes the root through "..", or resolves through a symlink to a
// place outside the root. The target need not exist.
std::filesystem::path ResolveInsideRoot(const std::filesystem::path& root, const std::string& relative,
                                        const std::string& origin);

// The same rule for a path a loader built itself (root / "sequences/00/...",
// absolute or relative to the working directory): the resolved path, or
// InputError naming `path` when it resolves outside `root`. The target need
// not exist.
std::filesystem::path RequireInsideRoot(const std::filesystem::path& root, const std::filesystem::path& path);

// The resolved `path` when it lands inside `root`, nullopt when it does not
// or cannot be resolved: for a dataset with a second root (the plain layout's
// image links into the dataset it was converted from), tried before
// RequireInsideRoot on the first.
std::optional<std::filesystem::path> ResolvedInside(const std::filesystem::path& root,
                                                    const std::filesystem::path& path);

}  // namespace vo
