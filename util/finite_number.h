#pragma once

// The finite-number rule at every boundary. A number read from a file, a
// command line or a method is finite and within a documented physical bound,
// or it is an InputError naming where it came from; a computed score is
// finite or undefined with a reason. No reader lets inf or nan, or a finite
// value so large that arithmetic on it overflows (1e308, 1e200), through to
// the metrics: there they turn into inf scores, a "collinear" alignment or a
// JSON null that reads as "undefined".

#include <cstdint>
#include <string>

namespace vo {

// Positions in metres: every coordinate of a pose or position (trajectory
// files, GT poses of every dataset, GTA camera positions, calibration
// translations, a method's answers) has |x| <= 1e9 m, a million km: far beyond
// any drive or flight, and small enough that squares, sums over a million
// poses and alignment products stay finite and precise in double precision.
inline constexpr double kMaxAbsPositionM = 1e9;

// Time offsets and tolerances in seconds given on the command line: at most
// ~292 years either way, the span of int64 nanoseconds.
inline constexpr double kMaxAbsSeconds = 9.2e9;

// True when `value` is finite and |value| <= bound.
bool IsFiniteWithin(double value, double bound);

// The rule's words for a value that breaks it, "" when it keeps it:
//   "found inf; expected a finite number"
//   "found 1e+308; expected a finite number with |value| <= 1e+09 (unit)"
// `unit_note` names the unit and the bound's reason, e.g. "m, the physical
// bound on positions".
std::string FiniteRuleViolation(double value, double bound, const std::string& unit_note);

// The same for a position coordinate (kMaxAbsPositionM, metres).
std::string PositionViolation(double value);

// A seconds value from the command line (a crop, a tolerance, an offset) by
// the rule, before it becomes nanoseconds (nan would turn into INT64_MIN,
// 1e300 into an overflow): OptionError naming `option` otherwise; with
// `non_negative` it must be >= 0 as well.
double CheckedSeconds(const char* option, double value, bool non_negative);
// Seconds (checked) as integer nanoseconds, rounded.
std::int64_t SecondsToNs(double seconds);

// Shortest text that reads back as the same double ("1e+308", "0.1",
// "inf"), for messages.
std::string NumberText(double value);

}  // namespace vo
