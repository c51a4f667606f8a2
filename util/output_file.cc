#include "util/output_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

std::string Reason(int error) { return std::strerror(error); }

fs::path ParentOf(const fs::path& target) {
  const fs::path parent = target.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

}  // namespace

fs::path TemporarySibling(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const std::string name = "." + target.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                           std::to_string(counter.fetch_add(1));
  return ParentOf(target) / name;
}

void SyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw InputError(dir.string(), 0, "cannot open the folder to sync it: " + Reason(errno));
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  // Some file systems cannot fsync a folder (EINVAL); the rename is then as
  // durable as they make it, which is not a write failure.
  if (result != 0 && error != EINVAL) throw InputError(dir.string(), 0, "cannot sync the folder: " + Reason(error));
}

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  if (target_.empty()) throw InputError("empty output file name; expected a file to write");
  destination_ = target_;
  mode_t keep_mode = 0;
  struct stat st {};
  if (::stat(target_.c_str(), &st) == 0) {  // follows symlinks
    if (S_ISDIR(st.st_mode)) throw InputError(target_.string(), 0, "is a directory; expected a file name to write");
    if (!S_ISREG(st.st_mode)) {
      const int fd = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd < 0) throw InputError(target_.string(), 0, "cannot open for writing: " + Reason(errno));
      file_ = ::fdopen(fd, "wb");
      if (file_ == nullptr) {
        const int error = errno;
        ::close(fd);
        throw InputError(target_.string(), 0, "cannot write: " + Reason(error));
      }
      return;
    }
    std::error_code ec;
    const fs::path resolved = fs::canonical(target_, ec);
    if (!ec) destination_ = resolved;
    keep_mode = st.st_mode & 07777;
    replaces_ = true;
  } else {
    // A dangling link (or a chain of them): the file is created where the
    // last one points, as ">" does.
    std::error_code ec;
    for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(destination_, ec)); ++hops) {
      const fs::path next = fs::read_symlink(destination_, ec);
      if (ec) break;
      destination_ = next.is_absolute() ? next : ParentOf(destination_) / next;
    }
  }
  for (int attempt = 0; attempt < 100 && file_ == nullptr; ++attempt) {
    temporary_ = TemporarySibling(destination_);
    const int fd = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) {
      if (errno == EEXIST) continue;  // a leftover of a killed process with the same pid
      temporary_.clear();
      throw InputError(target_.string(), 0,
                       "cannot create a file in " + ParentOf(destination_).string() + ": " + Reason(errno));
    }
    if (keep_mode != 0) (void)::fchmod(fd, keep_mode);  // best effort: the owner may differ
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      const int error = errno;
      ::close(fd);
      ::unlink(temporary_.c_str());
      temporary_.clear();
      throw InputError(target_.string(), 0, "cannot write: " + Reason(error));
    }
  }
  if (file_ == nullptr) {
    temporary_.clear();
    throw InputError(target_.string(), 0, "cannot create a temporary file beside it");
  }
}

AtomicFile::~AtomicFile() {
  if (memory_ != nullptr) std::fclose(memory_);
  std::free(memory_bytes_);
  if (file_ != nullptr) std::fclose(file_);
  if (!committed_ && !temporary_.empty()) ::unlink(temporary_.c_str());
}

void AtomicFile::Fail(const std::string& what, int error) {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
  if (temporary_.empty()) throw InputError(target_.string(), 0, what + ": " + Reason(error));
  ::unlink(temporary_.c_str());
  throw InputError(target_.string(), 0,
                   what + ": " + Reason(error) +
                       (replaces_ ? " (nothing was written; the previous " + target_.filename().string() + " is unchanged)"
                                  : std::string(" (nothing was written)")));
}

std::FILE* AtomicFile::stream() {
  if (memory_ == nullptr) {
    memory_ = ::open_memstream(&memory_bytes_, &memory_size_);
    if (memory_ == nullptr) Fail("cannot write", errno);
  }
  return memory_;
}

void AtomicFile::Write(std::string_view bytes) {
  if (file_ == nullptr) throw InputError(target_.string(), 0, "cannot write: the file is already closed");
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) Fail("cannot write", errno ? errno : EIO);
}

