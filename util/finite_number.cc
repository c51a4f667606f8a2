#include "util/finite_number.h"

#include <charconv>
#include <cmath>

#include "util/input_error.h"

namespace vo {

bool IsFiniteWithin(double value, double bound) { return std::isfinite(value) && std::abs(value) <= bound; }

std::string NumberText(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

std::string FiniteRuleViolation(double value, double bound, const std::string& unit_note) {
  if (IsFiniteWithin(value, bound)) return "";
  if (!std::isfinite(value)) return "found " + NumberText(value) + "; expected a finite number";
  return "found " + NumberText(value) + "; expected a finite number with |value| <= " + NumberText(bound) +
         (unit_note.empty() ? "" : " (" + unit_note + ")");
}

double CheckedSeconds(const char* option, double value, bool non_negative) {
  const bool ok = std::isfinite(value) && (non_negative ? value >= 0.0 : true) && std::fabs(value) <= kMaxAbsSeconds;
  if (!ok) {
    throw OptionError(option, NumberText(value),
                      std::string("expected a finite number of seconds") +
                          (non_negative ? ", 0 <= value <= " : ", |value| <= ") + NumberText(kMaxAbsSeconds));
  }
  return value;
}

std::int64_t SecondsToNs(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

std::string PositionViolation(double value) {
  return FiniteRuleViolation(value, kMaxAbsPositionM, "m, the physical bound on positions");
}

}  // namespace vo
