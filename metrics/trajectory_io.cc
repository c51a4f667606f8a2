#include "metrics/trajectory_io.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <utility>

#include "util/finite_number.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/output_file.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

// Yields the lines of a file with their 1-based numbers, reading it in blocks so that a large file
// is never held in memory at once. A line stays valid until the next call; a trailing '\r' is cut.
class FileLineReader {
 public:
  static constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

  FileLineReader(const fs::path& path, const std::string& expected)
      : name_(path.string()), file_(ReadableFile::Open(path, expected)) {
    file_size_ = static_cast<std::size_t>(file_.size());
    // A small file needs no block of 1 MiB: zeroing one per file made the
    // fuzzer (17 reads of a tiny file per input) spend 90% of its time in
    // memset. The buffer still doubles when a line outgrows it.
    buffer_.resize(std::clamp<std::size_t>(file_size_ + 1, kMinBlockBytes, kBlockBytes));
  }

  bool Next(std::string_view* line) {
    while (true) {
      const char* start = buffer_.data() + begin_;
      if (const void* newline = std::memchr(start, '\n', end_ - begin_)) {
        const auto length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
        Emit(line, start, length);
        begin_ += length + 1;
        return true;
      }
      if (eof_) {
        if (begin_ == end_) return false;
        Emit(line, start, end_ - begin_);
        begin_ = end_;
        return true;
      }
      Refill();
    }
  }
  std::size_t number() const { return number_; }
  std::size_t file_size() const { return file_size_; }

 private:
  static constexpr std::size_t kBlockBytes = std::size_t{1} << 20;
  static constexpr std::size_t kMinBlockBytes = 4096;

  void Emit(std::string_view* line, const char* start, std::size_t length) {
    *line = std::string_view(start, length);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    if (number_ == 0) *line = WithoutUtf8Bom(*line);
    ++number_;
  }

  void Refill() {
    const std::size_t pending = end_ - begin_;
    if (pending > kMaxLineBytes) {
      throw InputError(name_, number_ + 1,
                       "found a line longer than " + std::to_string(kMaxLineBytes) +
                           " bytes; expected a text trajectory file");
    }
    if (begin_ > 0) std::memmove(buffer_.data(), buffer_.data() + begin_, pending);
    begin_ = 0;
    end_ = pending;
    if (end_ == buffer_.size()) buffer_.resize(buffer_.size() * 2);
    const std::size_t n = file_.ReadSomeAt(offset_, buffer_.data() + end_, buffer_.size() - end_);
    if (n == 0) eof_ = true;
    offset_ += n;
    end_ += n;
  }

