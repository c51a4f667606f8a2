#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace vo {

// What a user typed against the names that exist: one rule for commands,
// options, sequence ids, tag values, method, alignment and metric names, so
// every "unknown X" message suggests the same way.

// The form names compare in: lower case, '_' read as '-' ("Sim3" = "sim3",
// "per_frame_scale" = "per-frame-scale"). Enum values are matched in this
// form, so they are case-insensitive everywhere.
std::string CanonicalName(std::string_view name);

// Optimal string alignment distance (Levenshtein plus adjacent
// transpositions, each edit costs 1) between the canonical forms.
std::size_t EditDistance(std::string_view a, std::string_view b);

// The candidates that are plausibly what `typed` meant, closest first (at
// most `max`): within max(1, length / 3) edits of it, or, for names of 3
// characters or more, one a prefix of the other (--alignment for --align).
// Leading dashes are ignored when comparing.
std::vector<std::string> ClosestNames(std::string_view typed, const std::vector<std::string>& candidates,
                                      std::size_t max = 3);

// "did you mean 'align'?" / "did you mean 'a' or 'b'?", or "" when nothing is
// close. `quote` false leaves the names bare (options: "did you mean --align?").
std::string DidYouMean(std::string_view typed, const std::vector<std::string>& candidates, bool quote = true);

// "a", "a or b", "a, b or c" (`last` is the final joining word).
std::string JoinAlternatives(const std::vector<std::string>& names, std::string_view last = "or");

// "expected none, scale or sim3; did you mean 'sim3'?": the tail of every
// message about a name that is not one of `known`.
std::string ExpectedNames(std::string_view typed, const std::vector<std::string>& known);

// "unknown alignment 'sim4'; expected none, scale or sim3; did you mean
// 'sim3'?": the one message shape of an unknown name.
std::string UnknownNameMessage(std::string_view what, std::string_view typed, const std::vector<std::string>& known);

}  // namespace vo
