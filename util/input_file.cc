#include "util/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <utility>

#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

std::string Reason(int error) { return std::strerror(error); }

// What a non-regular file is, for the message.
std::string KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

std::string Expected(const std::string& expected) { return expected.empty() ? "a regular file" : expected; }

bool IsInside(const fs::path& root, const fs::path& path) {
  auto r = root.begin();
  auto p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (r->empty()) continue;  // trailing separator
    if (p == path.end() || *r != *p) return false;
  }
  return true;
}

// `path` with every existing symlink resolved and ".." removed; the part that
// does not exist is appended lexically. realpath(3) first: one call for the
// common case of an existing file.
fs::path Resolve(const fs::path& path, std::error_code& ec) {
  ec.clear();
  const fs::path absolute = fs::absolute(path, ec);
  if (ec) return {};
  std::unique_ptr<char, decltype(&std::free)> real(::realpath(absolute.c_str(), nullptr), &std::free);
  if (real) return fs::path(real.get());
  if (errno != ENOENT && errno != ENOTDIR) {
    ec = std::error_code(errno, std::generic_category());
    return {};
  }
  return fs::weakly_canonical(absolute, ec);
}

}  // namespace

ReadableFile ReadableFile::Open(const fs::path& path, const std::string& expected) {
  const std::string name = path.string();
  if (name.empty()) throw InputError("empty file name; expected " + Expected(expected));
  // stat first: opening a device can have effects (a tape rewinds), and a
  // FIFO is refused without opening it.
  struct stat before {};
  if (::stat(name.c_str(), &before) != 0) {
    throw InputError(name, 0, "cannot open: " + Reason(errno) + "; expected " + Expected(expected));
  }
  if (!S_ISREG(before.st_mode)) {
    throw InputError(name, 0, "is " + KindOf(before.st_mode) + "; expected " + Expected(expected));
  }
  // O_NONBLOCK: if the path was swapped for a FIFO since the stat, the open
  // still returns at once and the fstat below refuses it.
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) throw InputError(name, 0, "cannot open: " + Reason(errno));
  struct stat after {};
  if (::fstat(fd, &after) != 0 || !S_ISREG(after.st_mode)) {
    const mode_t mode = after.st_mode;
    ::close(fd);
    throw InputError(name, 0, "is " + KindOf(mode) + "; expected " + Expected(expected));
  }
  return ReadableFile(fd, name, static_cast<std::uint64_t>(after.st_size));
}

ReadableFile::ReadableFile(ReadableFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)), name_(std::move(other.name_)), size_(other.size_) {}

ReadableFile& ReadableFile::operator=(ReadableFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    name_ = std::move(other.name_);
    size_ = other.size_;
  }
  return *this;
}

ReadableFile::~ReadableFile() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t ReadableFile::ReadSomeAt(std::uint64_t offset, void* buffer, std::size_t count) const {
  std::size_t done = 0;
  auto* out = static_cast<char*>(buffer);
  while (done < count) {
    const ssize_t n = ::pread(fd_, out + done, count - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(name_, 0, "cannot read: " + Reason(errno));
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  return done;
}

void ReadableFile::ReadAt(std::uint64_t offset, void* buffer, std::size_t count) const {
  const std::size_t got = ReadSomeAt(offset, buffer, count);
  if (got != count) {
    throw InputError(name_, 0,
                     "file ends at byte " + std::to_string(offset + got) + "; expected " + std::to_string(count) +
                         " bytes at offset " + std::to_string(offset) + " (truncated, or changed while read)");
  }
}

std::string ReadWholeFile(const fs::path& path, std::uint64_t max_bytes, const std::string& what) {
  const ReadableFile file = ReadableFile::Open(path, what);
  if (file.size() > max_bytes) {
    throw InputError(file.name(), 0,
                     std::to_string(file.size()) + " bytes; expected " + Expected(what) + " of at most " +
                         std::to_string(max_bytes) + " bytes");
  }
  std::string text;
  try {
    text.resize(static_cast<std::size_t>(file.size()));
  } catch (const std::bad_alloc&) {
    throw InputError(file.name(), 0,
                     "not enough memory to read its " + std::to_string(file.size()) + " bytes");
  }
  text.resize(file.ReadSomeAt(0, text.data(), text.size()));
  return text;
}

std::string FileHeadOrEmpty(const fs::path& path, std::size_t count) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return "";
  std::string head(count, '\0');
  try {
    head.resize(ReadableFile::Open(path).ReadSomeAt(0, head.data(), head.size()));
  } catch (const InputError&) {
    return "";
  }
  return head;
}

std::string_view WithoutUtf8Bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

fs::path CanonicalRoot(const fs::path& root) {
  std::error_code ec;
  const fs::path resolved = Resolve(root, ec);
  if (ec) throw InputError(root.string() + ": cannot resolve the dataset root (" + ec.message() + ")");
  return resolved;
}

fs::path ResolveInsideRoot(const fs::path& root, const std::string& relative, const std::string& origin) {
  if (relative.empty()) throw InputError(origin + ": empty path; expected a path relative to the dataset root");
  if (relative.find('\0') != std::string::npos) throw InputError(origin + ": path contains a NUL byte");
  const fs::path rel(relative);
  if (rel.is_absolute()) {
    throw InputError(origin + ": path '" + relative + "' is absolute; expected a path relative to the dataset root");
  }
  const fs::path canonical_root = CanonicalRoot(root);
  std::error_code ec;
  const fs::path resolved = Resolve(canonical_root / rel, ec);
  if (ec) throw InputError(origin + ": cannot resolve '" + relative + "' (" + ec.message() + ")");
  if (!IsInside(canonical_root, resolved)) {
    throw InputError(origin + ": path '" + relative + "' resolves to " + resolved.string() +
                     ", outside the dataset root " + canonical_root.string());
  }
  return resolved;
}

fs::path RequireInsideRoot(const fs::path& root, const fs::path& path) {
  const fs::path canonical_root = CanonicalRoot(root);
  std::error_code ec;
  const fs::path resolved = Resolve(path, ec);
  if (ec) throw InputError(path.string() + ": cannot resolve (" + ec.message() + ")");
  if (!IsInside(canonical_root, resolved)) {
    throw InputError(path.string() + ": resolves to " + resolved.string() + ", outside the dataset root " +
                     canonical_root.string() + "; expected every file of a dataset inside its root");
  }
  return resolved;
}

std::optional<fs::path> ResolvedInside(const fs::path& root, const fs::path& path) {
  std::error_code ec;
  const fs::path canonical_root = Resolve(root, ec);
  if (ec) return std::nullopt;
  const fs::path resolved = Resolve(path, ec);
  if (ec || !IsInside(canonical_root, resolved)) return std::nullopt;
  return resolved;
}

}  // namespace vo