  std::string name_;
  ReadableFile file_;
  std::uint64_t offset_ = 0;
  std::size_t file_size_ = 0;
  std::vector<char> buffer_;
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  std::size_t number_ = 0;
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

// Field separators (blanks and ','), as a table: splitting is the hot loop of a large file.
struct SeparatorTable {
  bool is_separator[256] = {};
  constexpr SeparatorTable() {
    for (char c : {' ', '\t', '\v', '\f', ','}) is_separator[static_cast<unsigned char>(c)] = true;
  }
};
constexpr SeparatorTable kSeparators;
bool IsSeparator(char c) { return kSeparators.is_separator[static_cast<unsigned char>(c)]; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

// A line that carries no pose: blank, or a '#' comment / header.
bool IsSkipped(std::string_view trimmed) { return trimmed.empty() || trimmed.front() == '#'; }

// Splits on runs of blanks and on single commas. An empty field between two commas is an error
// (it would shift every later column); one trailing comma is tolerated.
bool SplitFields(std::string_view line, std::vector<std::string_view>* fields, std::string* error) {
  fields->clear();
  std::size_t i = 0;
  const std::size_t n = line.size();
  auto skip_blanks = [&] {
    while (i < n && IsSpace(line[i])) ++i;
  };
  skip_blanks();
  if (i < n && line[i] == ',') {
    *error = "found an empty field before the first comma; expected a number in every field";
    return false;
  }
  while (i < n) {
    const std::size_t start = i;
    while (i < n && !IsSeparator(line[i])) ++i;
    fields->push_back(line.substr(start, i - start));
    skip_blanks();
    if (i < n && line[i] == ',') {
      ++i;
      skip_blanks();
      if (i < n && line[i] == ',') {
        *error = "found an empty field after column " + std::to_string(fields->size()) +
                 "; expected a number in every field";
        return false;
      }
    }
  }
  return true;
}

// The token for an error message: shortened, with unprintable bytes (a binary file) shown as '?'.
std::string Quote(std::string_view token) {
  constexpr std::size_t kMax = 40;
  std::string out = "\"";
  for (char c : token.substr(0, kMax)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (token.size() > kMax) out += "...";
  out += "\"";
  return out;
}

// from_chars does not take a leading '+'; other tools write one.
std::string_view WithoutPlus(std::string_view token) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
  return token;
}

std::string FormatShort(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

enum class NumberStatus { kOk, kNotNumber, kNotFinite };

NumberStatus ParseDouble(std::string_view token, double* value) {
  token = WithoutPlus(token);
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  if (ptr != end || token.empty()) return NumberStatus::kNotNumber;
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow; strtod tells them apart (1e-400 is 0, 1e400 is infinite). Rare, so slow is fine.
    *value = std::strtod(std::string(token).c_str(), nullptr);
  } else if (ec != std::errc()) {
    return NumberStatus::kNotNumber;
  }
  if (!std::isfinite(*value)) return NumberStatus::kNotFinite;
  return NumberStatus::kOk;
}

bool ParseInt64(std::string_view token, std::int64_t* value) {
  token = WithoutPlus(token);
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  return !token.empty() && ptr == end && ec == std::errc();
}

// A translation column: finite and within the physical bound on positions.
double PositionAt(const std::vector<std::string_view>& fields, std::size_t column, const std::string& file,
                  std::size_t line);

// Parses fields[column] as a finite double or throws with the column (1-based) and the token.
double NumberAt(const std::vector<std::string_view>& fields, std::size_t column, const std::string& file,
                std::size_t line) {
  double value = 0.0;
  switch (ParseDouble(fields[column], &value)) {
    case NumberStatus::kOk:
      return value;
    case NumberStatus::kNotFinite:
      throw InputError(file, line,
                       "found " + Quote(fields[column]) + " in column " + std::to_string(column + 1) +
                           "; expected a finite number");
    case NumberStatus::kNotNumber:
      break;
  }
  throw InputError(file, line,
                   "found " + Quote(fields[column]) + " in column " + std::to_string(column + 1) +
                       "; expected a number");
}

double PositionAt(const std::vector<std::string_view>& fields, std::size_t column, const std::string& file,
                  std::size_t line) {
  const double value = NumberAt(fields, column, file, line);
  const std::string why = PositionViolation(value);
  if (!why.empty()) throw InputError(file, line, "column " + std::to_string(column + 1) + " (a position): " + why);
  return value;
}

std::int64_t SecondsAt(const std::vector<std::string_view>& fields, std::size_t column, const std::string& file,
                       std::size_t line) {
  if (const auto ns = ParseSecondsToNanoseconds(fields[column])) return *ns;
  double value = 0.0;
  const NumberStatus status = ParseDouble(fields[column], &value);
  const std::string found = "found timestamp " + Quote(fields[column]) + " in column " + std::to_string(column + 1);
  if (status == NumberStatus::kNotNumber) throw InputError(file, line, found + "; expected a number of seconds");
  if (status == NumberStatus::kNotFinite) {
    throw InputError(file, line, found + "; expected a finite number of seconds");
  }
  throw InputError(file, line, found + "; expected seconds within the int64 nanosecond range (+-292 years)");
}

std::string ExpectedColumns(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kKitti:
      return "12 (KITTI: row-major 3x4 [R|t]) or 13 (KITTI: frame index + 12)";
    case TrajectoryFormat::kTum:
      return "8 (TUM: timestamp tx ty tz qx qy qz qw) or 7 (TUM without stamps: tx ty tz qx qy qz qw)";
    case TrajectoryFormat::kEuroc:
      return "at least 8 (EuRoC: timestamp_ns, px, py, pz, qw, qx, qy, qz, ...)";
    case TrajectoryFormat::kAuto:
      break;
  }
  return "12 or 13 (KITTI), 8 (TUM), 7 (TUM without stamps), or a .csv EuRoC file with at least 8";
}

std::string NumbersWord(std::size_t n) { return std::to_string(n) + (n == 1 ? " number" : " numbers"); }

bool ColumnsFit(TrajectoryFormat format, std::size_t columns) {
  switch (format) {
    case TrajectoryFormat::kKitti:
      return columns == 12 || columns == 13;
    case TrajectoryFormat::kTum:
      return columns == 8 || columns == 7;
    case TrajectoryFormat::kEuroc:
      return columns >= 8;
    case TrajectoryFormat::kAuto:
      break;
  }
  return false;
}

bool HasCsvExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".csv";
}

