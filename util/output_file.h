#pragma once

// The one way vo-bench writes a file or a folder of results: into a temporary
// name in the same folder, flushed to disk, then renamed onto the target. A
// reader (or a retry after a failure) sees either nothing / the old file or
// the complete new one, never a half-written file. On any failure the
// temporary is removed and the InputError says why, with the system's text
// ("No space left on device", "File too large", "Permission denied").

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

namespace vo {

// One file. Write() as often as needed, then Commit(); an AtomicFile
// destroyed without Commit() (an exception on the way) removes its temporary
// and leaves the target as it was.
//
// What the target already is decides how it is written:
//  - nothing, or a regular file: staged as ".<name>.tmp-<pid>-<n>" beside it
//    and renamed onto it; an existing file keeps its permission bits;
//  - a symlink: followed, and the file it points to is the one staged and
//    replaced (a rename onto the link would replace the link);
//  - a device, FIFO or pipe (/dev/null, /dev/stdout, a shell's >(...)):
//    written directly, as the shell's ">" would, since there is nothing to
//    stage beside it and renaming onto it would put a regular file in place
//    of the device;
//  - a directory: refused.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void Write(std::string_view bytes);
  // Overwrites bytes written before, at `offset` (a header whose sizes are
  // known only at the end: the nuScenes index); later Write()s append again.
  // Staged files only: a device or pipe written directly cannot seek.
  void WriteAt(std::uint64_t offset, std::string_view bytes);
  // For writers that print with fprintf: a stream into memory, written with
  // Write's checks at Commit, so that a failure is reported with the
  // system's own reason (a failed fprintf leaves no trustworthy errno).
  // Use either stream() or Write() on one AtomicFile, not both.
  std::FILE* stream();
  // Flushes, fsyncs, closes and renames onto the target (replacing it).
  void Commit();

  const std::filesystem::path& target() const { return target_; }
  // Empty when the target is written directly (a device or a pipe).
  const std::filesystem::path& temporary() const { return temporary_; }

 private:
  [[noreturn]] void Fail(const std::string& what, int error);
  std::filesystem::path target_;       // as the user named it, for messages
  std::filesystem::path destination_;  // the file the rename replaces (symlinks followed)
  std::filesystem::path temporary_;
  std::FILE* file_ = nullptr;
  std::FILE* memory_ = nullptr;  // stream(): open_memstream over memory_bytes_
  char* memory_bytes_ = nullptr;
  std::size_t memory_size_ = 0;
  bool replaces_ = false;  // a previous file exists (and stays when this fails)
  bool committed_ = false;
};

// Writes `bytes` as the whole content of `target`, atomically.
void WriteFileAtomically(const std::filesystem::path& target, std::string_view bytes);

// A folder filled under a temporary name ".<name>.tmp-<pid>-<n>" beside
// `target` and renamed onto it by Commit(); without Commit() the temporary
// folder and everything in it are removed. `target` must not exist or be an
// empty folder (rename replaces an empty folder only), checked here so that
// nothing is written for an output that could not be published.
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  // Where to write the folder's content until Commit().
  const std::filesystem::path& path() const { return temporary_; }
  const std::filesystem::path& target() const { return target_; }
  // fsyncs the folder and renames it onto the target.
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temporary_;
  bool committed_ = false;
};

// A new name beside `target` for a temporary, unique in this process and
// across processes (pid and a counter): ".<name>.tmp-<pid>-<n>".
std::filesystem::path TemporarySibling(const std::filesystem::path& target);

// fsync of a folder, so that a rename into it survives a crash; InputError
// with the system's reason when it fails.
void SyncDirectory(const std::filesystem::path& dir);

}  // namespace vo
