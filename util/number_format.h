#pragma once

#include <optional>
#include <string>

namespace vo {

// Fixed-point text of a value ("%.*f"), locale-independent.
std::string FormatFixed(double value, int decimals);

// A metric cell: the value at `decimals`, or "n/a" when the metric is
// undefined. Terminal tables and reports print undefined values the same way
// so that "not measured" can never be read as 0.
std::string FormatOptional(const std::optional<double>& value, int decimals);

}  // namespace vo