Rigid3d PoseFromQuaternion(double qw, double qx, double qy, double qz, const Eigen::Vector3d& t,
                           std::string_view order, const std::string& file, std::size_t line) {
  const double norm = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  if (!(std::abs(norm - 1.0) <= kQuaternionNormTolerance)) {
    const std::string values = order == "xyzw" ? FormatShort(qx) + " " + FormatShort(qy) + " " + FormatShort(qz) +
                                                     " " + FormatShort(qw)
                                               : FormatShort(qw) + " " + FormatShort(qx) + " " + FormatShort(qy) +
                                                     " " + FormatShort(qz);
    throw InputError(file, line,
                     "found quaternion (" + std::string(order) + ") = (" + values + ") with norm " + FormatShort(norm) +
                         "; expected a unit quaternion (norm within " + FormatShort(kQuaternionNormTolerance) +
                         " of 1)");
  }
  // Extended precision keeps the matrix within a few ulp of the quaternion's exact rotation, which is
  // what makes write -> read round trips hold to ~1e-15.
  using Wide = long double;
  const Wide n = std::sqrt(Wide{qw} * qw + Wide{qx} * qx + Wide{qy} * qy + Wide{qz} * qz);
  const Eigen::Quaternion<Wide> q(Wide{qw} / n, Wide{qx} / n, Wide{qy} / n, Wide{qz} / n);
  return Rigid3d(q.toRotationMatrix().cast<double>(), t);
}

Eigen::Quaterniond QuaternionOf(const Eigen::Matrix3d& rotation) {
  Eigen::Quaternion<long double> q(rotation.cast<long double>());
  q.normalize();
  return q.cast<double>();
}

void CheckRotation(const Eigen::Matrix3d& r, const std::string& file, std::size_t line) {
  if (IsRotation(r, kRotationTolerance)) return;
  const double det = r.determinant();
  const std::string expected = "; expected a rotation (max |R^T R - I| <= " + FormatShort(kRotationTolerance) +
                               ", positive determinant)";
  if (!(det > 0.0)) {
    throw InputError(file, line, "found a rotation with determinant " + FormatShort(det) + expected);
  }
  throw InputError(file, line,
                   "found a rotation that is not orthonormal: max |R^T R - I| = " +
                       FormatShort(OrthonormalityError(r)) + expected);
}

void ThrowNotIncreasingStamp(std::int64_t t_ns, std::int64_t previous, std::size_t previous_line,
                             const std::string& file, std::size_t line, bool seconds) {
  auto show = [&](std::int64_t v) {
    return seconds ? FormatNanosecondsAsSeconds(v) + " s" : std::to_string(v) + " ns";
  };
  throw InputError(file, line,
                   std::string(t_ns == previous ? "found a duplicate timestamp " : "found timestamp ") + show(t_ns) +
                       " after " + show(previous) + " on line " + std::to_string(previous_line) +
                       "; expected strictly increasing timestamps");
}

// One data line, checked on its own; ordering against earlier lines is checked by the caller.
struct ParsedLine {
  Rigid3d pose;
  bool has_stamp = false;
  std::int64_t t_ns = 0;
  bool has_frame_id = false;
  std::int64_t frame_id = 0;
};

ParsedLine ParseKittiLine(const std::vector<std::string_view>& fields, const std::string& file, std::size_t line) {
  ParsedLine parsed;
  std::size_t first = 0;
  if (fields.size() == 13) {
    std::int64_t id = 0;
    if (!ParseInt64(fields[0], &id) || id < 0) {
      throw InputError(file, line,
                       "found frame index " + Quote(fields[0]) +
                           " in column 1; expected a non-negative integer (13-column KITTI form)");
    }
    parsed.has_frame_id = true;
    parsed.frame_id = id;
    first = 1;
  }
  Eigen::Matrix<double, 3, 4> m;
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 4; ++col) {
      const std::size_t column = first + static_cast<std::size_t>(row * 4 + col);
      m(row, col) = col == 3 ? PositionAt(fields, column, file, line) : NumberAt(fields, column, file, line);
    }
  }
  const Eigen::Matrix3d r = m.leftCols<3>();
  CheckRotation(r, file, line);
  parsed.pose = Rigid3d(r, m.col(3));
  return parsed;
}

