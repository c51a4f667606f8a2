#pragma once

#include <optional>
#include <string>

namespace vo {

// Fixed-point text of a value ("%.*f"), locale-independent.
std::string FormatFixed(double value, int decimals);

// The shortest "%g" text of a value (6 significant digits: "0.1", "1e+06"),
// as messages quote a number the user typed.
std::string FormatShort(double value);

// A metric cell: the value at `decimals`, or "n/a" when the metric is
// undefined. Terminal tables and reports print undefined values the same way
// so that "not measured" can never be read as 0.
std::string FormatOptional(const std::optional<double>& value, int decimals);

}  // namespace vo
