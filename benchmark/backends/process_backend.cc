#include "benchmark/backends/process_backend.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

extern char** environ;

namespace vo {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kProtocolVersion = 1;
constexpr std::size_t kMaxLineBytes = 1 << 20;  // a pose line is ~300 bytes; anything near this is garbage
constexpr std::size_t kStderrTailLines = 20;

void CloseFd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

int MillisecondsUntil(Clock::time_point deadline) {
  const auto now = Clock::now();
  if (deadline <= now) return 0;
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now).count() + 1;
  return static_cast<int>(std::min<long long>(ms, 1 << 30));
}

std::string Clip(const std::string& text, std::size_t size = 160) {
  return text.size() <= size ? text : text.substr(0, size) + "...";
}

std::string ErrnoText(int error) { return std::strerror(error); }

}  // namespace

struct ProcessBackend::Child {
  pid_t pid = -1;
  int in_fd = -1;   // our end of the child's stdin
  int out_fd = -1;  // our end of the child's stdout
  int err_fd = -1;  // read end of the child's stderr
  std::string out_buffer;
  bool reaped = false;
  int status = 0;
  std::ofstream log;

  ~Child() {
    CloseFd(in_fd);
    CloseFd(out_fd);
    CloseFd(err_fd);
  }
  // Non-blocking waitpid; true once the child has exited (status kept).
  bool Reap() {
    if (reaped || pid < 0) return true;
    int s = 0;
    const pid_t r = waitpid(pid, &s, WNOHANG);
    if (r == pid || (r < 0 && errno == ECHILD)) {
      reaped = true;
      status = s;
    }
    return reaped;
  }
  bool WaitExit(std::chrono::milliseconds limit) {
    const auto deadline = Clock::now() + limit;
    while (!Reap()) {
      if (Clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  }
};

ProcessBackend::ProcessBackend(std::vector<std::string> argv, ProcessOptions options)
    : argv_(std::move(argv)), options_(std::move(options)) {
  if (argv_.empty() || argv_[0].empty()) throw BackendError(BackendFailure::kError, "process backend: empty command");
  name_ = options_.name.empty() ? argv_[0] : options_.name;
  Start();
}

ProcessBackend::~ProcessBackend() {
  try {
    Stop(true);
  } catch (...) {  // a destructor never throws; the child is gone either way
  }
}

int ProcessBackend::pid() const { return child_ ? child_->pid : -1; }

std::vector<std::string> ProcessBackend::StderrTail() const { return stderr_tail_; }

void ProcessBackend::Start() {
  auto child = std::make_unique<Child>();
  int in_pair[2], out_pair[2], err_pipe[2];
  // Sockets rather than pipes for stdin/stdout so that writes use
  // MSG_NOSIGNAL: a dead child must not raise SIGPIPE in vo-bench.
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in_pair) != 0) {
    throw BackendError(BackendFailure::kError, "socketpair failed: " + ErrnoText(errno));
  }
  if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, out_pair) != 0) {
    const int e = errno;
    close(in_pair[0]);
    close(in_pair[1]);
    throw BackendError(BackendFailure::kError, "socketpair failed: " + ErrnoText(e));
  }
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    const int e = errno;
    for (int fd : {in_pair[0], in_pair[1], out_pair[0], out_pair[1]}) close(fd);
    throw BackendError(BackendFailure::kError, "pipe failed: " + ErrnoText(e));
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in_pair[1], 0);
  posix_spawn_file_actions_adddup2(&actions, out_pair[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  if (!options_.working_directory.empty()) {
    posix_spawn_file_actions_addchdir_np(&actions, options_.working_directory.c_str());
  }
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t no_signals, all_signals;
  sigemptyset(&no_signals);
  sigfillset(&all_signals);
  posix_spawnattr_setsigmask(&attr, &no_signals);
  posix_spawnattr_setsigdefault(&attr, &all_signals);
  posix_spawnattr_setpgroup(&attr, 0);  // its own group: a timeout stops its children too
  posix_spawnattr_setflags(&attr, static_cast<short>(POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF |
                                                     POSIX_SPAWN_SETPGROUP));
  std::vector<char*> args;
  for (std::string& arg : argv_) args.push_back(arg.data());
  args.push_back(nullptr);
  pid_t pid = -1;
  const int spawn_error = posix_spawnp(&pid, args[0], &actions, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attr);
  close(in_pair[1]);
  close(out_pair[1]);
  close(err_pipe[1]);
  child->in_fd = in_pair[0];
  child->out_fd = out_pair[0];
  child->err_fd = err_pipe[0];
  if (spawn_error != 0) {
    throw BackendError(BackendFailure::kError,
                       "cannot start '" + argv_[0] + "': " + ErrnoText(spawn_error) + " (the method's command)");
  }
  child->pid = pid;
  for (int fd : {child->in_fd, child->out_fd, child->err_fd}) fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  if (!options_.stderr_log.empty()) child->log.open(options_.stderr_log, std::ios::app);
  child_ = std::move(child);
  ++stats_.starts;
  in_sequence_ = false;

  const auto deadline = Clock::now() + options_.startup_timeout;
  nlohmann::json hello = {{"type", "hello"}, {"protocol", kProtocolVersion}, {"host", "vo-bench"}};
  Send(hello.dump() + "\n", deadline, "hello");
  const std::string line = ReadLine(deadline, "hello");
  nlohmann::json reply;
  try {
    reply = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception&) {
    Fail(BackendFailure::kProtocol, "expected a hello message, got a line that is not JSON: '" + Clip(line) + "'");
  }
  if (!reply.is_object() || reply.value("type", "") != "hello") {
    Fail(BackendFailure::kProtocol, "expected {\"type\":\"hello\",...} first, got '" + Clip(line) + "'");
  }
  if (!reply.contains("protocol") || !reply["protocol"].is_number_integer() ||
      reply["protocol"].get<int>() != kProtocolVersion) {
    Fail(BackendFailure::kProtocol, "hello speaks protocol " + (reply.contains("protocol") ? reply["protocol"].dump()
                                                                                          : std::string("(none)")) +
                                        "; vo-bench speaks protocol " + std::to_string(kProtocolVersion));
  }
  const std::string translation = reply.contains("translation") && reply["translation"].is_string()
                                      ? reply["translation"].get<std::string>()
                                      : "";
  if (const std::optional<TranslationScale> scale = ParseTranslationScale(translation)) {
    scale_ = *scale;
  } else {
    Fail(BackendFailure::kProtocol,
         "hello.translation is '" + translation + "'; expected \"metric\" or \"up-to-scale\"");
  }
  if (options_.expected_scale && *options_.expected_scale != scale_) {
    Fail(BackendFailure::kProtocol, "hello declares " + ToString(scale_) + " translation; the method manifest says " +
                                        ToString(*options_.expected_scale));
  }
  if (options_.name.empty() && reply.contains("name") && reply["name"].is_string()) {
    name_ = reply["name"].get<std::string>();
  }
}

void ProcessBackend::Stop(bool polite) {
  if (!child_) return;
  Child& c = *child_;
  if (polite && !c.Reap()) {
    const std::string bye = "{\"type\":\"bye\"}\n";
    (void)send(c.in_fd, bye.data(), bye.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    CloseFd(c.in_fd);  // EOF on stdin: a child that ignores bye still ends its loop
    c.WaitExit(options_.kill_grace);
  }
  if (!c.Reap()) {
    kill(-c.pid, SIGTERM);
    if (!c.WaitExit(options_.kill_grace)) {
      kill(-c.pid, SIGKILL);
      int s = 0;
      while (waitpid(c.pid, &s, 0) < 0 && errno == EINTR) {
      }
      c.reaped = true;
      c.status = s;
    }
  }
  DrainStderr(true);
  child_.reset();
  in_sequence_ = false;
}

std::string ProcessBackend::ExitDescription() {
  if (!child_ || !child_->Reap()) return "closed its stdout";
  const int s = child_->status;
  if (WIFSIGNALED(s)) {
    const int sig = WTERMSIG(s);
    const char* text = strsignal(sig);
    return "was killed by signal " + std::to_string(sig) + " (" + (text != nullptr ? text : "?") + ")";
  }
  if (WIFEXITED(s)) return "exited with status " + std::to_string(WEXITSTATUS(s));
  return "ended";
}

void ProcessBackend::Fail(BackendFailure kind, const std::string& message) {
  std::string full = name_ + ": " + message;
  Stop(false);
  if (!stderr_tail_.empty()) full += " [last stderr line: " + Clip(stderr_tail_.back(), 300) + "]";
  throw BackendError(kind, full);
}

void ProcessBackend::HandleStderrBytes(const char* data, std::size_t size) {
  stderr_partial_.append(data, size);
  std::size_t start = 0;
  for (;;) {
    const std::size_t newline = stderr_partial_.find('\n', start);
    std::string line;
    if (newline != std::string::npos) {
      line = stderr_partial_.substr(start, newline - start);
      start = newline + 1;
    } else if (stderr_partial_.size() - start > 65536) {  // an endless line is logged in pieces
      line = stderr_partial_.substr(start);
      start = stderr_partial_.size();
    } else {
      break;
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    ++stats_.stderr_lines;
    if (child_ && child_->log.is_open()) {
      // Several sequences may share one log (--jobs): say whose line it is.
      if (!sequence_id_.empty()) child_->log << '[' << sequence_id_ << "] ";
      child_->log << line << '\n' << std::flush;
    }
    if (options_.on_stderr_line) options_.on_stderr_line(line);
    stderr_tail_.push_back(line);
    if (stderr_tail_.size() > kStderrTailLines) stderr_tail_.erase(stderr_tail_.begin());
  }
  stderr_partial_.erase(0, start);
}

void ProcessBackend::DrainStderr(bool final_flush) {
  if (!child_ || child_->err_fd < 0) return;
  char buffer[65536];
  for (;;) {
    const ssize_t n = read(child_->err_fd, buffer, sizeof(buffer));
    if (n > 0) {
      HandleStderrBytes(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) CloseFd(child_->err_fd);
    break;  // EOF, or EAGAIN: nothing more now (a grandchild may still hold the pipe)
  }
  if (final_flush && !stderr_partial_.empty()) HandleStderrBytes("\n", 1);
}

void ProcessBackend::Send(const std::string& line, Clock::time_point deadline, const std::string& what) {
  std::size_t sent = 0;
  while (sent < line.size()) {
    const ssize_t n = send(child_->in_fd, line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd fds[2] = {{child_->in_fd, POLLOUT, 0}, {child_->err_fd, POLLIN, 0}};
      const int timeout = MillisecondsUntil(deadline);
      if (timeout == 0) Fail(BackendFailure::kTimeout, "did not read its stdin while vo-bench sent " + what);
      if (poll(fds, child_->err_fd >= 0 ? 2 : 1, timeout) > 0 && (fds[1].revents & (POLLIN | POLLHUP))) {
        DrainStderr(false);
      }
      continue;
    }
    const int e = errno;
    child_->WaitExit(options_.kill_grace);
    Fail(BackendFailure::kCrashed, ExitDescription() + " before vo-bench could send " + what + " (" + ErrnoText(e) + ")");
  }
}

std::string ProcessBackend::ReadLine(Clock::time_point deadline, const std::string& what) {
  for (;;) {
    std::string& buffer = child_->out_buffer;
    const std::size_t newline = buffer.find('\n');
    if (newline != std::string::npos) {
      std::string line = buffer.substr(0, newline);
      buffer.erase(0, newline + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;  // blank lines are ignored
      return line;
    }
    if (buffer.size() > kMaxLineBytes) {
      Fail(BackendFailure::kProtocol, "wrote a stdout line longer than " + std::to_string(kMaxLineBytes) +
                                          " bytes while vo-bench waited for " + what + ": '" + Clip(buffer) + "'");
    }
    const int timeout = MillisecondsUntil(deadline);
    if (timeout == 0) {
      const bool sequence = deadline >= sequence_deadline_;
      Fail(BackendFailure::kTimeout,
           sequence ? "sequence timeout (" + std::to_string(options_.sequence_timeout.count()) + " ms) waiting for " + what
                    : "no answer to " + what + " within the timeout");
    }
    pollfd fds[2] = {{child_->out_fd, POLLIN, 0}, {child_->err_fd, POLLIN, 0}};
    const int ready = poll(fds, child_->err_fd >= 0 ? 2 : 1, timeout);
    if (ready < 0 && errno != EINTR) Fail(BackendFailure::kError, "poll failed: " + ErrnoText(errno));
    if (ready <= 0) continue;
    if (child_->err_fd >= 0 && (fds[1].revents & (POLLIN | POLLHUP | POLLERR))) DrainStderr(false);
    if (fds[0].revents & (POLLIN | POLLHUP | POLLERR)) {
      char chunk[65536];
      const ssize_t n = read(child_->out_fd, chunk, sizeof(chunk));
      if (n > 0) {
        buffer.append(chunk, static_cast<std::size_t>(n));
      } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
        child_->WaitExit(options_.kill_grace);
        DrainStderr(true);
        Fail(BackendFailure::kCrashed, ExitDescription() + " while vo-bench waited for " + what);
      }
    }
  }
}

void ProcessBackend::BeginSequence(const SequenceBegin& begin) {
  sequence_id_ = begin.sequence_id;
  if (!child_) Start();  // a fresh child after an earlier failure
  nlohmann::json camera = nullptr;
  if (begin.camera && begin.camera->has_intrinsics()) {
    camera = {{"width", begin.camera->width}, {"height", begin.camera->height}, {"fx", begin.camera->fx},
              {"fy", begin.camera->fy},       {"cx", begin.camera->cx},         {"cy", begin.camera->cy},
              {"provenance", ToString(begin.camera->provenance)}};
  }
  const nlohmann::json message = {{"type", "sequence_begin"}, {"id", begin.sequence_id}, {"width", begin.width},
                                  {"height", begin.height},     {"rate_hz", begin.rate_hz}, {"camera", camera}};
  const auto now = Clock::now();
  sequence_deadline_ =
      options_.sequence_timeout.count() > 0 ? now + options_.sequence_timeout : Clock::time_point::max();
  Send(message.dump() + "\n", std::min(sequence_deadline_, now + options_.frame_timeout), "sequence_begin");
  in_sequence_ = true;
  first_frame_ = true;
}

std::optional<Rigid3d> ProcessBackend::ProcessFrame(const FrameInput& frame) {
  if (!child_ || !in_sequence_) {
    throw BackendError(BackendFailure::kError, name_ + ": frame " + std::to_string(frame.index) +
                                                   " outside a sequence (no BeginSequence, or the child was stopped)");
  }
  const std::string what = "frame " + std::to_string(frame.index);
  const auto deadline = std::min(sequence_deadline_, Clock::now() + options_.frame_timeout);
  const nlohmann::json message = {
      {"type", "frame"}, {"index", frame.index}, {"t_ns", frame.t_ns}, {"image_path", frame.image_path}};
  Send(message.dump() + "\n", deadline, what);
  const std::string line = ReadLine(deadline, "the reply to " + what);
  nlohmann::json reply;
  try {
    reply = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception&) {
    if (line.find("NaN") != std::string::npos || line.find("Infinity") != std::string::npos) {
      Fail(BackendFailure::kInvalidPose, what + ": the reply holds a non-finite number: '" + Clip(line) + "'");
    }
    Fail(BackendFailure::kProtocol, what + ": the reply is not JSON: '" + Clip(line) + "'");
  }
  if (!reply.is_object() || !reply.contains("type") || !reply["type"].is_string()) {
    Fail(BackendFailure::kProtocol, what + ": expected a JSON object with a \"type\", got '" + Clip(line) + "'");
  }
  const std::string type = reply["type"].get<std::string>();
  if (type == "error") {
    const std::string text = reply.contains("message") && reply["message"].is_string()
                                 ? reply["message"].get<std::string>()
                                 : reply.dump();
    // The child is alive and well; the sequence is lost, the process is kept.
    in_sequence_ = false;
    throw BackendError(BackendFailure::kError, name_ + ": " + what + ": " + text);
  }
  if (type != "pose") Fail(BackendFailure::kProtocol, what + ": expected a pose or error reply, got type '" + type + "'");
  if (!reply.contains("index") || !reply["index"].is_number_integer() ||
      reply["index"].get<std::int64_t>() != frame.index) {
    Fail(BackendFailure::kProtocol,
         what + ": the reply's index is " + (reply.contains("index") ? reply["index"].dump() : std::string("missing")));
  }
  const bool first = first_frame_;
  first_frame_ = false;
  const nlohmann::json& t = reply.contains("T") ? reply["T"] : nlohmann::json();
  if (t.is_null()) {
    if (!first) Fail(BackendFailure::kProtocol, what + ": T is null, which only the first frame of a sequence may be");
    ++stats_.frames;
    return std::nullopt;
  }
  if (first) Fail(BackendFailure::kProtocol, what + ": the first frame of a sequence must answer \"T\": null");
  if (!t.is_array() || t.size() != 12) {
    Fail(BackendFailure::kProtocol, what + ": T must be an array of 12 numbers (row-major 3x4), got " + Clip(t.dump()));
  }
  Eigen::Matrix<double, 3, 4> m;
  for (int k = 0; k < 12; ++k) {
    const nlohmann::json& value = t[static_cast<std::size_t>(k)];
    if (!value.is_number() || !std::isfinite(value.get<double>())) {
      Fail(BackendFailure::kInvalidPose, what + ": T[" + std::to_string(k) + "] = " + value.dump() +
                                             " is not a finite number");
    }
    m(k / 4, k % 4) = value.get<double>();
  }
  Rigid3d pose(m.leftCols<3>(), m.col(3));
  if (!IsRotation(pose.rotation, 1e-3)) {
    Fail(BackendFailure::kInvalidPose, what + ": the 3x3 block of T is not a rotation (orthonormality error " +
                                           std::to_string(OrthonormalityError(pose.rotation)) + ")");
  }
  ++stats_.frames;
  return pose;
}

void ProcessBackend::EndSequence() {
  if (!child_) return;
  const auto deadline = Clock::now() + options_.frame_timeout;
  Send("{\"type\":\"sequence_end\"}\n", deadline, "sequence_end");
  in_sequence_ = false;
  sequence_deadline_ = Clock::time_point::max();
  DrainStderr(false);
}

std::unique_ptr<Backend> StartProcessBackend(const std::vector<std::string>& argv, const ProcessOptions& options) {
  return std::make_unique<ProcessBackend>(argv, options);
}

}  // namespace vo