ParsedLine ParseTumLine(const std::vector<std::string_view>& fields, const std::string& file, std::size_t line) {
  ParsedLine parsed;
  std::size_t first = 0;
  if (fields.size() == 8) {
    parsed.has_stamp = true;
    parsed.t_ns = SecondsAt(fields, 0, file, line);
    first = 1;
  }
  double v[7];
  for (std::size_t i = 0; i < 7; ++i) {
    v[i] = i < 3 ? PositionAt(fields, first + i, file, line) : NumberAt(fields, first + i, file, line);
  }
  parsed.pose = PoseFromQuaternion(v[6], v[3], v[4], v[5], Eigen::Vector3d(v[0], v[1], v[2]), "xyzw", file, line);
  return parsed;
}

ParsedLine ParseEurocLine(const std::vector<std::string_view>& fields, const std::string& file, std::size_t line) {
  ParsedLine parsed;
  std::int64_t t_ns = 0;
  if (!ParseInt64(fields[0], &t_ns)) {
    throw InputError(file, line,
                     "found timestamp " + Quote(fields[0]) + " in column 1; expected integer nanoseconds (EuRoC)");
  }
  parsed.has_stamp = true;
  parsed.t_ns = t_ns;
  double v[7];
  for (std::size_t i = 0; i < 7; ++i) {
    v[i] = i < 3 ? PositionAt(fields, 1 + i, file, line) : NumberAt(fields, 1 + i, file, line);
  }
  parsed.pose = PoseFromQuaternion(v[3], v[4], v[5], v[6], Eigen::Vector3d(v[0], v[1], v[2]), "wxyz", file, line);
  return parsed;
}

// The format a file is read in, from the request, the EuRoC hints and the first data line's columns.
TrajectoryFormat ResolveFormat(TrajectoryFormat requested, bool euroc_hint, std::size_t columns,
                               const std::string& file, std::size_t line) {
  TrajectoryFormat format = requested;
  if (format == TrajectoryFormat::kAuto) {
    if (euroc_hint) {
      format = TrajectoryFormat::kEuroc;
    } else if (columns == 12 || columns == 13) {
      format = TrajectoryFormat::kKitti;
    } else if (columns == 8 || columns == 7) {
      format = TrajectoryFormat::kTum;
    } else {
      throw InputError(file, line,
                       "found " + NumbersWord(columns) + "; expected " + ExpectedColumns(format) +
                           " (cannot tell the trajectory format)");
    }
  }
  if (!ColumnsFit(format, columns)) {
    throw InputError(file, line, "found " + NumbersWord(columns) + "; expected " + ExpectedColumns(format));
  }
  return format;
}

// Room for the poses of a file whose first data line is `first_line_bytes` long; a guess from the
// file size, so never more than the file could hold.
std::size_t EstimatedPoses(std::size_t file_size, std::size_t first_line_bytes) {
  return file_size / (first_line_bytes + 1) + 16;
}

// Appends the 17-significant-digit form of `value`, which reads back to the same double.
void AppendDouble(std::string* out, double value) {
  char buffer[40];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::scientific, 16);
  out->append(buffer, result.ptr);
}

void AppendInt(std::string* out, std::int64_t value) {
  char buffer[24];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out->append(buffer, result.ptr);
}

