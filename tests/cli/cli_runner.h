#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>
#include <sys/wait.h>

namespace vo::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// A path in single quotes for the shell command lines the tests build (temp
// paths only: they hold no quote).
inline std::string Quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// Runs a shell command line; stdout and stderr together.
inline CommandResult RunShell(const std::string& command_line) {
  const std::string command = "{ " + command_line + " ; } 2>&1";
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// Runs the built vo-bench executable (path compiled in by CMake) with
// `arguments` appended as they are (tests pass quoted temp paths only).
inline CommandResult RunVoBench(const std::string& arguments) {
  return RunShell(std::string(VO_BENCH_EXECUTABLE) + " " + arguments);
}

}  // namespace vo::testing
