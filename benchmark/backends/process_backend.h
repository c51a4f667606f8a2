#pragma once

// A backend in another process speaking line-delimited JSON over its stdin and
// stdout (protocol 1, docs/plugins.md). The child is started from an argv list
// with posix_spawnp: no shell, and the runner never puts dataset strings
// (sequence ids, descriptions, paths) into that list; they travel only inside
// protocol messages. stderr is captured line by line.
//
// Every wait is bounded: a child that crashes, hangs, exits early, prints a
// line that is not JSON or answers a non-finite pose gives a BackendError of
// the matching kind, the child is stopped (SIGTERM, then SIGKILL after the
// grace period, to its whole process group) and the next BeginSequence starts
// a fresh one.

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "benchmark/backend.h"

namespace vo {

struct ProcessOptions {
  // Name reported by the backend; empty: the name the child's hello gives.
  std::string name;
  // When set, the child's hello must declare this scale (else kProtocol).
  std::optional<TranslationScale> expected_scale;
  std::chrono::milliseconds startup_timeout{60000};   // spawn to hello (model loading)
  std::chrono::milliseconds frame_timeout{30000};     // one frame to its reply
  std::chrono::milliseconds sequence_timeout{0};      // sequence_begin to the last reply; 0 = none
  std::chrono::milliseconds kill_grace{2000};         // SIGTERM to SIGKILL, and bye to SIGTERM
  std::filesystem::path working_directory;            // empty: inherit
  std::filesystem::path stderr_log;                   // empty: no file; else appended to, "[sequence] line"
  std::function<void(const std::string&)> on_stderr_line;  // called from the runner's thread
};

// Statistics of one backend, for the run log.
struct ProcessStats {
  std::size_t starts = 0;   // children spawned (1 + restarts after failures)
  std::size_t frames = 0;   // frames answered
  std::size_t stderr_lines = 0;
};

class ProcessBackend : public Backend {
 public:
  // Spawns the child and completes the handshake. Throws BackendError
  // (kError when argv[0] cannot be started, else the failure's kind).
  ProcessBackend(std::vector<std::string> argv, ProcessOptions options);
  ~ProcessBackend() override;  // sends bye, waits kill_grace, then stops the child
  ProcessBackend(const ProcessBackend&) = delete;
  ProcessBackend& operator=(const ProcessBackend&) = delete;

  std::string name() const override { return name_; }
  TranslationScale scale() const override { return scale_; }
  void BeginSequence(const SequenceBegin& begin) override;
  std::optional<Rigid3d> ProcessFrame(const FrameInput& frame) override;
  void EndSequence() override;

  const ProcessStats& stats() const { return stats_; }
  // The last stderr lines (at most 20), oldest first.
  std::vector<std::string> StderrTail() const;
  // The child's pid, or -1 when none is running.
  int pid() const;

 private:
  struct Child;
  void Start();
  void Stop(bool polite);
  [[noreturn]] void Fail(BackendFailure kind, const std::string& message);
  void Send(const std::string& line, std::chrono::steady_clock::time_point deadline, const std::string& what);
  std::string ReadLine(std::chrono::steady_clock::time_point deadline, const std::string& what);
  void DrainStderr(bool final_flush);
  void HandleStderrBytes(const char* data, std::size_t size);
  std::string ExitDescription();

  std::vector<std::string> argv_;
  ProcessOptions options_;
  std::unique_ptr<Child> child_;
  std::string name_;
  TranslationScale scale_ = TranslationScale::kMetric;
  ProcessStats stats_;
  std::vector<std::string> stderr_tail_;
  std::string stderr_partial_;
  std::chrono::steady_clock::time_point sequence_deadline_ = std::chrono::steady_clock::time_point::max();
  bool in_sequence_ = false;
  bool first_frame_ = true;
  std::string sequence_id_;  // for the log lines
};

std::unique_ptr<Backend> StartProcessBackend(const std::vector<std::string>& argv, const ProcessOptions& options = {});

}  // namespace vo