void CheckWritable(const std::string& name, const Trajectory& trajectory, TrajectoryFormat format) {
  const std::size_t n = trajectory.size();
  if (trajectory.has_stamps() && trajectory.t_ns.size() != n) {
    throw InputError(name, 0,
                     "cannot write: " + std::to_string(trajectory.t_ns.size()) + " timestamps for " +
                         std::to_string(n) + " poses; expected one per pose");
  }
  if (trajectory.has_frame_ids() && trajectory.frame_ids.size() != n) {
    throw InputError(name, 0,
                     "cannot write: " + std::to_string(trajectory.frame_ids.size()) + " frame ids for " +
                         std::to_string(n) + " poses; expected one per pose");
  }
  if (format == TrajectoryFormat::kEuroc && !trajectory.has_stamps()) {
    throw InputError(name, 0, "cannot write EuRoC: the trajectory has no timestamps; expected one per pose");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Rigid3d& pose = trajectory.poses[i];
    if (!pose.rotation.allFinite() || !pose.translation.allFinite()) {
      throw InputError(name, 0, "cannot write: pose " + std::to_string(i) + " is not finite; expected finite poses");
    }
    const bool stamps_used = format != TrajectoryFormat::kKitti && trajectory.has_stamps();
    if (stamps_used && i > 0 && trajectory.t_ns[i] <= trajectory.t_ns[i - 1]) {
      throw InputError(name, 0,
                       "cannot write: timestamp " + std::to_string(i) + " (" + std::to_string(trajectory.t_ns[i]) +
                           " ns) does not follow " + std::to_string(trajectory.t_ns[i - 1]) +
                           " ns; expected strictly increasing timestamps");
    }
    const bool ids_used = format == TrajectoryFormat::kKitti && trajectory.has_frame_ids();
    if (ids_used && (trajectory.frame_ids[i] < 0 || (i > 0 && trajectory.frame_ids[i] <= trajectory.frame_ids[i - 1]))) {
      throw InputError(name, 0,
                       "cannot write: frame id " + std::to_string(i) + " (" + std::to_string(trajectory.frame_ids[i]) +
                           "); expected non-negative, strictly increasing frame ids");
    }
  }
}

}  // namespace

std::string ToString(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kAuto:
      return "auto";
    case TrajectoryFormat::kKitti:
      return "kitti";
    case TrajectoryFormat::kTum:
      return "tum";
    case TrajectoryFormat::kEuroc:
      return "euroc";
  }
  return "unknown";
}

std::optional<TrajectoryFormat> ParseTrajectoryFormat(std::string_view name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (TrajectoryFormat f :
       {TrajectoryFormat::kAuto, TrajectoryFormat::kKitti, TrajectoryFormat::kTum, TrajectoryFormat::kEuroc}) {
    if (lower == ToString(f)) return f;
  }
  return std::nullopt;
}

TrajectoryFormat TrajectoryFormatOption(const std::string& name, const std::string& option) {
  const std::optional<TrajectoryFormat> format = ParseTrajectoryFormat(name);
  if (!format) throw OptionError(option, name, "unknown format; " + ExpectedNames(name, {"auto", "kitti", "tum", "euroc"}));
  return *format;
}

std::optional<std::int64_t> ParseSecondsToNanoseconds(std::string_view text) {
  const std::size_t n = text.size();
  std::size_t i = 0;
  bool negative = false;
  if (i < n && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  const std::size_t int_begin = i;
  while (i < n && text[i] >= '0' && text[i] <= '9') ++i;
  const std::size_t int_end = i;
  std::size_t frac_begin = i;
  std::size_t frac_end = i;
  if (i < n && text[i] == '.') {
    frac_begin = ++i;
    while (i < n && text[i] >= '0' && text[i] <= '9') ++i;
    frac_end = i;
  }
  const std::size_t int_len = int_end - int_begin;
  const std::size_t frac_len = frac_end - frac_begin;
  if (int_len + frac_len == 0) return std::nullopt;
  std::int64_t exponent = 0;
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool exp_negative = false;
    if (i < n && (text[i] == '+' || text[i] == '-')) exp_negative = text[i++] == '-';
    const std::size_t exp_begin = i;
    while (i < n && text[i] >= '0' && text[i] <= '9') {
      // Clamped: beyond 1e6 the result is 0 or an overflow either way.
      if (exponent < 1000000) exponent = exponent * 10 + (text[i] - '0');
      ++i;
    }
    if (i == exp_begin) return std::nullopt;
    if (exp_negative) exponent = -exponent;
  }
  if (i != n) return std::nullopt;

  // The mantissa digits (integer then fraction part) as one sequence D; value = D * 10^(exponent - frac_len).
  // `keep` digits of D lie left of the nanosecond point.
  const std::int64_t length = static_cast<std::int64_t>(int_len + frac_len);
  auto digit = [&](std::int64_t j) -> int {
    if (j < 0 || j >= length) return 0;
    const std::size_t k = static_cast<std::size_t>(j);
    return k < int_len ? text[int_begin + k] - '0' : text[frac_begin + (k - int_len)] - '0';
  };
  std::int64_t first_nonzero = 0;
  while (first_nonzero < length && digit(first_nonzero) == 0) ++first_nonzero;
  if (first_nonzero == length) return 0;
  const std::int64_t keep = static_cast<std::int64_t>(int_len) + exponent + 9;
  if (keep - first_nonzero > 19) return std::nullopt;  // >= 1e19 ns
  std::uint64_t value = 0;
  for (std::int64_t j = first_nonzero; j < keep; ++j) value = value * 10 + static_cast<std::uint64_t>(digit(j));
  if (digit(keep) >= 5) ++value;  // half away from zero; the decimal is exact, so this is exact rounding
  const auto max = static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  if (value > max) return std::nullopt;
  const auto result = static_cast<std::int64_t>(value);
  return negative ? -result : result;
}

