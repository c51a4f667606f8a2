#include "util/number_format.h"

#include <cstdio>

namespace vo {

std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

std::string FormatShort(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

std::string FormatOptional(const std::optional<double>& value, int decimals) {
  return value ? FormatFixed(*value, decimals) : "n/a";
}

}  // namespace vo
