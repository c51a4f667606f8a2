#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace vo {

// Thrown by every reader and validator for input that cannot be used. The
// message is one line, "FILE:LINE: what was found; what was expected", so the
// command line can print it as is. Library code never exits the process.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  InputError(const std::string& file, std::size_t line, const std::string& message)
      : std::runtime_error(Format(file, line, message)), file_(file), line_(line) {}

  const std::string& file() const { return file_; }
  // 1-based line number, 0 when the error is not tied to one line.
  std::size_t line() const { return line_; }

 private:
  static std::string Format(const std::string& file, std::size_t line, const std::string& message) {
    if (line == 0) return file + ": " + message;
    return file + ":" + std::to_string(line) + ": " + message;
  }
  std::string file_;
  std::size_t line_ = 0;
};

// A value given for an option that cannot be used (an unknown unit, an RPE
// delta longer than the trajectory, too few poses for an alignment, a crop
// that keeps nothing). The message starts with the option and the value as
// the user typed them ("--rpe-unit km: ..."); the command line exits with the
// usage status (2) for it, not the bad-input status (1).
class OptionError : public InputError {
 public:
  OptionError(const std::string& option, const std::string& value, const std::string& message)
      : InputError(option + (value.empty() ? "" : " " + value) + ": " + message), option_(option), value_(value) {}
  const std::string& option() const { return option_; }
  const std::string& value() const { return value_; }

 private:
  std::string option_;
  std::string value_;
};

}  // namespace vo