std::string FormatNanosecondsAsSeconds(std::int64_t t_ns) {
  const bool negative = t_ns < 0;
  const std::uint64_t magnitude =
      negative ? std::uint64_t{0} - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
  char buffer[40];
  std::snprintf(buffer, sizeof(buffer), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(magnitude / 1000000000ULL),
                static_cast<unsigned long long>(magnitude % 1000000000ULL));
  return buffer;
}

Trajectory ReadTrajectory(const fs::path& path, TrajectoryFormat format, TrajectoryReadInfo* info) {
  TrajectoryReadOptions options;
  options.format = format;
  return ReadTrajectory(path, options, info);
}

namespace {

Trajectory ReadTrajectoryFile(const fs::path& path, const TrajectoryReadOptions& options, TrajectoryReadInfo* info);

}  // namespace

Trajectory ReadTrajectory(const fs::path& path, const TrajectoryReadOptions& options, TrajectoryReadInfo* info) {
  return ReadWithinMemory(path.string(), [&] { return ReadTrajectoryFile(path, options, info); });
}

namespace {

Trajectory ReadTrajectoryFile(const fs::path& path, const TrajectoryReadOptions& options, TrajectoryReadInfo* info) {
  TrajectoryFormat format = options.format;
  const std::string file = path.string();
  FileLineReader reader(path, "a trajectory file");
  std::vector<std::string_view> fields;
  std::string split_error;
  Trajectory trajectory;
  std::vector<std::size_t> dropped;
  bool euroc_header = false;
  std::size_t first_line = 0;  // the first data line fixes the column count (and the format on kAuto)
  std::size_t columns = 0;
  std::size_t previous_line = 0;
  std::string_view line;
  while (reader.Next(&line)) {
    const std::size_t number = reader.number();
    const std::string_view trimmed = Trim(line);
    if (first_line == 0 && trimmed.find("p_RS_R_x") != std::string_view::npos) {
      euroc_header = true;  // an EuRoC header, with or without its '#'
      continue;
    }
    if (IsSkipped(trimmed)) continue;
    if (!SplitFields(trimmed, &fields, &split_error)) throw InputError(file, number, split_error);
    if (first_line == 0) {
      first_line = number;
      columns = fields.size();
      format = ResolveFormat(format, euroc_header || HasCsvExtension(path), columns, file, number);
      const std::size_t estimate = EstimatedPoses(reader.file_size(), line.size());
      trajectory.poses.reserve(estimate);
      if (format == TrajectoryFormat::kEuroc || (format == TrajectoryFormat::kTum && columns == 8)) {
        trajectory.t_ns.reserve(estimate);
      }
      if (format == TrajectoryFormat::kKitti && columns == 13) trajectory.frame_ids.reserve(estimate);
    } else if (fields.size() != columns) {
      throw InputError(file, number,
                       "found " + NumbersWord(fields.size()) + "; expected " + std::to_string(columns) + " (" +
                           ToString(format) + ", the column count of line " + std::to_string(first_line) + ")");
    }
    ParsedLine parsed;
    switch (format) {
      case TrajectoryFormat::kKitti:
        parsed = ParseKittiLine(fields, file, number);
        break;
      case TrajectoryFormat::kTum:
        parsed = ParseTumLine(fields, file, number);
        break;
      case TrajectoryFormat::kEuroc:
        parsed = ParseEurocLine(fields, file, number);
        break;
      case TrajectoryFormat::kAuto:
        break;
    }
    if (parsed.has_frame_id) {
      if (!trajectory.frame_ids.empty() && parsed.frame_id <= trajectory.frame_ids.back()) {
        throw InputError(file, number,
                         "found frame index " + std::to_string(parsed.frame_id) + " after " +
                             std::to_string(trajectory.frame_ids.back()) + " on line " + std::to_string(previous_line) +
                             "; expected strictly increasing frame indices");
      }
      trajectory.frame_ids.push_back(parsed.frame_id);
    }
    if (parsed.has_stamp) {
      if (!trajectory.t_ns.empty() && parsed.t_ns <= trajectory.t_ns.back()) {
        if (parsed.t_ns == trajectory.t_ns.back() && options.duplicate_stamps == DuplicateStamps::kKeepFirst) {
          dropped.push_back(number);
          continue;
        }
        ThrowNotIncreasingStamp(parsed.t_ns, trajectory.t_ns.back(), previous_line, file, number,
                                /*seconds=*/format == TrajectoryFormat::kTum);
      }
      trajectory.t_ns.push_back(parsed.t_ns);
    }
    trajectory.poses.push_back(parsed.pose);
    previous_line = number;
  }
  if (first_line == 0) {
    if (format == TrajectoryFormat::kAuto && (euroc_header || HasCsvExtension(path))) format = TrajectoryFormat::kEuroc;
    throw InputError(file, 0, "no poses; expected lines of " + ExpectedColumns(format) + " numbers");
  }
  if (info != nullptr) {
    info->format = format;
    info->columns = static_cast<int>(columns);
    info->lines = reader.number();
    info->dropped_duplicate_lines = std::move(dropped);
  }
  return trajectory;
}

std::vector<std::int64_t> ReadKittiTimesFile(const fs::path& path) {
  const std::string file = path.string();
  FileLineReader reader(path, "a times file (one seconds value per line)");
  std::vector<std::int64_t> times;
  std::vector<std::string_view> fields;
  std::string split_error;
  std::string_view line;
  std::size_t previous_line = 0;
  while (reader.Next(&line)) {
    const std::string_view trimmed = Trim(line);
    if (IsSkipped(trimmed)) continue;
    if (times.empty()) times.reserve(EstimatedPoses(reader.file_size(), line.size()));
    if (!SplitFields(trimmed, &fields, &split_error)) throw InputError(file, reader.number(), split_error);
    if (fields.size() != 1) {
      throw InputError(file, reader.number(),
                       "found " + NumbersWord(fields.size()) + "; expected 1 (KITTI times.txt: seconds per frame)");
    }
    const std::int64_t t_ns = SecondsAt(fields, 0, file, reader.number());
    if (!times.empty() && t_ns <= times.back()) {
      ThrowNotIncreasingStamp(t_ns, times.back(), previous_line, file, reader.number(), /*seconds=*/true);
    }
    times.push_back(t_ns);
    previous_line = reader.number();
  }
  if (times.empty()) throw InputError(file, 0, "no times; expected one seconds value per line (KITTI times.txt)");
  return times;
}

}  // namespace

