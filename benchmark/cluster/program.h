#pragma once

#include <string>
#include <vector>

namespace vo::cluster {

// What a scheduler command (sbatch, squeue, scancel) did.
struct ProgramResult {
  bool started = false;  // false: not found in PATH or not executable
  int exit_code = -1;    // 128 + signal when killed
  std::string out, err;
};

// Runs argv[0] (looked up in PATH) with the arguments, no shell, standard
// input from /dev/null; captures standard output and error.
ProgramResult RunProgram(const std::vector<std::string>& argv);

// The first executable `name` in PATH, or "" when there is none.
std::string FindInPath(const std::string& name);

// The first non-empty line of `text`, trimmed (for one-line messages).
std::string FirstLine(const std::string& text);

}  // namespace vo::cluster
