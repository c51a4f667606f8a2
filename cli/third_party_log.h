#pragma once

// Quiet terminals for `vo-bench run`: the libraries inside vo-bench write
// their own diagnostics straight to standard error (Ceres through glog:
// "Linear solver failure ...", OpenCV warnings, libjpeg's "Corrupt JPEG
// data", libpng's profile complaints), which would land in the middle of the
// live progress line. While a ThirdPartyLog is alive, file descriptor 2 is a
// pipe that a thread copies line by line into the run log (each line
// prefixed "[third-party] ") and counts; vo-bench's own messages go to
// terminal(), the original standard error. The destructor puts descriptor 2
// back, so an error leaving the command prints where the user sees it; a log
// it created and nothing was written to is removed then.
//
// Catching the descriptor rather than each library's logging hook is the one
// way that covers all of them: glog, OpenCV's logger and the image codecs
// each have their own (or none).

#include <atomic>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <thread>

namespace vo::cli {

class ThirdPartyLog {
 public:
  // Throws InputError naming `log` when it cannot be opened for appending.
  explicit ThirdPartyLog(const std::filesystem::path& log);
  ~ThirdPartyLog();
  ThirdPartyLog(const ThirdPartyLog&) = delete;
  ThirdPartyLog& operator=(const ThirdPartyLog&) = delete;

  // The original standard error, for vo-bench's own progress and messages.
  std::FILE* terminal() const { return terminal_; }
  // Restores descriptor 2 and copies what is still in the pipe; idempotent.
  void Stop();
  // Lines copied into the log (final after Stop()).
  std::size_t lines() const { return lines_.load(); }

 private:
  void Copy();

  std::filesystem::path log_;
  bool created_ = false;  // the log did not exist before this run
  int log_fd_ = -1;
  int saved_fd_ = -1;  // the original descriptor 2
  int read_fd_ = -1;   // the pipe's read end
  std::FILE* terminal_ = nullptr;
  std::atomic<std::size_t> lines_{0};
  std::thread reader_;
  bool stopped_ = false;                 // Stop() ran (the owning thread only)
  std::atomic<bool> stop_requested_{false};  // descriptor 2 restored: the reader ends when the pipe is quiet
};

}  // namespace vo::cli