std::vector<std::int64_t> ReadKittiTimes(const fs::path& path) {
  return ReadWithinMemory(path.string(), [&] { return ReadKittiTimesFile(path); });
}

void ValidatePose(const Rigid3d& pose, const std::string& name, std::size_t index) {
  // The name of a pose is only built for the message (a million poses).
  if (!pose.rotation.allFinite() || !pose.translation.allFinite()) {
    throw InputError(name + " pose " + std::to_string(index), 0,
                     "found a value that is not finite (nan or inf); expected finite numbers");
  }
  // The finite-number rule, as in every reader: a position beyond the
  // physical bound would overflow the squares of the scores.
  // The words only for a pose that breaks it (a million poses pass here).
  for (int k = 0; k < 3; ++k) {
    if (IsFiniteWithin(pose.translation[k], kMaxAbsPositionM)) continue;
    throw InputError(name + " pose " + std::to_string(index) + ", position " + "xyz"[k], 0,
                     PositionViolation(pose.translation[k]));
  }
  if (!IsRotation(pose.rotation, kRotationTolerance)) {
    CheckRotation(pose.rotation, name + " pose " + std::to_string(index), 0);
  }
}

void ValidateTrajectory(const Trajectory& trajectory, const std::string& name, bool check_poses) {
  const std::size_t n = trajectory.size();
  auto count_error = [&](std::size_t count, const char* what) {
    throw InputError(name, 0,
                     "found " + std::to_string(count) + " " + what + " for " + std::to_string(n) +
                         " poses; expected one per pose");
  };
  if (trajectory.has_stamps() && trajectory.t_ns.size() != n) count_error(trajectory.t_ns.size(), "timestamps");
  if (trajectory.has_frame_ids() && trajectory.frame_ids.size() != n) count_error(trajectory.frame_ids.size(), "frame ids");
  auto where = [&](std::size_t i) { return name + " pose " + std::to_string(i); };
  for (std::size_t i = 0; i < n; ++i) {
    if (check_poses) ValidatePose(trajectory.poses[i], name, i);
    if (trajectory.has_stamps() && i > 0 && trajectory.t_ns[i] <= trajectory.t_ns[i - 1]) {
      throw InputError(where(i), 0,
                       std::string(trajectory.t_ns[i] == trajectory.t_ns[i - 1] ? "found a duplicate timestamp "
                                                                                : "found timestamp ") +
                           std::to_string(trajectory.t_ns[i]) + " ns after " + std::to_string(trajectory.t_ns[i - 1]) +
                           " ns; expected strictly increasing timestamps");
    }
    if (trajectory.has_frame_ids() &&
        (trajectory.frame_ids[i] < 0 || (i > 0 && trajectory.frame_ids[i] <= trajectory.frame_ids[i - 1]))) {
      throw InputError(where(i), 0,
                       "found frame id " + std::to_string(trajectory.frame_ids[i]) +
                           "; expected non-negative, strictly increasing frame ids");
    }
  }
}

