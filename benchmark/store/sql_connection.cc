#include "benchmark/store/sql_connection.h"

namespace vo::store {

std::int64_t Row::Int(std::size_t c) const {
  const Value& v = cells_.at(c);
  if (const auto* n = std::get_if<std::int64_t>(&v)) return *n;
  if (const auto* d = std::get_if<double>(&v)) return static_cast<std::int64_t>(*d);
  return 0;
}

double Row::Double(std::size_t c) const { return OptionalDouble(c).value_or(0.0); }

std::optional<double> Row::OptionalDouble(std::size_t c) const {
  const Value& v = cells_.at(c);
  if (const auto* d = std::get_if<double>(&v)) return *d;
  // An integer cell in a REAL column reads as its value.
  if (const auto* n = std::get_if<std::int64_t>(&v)) return static_cast<double>(*n);
  return std::nullopt;
}

std::string Row::Text(std::size_t c) const {
  const Value& v = cells_.at(c);
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  if (const auto* b = std::get_if<Blob>(&v)) return b->bytes;
  return {};
}

}  // namespace vo::store
