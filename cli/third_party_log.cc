#include "cli/third_party_log.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "util/input_error.h"

namespace vo::cli {
namespace {

constexpr const char* kPrefix = "[third-party] ";

void WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return;  // the log is gone (disk full): the run itself reports store problems
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

ThirdPartyLog::ThirdPartyLog(const std::filesystem::path& log) : log_(log) {
  std::error_code ec;
  created_ = !std::filesystem::exists(log, ec);
  log_fd_ = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log_fd_ < 0) {
    throw InputError(log.string() + ": cannot open the run log for appending (" + std::strerror(errno) +
                     "); expected a writable path (--log FILE)");
  }
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    ::close(log_fd_);
    throw InputError(std::string("cannot create a pipe for the run log (") + std::strerror(errno) + ")");
  }
  std::fflush(stderr);
  saved_fd_ = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 3);
  const int terminal_fd = saved_fd_ >= 0 ? ::fcntl(saved_fd_, F_DUPFD_CLOEXEC, 3) : -1;
  terminal_ = terminal_fd >= 0 ? ::fdopen(terminal_fd, "w") : nullptr;
  if (terminal_ == nullptr || ::dup2(fds[1], STDERR_FILENO) < 0) {
    const std::string why = std::strerror(errno);
    if (terminal_ != nullptr) std::fclose(terminal_);
    if (saved_fd_ >= 0) ::close(saved_fd_);
    ::close(fds[0]);
    ::close(fds[1]);
    ::close(log_fd_);
    throw InputError("cannot redirect standard error into the run log (" + why + ")");
  }
  ::close(fds[1]);  // descriptor 2 is now the only write end
  read_fd_ = fds[0];
  std::setvbuf(terminal_, nullptr, _IONBF, 0);  // as stderr: progress appears when written
  reader_ = std::thread([this] { Copy(); });
}

ThirdPartyLog::~ThirdPartyLog() { Stop(); }

void ThirdPartyLog::Copy() {
  std::string pending;
  char buffer[4096];
  while (true) {
    pollfd p{read_fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, 100);
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) {
      // Quiet pipe: after Stop() a child process that inherited descriptor 2
      // may still hold the write end, so do not wait for end-of-file.
      if (stop_requested_.load()) break;
      continue;
    }
    if (ready < 0) break;
    const ssize_t n = ::read(read_fd_, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    pending.append(buffer, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (std::size_t nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n', start)) {
      std::string line = pending.substr(start, nl - start);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      WriteAll(log_fd_, kPrefix + line + "\n");
      lines_.fetch_add(1);
      start = nl + 1;
    }
    pending.erase(0, start);
  }
  if (!pending.empty()) {
    WriteAll(log_fd_, kPrefix + pending + "\n");
    lines_.fetch_add(1);
  }
}

void ThirdPartyLog::Stop() {
  if (stopped_) return;
  stopped_ = true;
  std::fflush(stderr);
  ::dup2(saved_fd_, STDERR_FILENO);  // closes vo-bench's write end of the pipe: end-of-file for the reader
  stop_requested_.store(true);
  if (reader_.joinable()) reader_.join();
  ::close(read_fd_);
  ::close(log_fd_);
  // A log this run created and nobody wrote to (bad input stopped the run
  // before any work, or a quiet run) is not left behind.
  std::error_code ec;
  if (created_ && std::filesystem::is_regular_file(log_, ec) && std::filesystem::file_size(log_, ec) == 0 && !ec) {
    std::filesystem::remove(log_, ec);
  }
  ::close(saved_fd_);
  std::fclose(terminal_);
  terminal_ = stderr;
}

}  // namespace vo::cli