void WriteKittiTimes(const fs::path& path, const std::vector<std::int64_t>& t_ns) {
  std::string text;
  text.reserve(t_ns.size() * 22);
  for (std::size_t i = 0; i < t_ns.size(); ++i) {
    if (i > 0 && t_ns[i] <= t_ns[i - 1]) {
      throw InputError(path.string(), 0,
                       "cannot write: timestamp " + std::to_string(i) + " (" + std::to_string(t_ns[i]) +
                           " ns) does not follow " + std::to_string(t_ns[i - 1]) +
                           " ns; expected strictly increasing timestamps");
    }
    text += FormatNanosecondsAsSeconds(t_ns[i]);
    text += '\n';
  }
  WriteFileAtomically(path, text);
}

void WriteTrajectory(const fs::path& path, const Trajectory& trajectory, TrajectoryFormat format) {
  const std::string name = path.string();
  if (format == TrajectoryFormat::kAuto) {
    if (HasCsvExtension(path)) {
      format = TrajectoryFormat::kEuroc;
    } else {
      format = trajectory.has_stamps() ? TrajectoryFormat::kTum : TrajectoryFormat::kKitti;
    }
  }
  CheckWritable(name, trajectory, format);

  std::string text;
  text.reserve(trajectory.size() * 300 + 128);
  if (format == TrajectoryFormat::kEuroc) {
    text += "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n";
  }
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    const Rigid3d& pose = trajectory.poses[i];
    switch (format) {
      case TrajectoryFormat::kKitti: {
        if (trajectory.has_frame_ids()) {
          AppendInt(&text, trajectory.frame_ids[i]);
          text += ' ';
        }
        const Eigen::Matrix<double, 3, 4> m = pose.ToMatrix3x4();
        for (int row = 0; row < 3; ++row) {
          for (int col = 0; col < 4; ++col) {
            if (row + col > 0) text += ' ';
            AppendDouble(&text, m(row, col));
          }
        }
        break;
      }
      case TrajectoryFormat::kTum: {
        if (trajectory.has_stamps()) {
          text += FormatNanosecondsAsSeconds(trajectory.t_ns[i]);
          text += ' ';
        }
        const Eigen::Quaterniond q = QuaternionOf(pose.rotation);
        const double values[7] = {pose.translation.x(), pose.translation.y(), pose.translation.z(), q.x(), q.y(),
                                  q.z(), q.w()};
        for (int k = 0; k < 7; ++k) {
          if (k > 0) text += ' ';
          AppendDouble(&text, values[k]);
        }
        break;
      }
      case TrajectoryFormat::kEuroc: {
        AppendInt(&text, trajectory.t_ns[i]);
        const Eigen::Quaterniond q = QuaternionOf(pose.rotation);
        const double values[7] = {pose.translation.x(), pose.translation.y(), pose.translation.z(), q.w(), q.x(),
                                  q.y(), q.z()};
        for (double v : values) {
          text += ',';
          AppendDouble(&text, v);
        }
        break;
      }
      case TrajectoryFormat::kAuto:
        break;
    }
    text += '\n';
  }
  WriteFileAtomically(path, text);
}

}  // namespace vo