void AtomicFile::WriteAt(std::uint64_t offset, std::string_view bytes) {
  if (file_ == nullptr) throw InputError(target_.string(), 0, "cannot write: the file is already closed");
  if (temporary_.empty()) {
    throw InputError(target_.string(), 0, "cannot write: a device or pipe cannot seek; expected a regular file");
  }
  errno = 0;
  if (std::fflush(file_) != 0 || ::fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0) {
    Fail("cannot write", errno ? errno : EIO);
  }
  Write(bytes);
  if (::fseeko(file_, 0, SEEK_END) != 0) Fail("cannot write", errno ? errno : EIO);
}

void AtomicFile::Commit() {
  if (file_ == nullptr) throw InputError(target_.string(), 0, "cannot write: the file is already closed");
  if (memory_ != nullptr) {
    std::FILE* memory = memory_;
    memory_ = nullptr;
    if (std::fclose(memory) != 0) Fail("cannot write", errno);  // only memory can fail here
    Write(std::string_view(memory_bytes_, memory_size_));
  }
  errno = 0;
  if (std::ferror(file_) != 0) Fail("cannot write", errno ? errno : EIO);
  if (std::fflush(file_) != 0) Fail("cannot write", errno);
  const bool direct = temporary_.empty();
  // A pipe or device has no disk to sync to (fsync says EINVAL).
  if (!direct && ::fsync(::fileno(file_)) != 0) Fail("cannot write to disk", errno);
  std::FILE* file = file_;
  file_ = nullptr;
  if (std::fclose(file) != 0) {
    const int error = errno;
    if (direct) throw InputError(target_.string(), 0, "cannot write: " + Reason(error));
    ::unlink(temporary_.c_str());
    throw InputError(target_.string(), 0, "cannot write: " + Reason(error) + " (nothing was written)");
  }
  if (direct) {
    committed_ = true;
    return;
  }
  if (::rename(temporary_.c_str(), destination_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temporary_.c_str());
    throw InputError(target_.string(), 0, "cannot replace: " + Reason(error) + " (nothing was written)");
  }
  committed_ = true;
  SyncDirectory(ParentOf(destination_));
}

void WriteFileAtomically(const fs::path& target, std::string_view bytes) {
  AtomicFile file(target);
  file.Write(bytes);
  file.Commit();
}

AtomicDirectory::AtomicDirectory(fs::path target) : target_(std::move(target)) {
  if (target_.empty()) throw InputError("empty output folder name; expected a folder to write");
  std::error_code ec;
  // A symlink to an empty folder: that folder is the one replaced (a rename
  // onto the link would fail with "Not a directory" after all the work).
  if (fs::is_symlink(fs::symlink_status(target_, ec)) && fs::is_directory(target_, ec)) {
    const fs::path resolved = fs::canonical(target_, ec);
    if (!ec) target_ = resolved;
  }
  if (fs::exists(target_, ec)) {
    if (!fs::is_directory(target_, ec)) {
      throw InputError(target_.string(), 0, "exists and is not a folder; expected a new or empty folder");
    }
    if (!fs::is_empty(target_, ec)) {
      throw InputError(target_.string(), 0, "exists and is not an empty folder; expected a new or empty folder");
    }
  }
  const fs::path parent = ParentOf(target_);
  if (!fs::is_directory(parent, ec)) {
    throw InputError(target_.string(), 0, "its parent folder " + parent.string() + " does not exist");
  }
  for (int attempt = 0; attempt < 100 && temporary_.empty(); ++attempt) {
    const fs::path candidate = TemporarySibling(target_);
    if (::mkdir(candidate.c_str(), 0777) == 0) {
      temporary_ = candidate;
    } else if (errno != EEXIST) {
      throw InputError(target_.string(), 0, "cannot create a folder in " + parent.string() + ": " + Reason(errno));
    }
  }
  if (temporary_.empty()) throw InputError(target_.string(), 0, "cannot create a temporary folder beside it");
}

AtomicDirectory::~AtomicDirectory() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);
}

void AtomicDirectory::Commit() {
  SyncDirectory(temporary_);
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    throw InputError(target_.string(), 0,
                     "cannot move the finished folder into place: " + Reason(errno) + " (nothing was written)");
  }
  committed_ = true;
  SyncDirectory(ParentOf(target_));
}

}  // namespace vo
