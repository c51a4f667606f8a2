#include "loaders/json_rows.h"

#include <fcntl.h>
#include <unistd.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <optional>
#include <vector>

#include "util/input_error.h"
#include "util/input_file.h"

namespace vo::json_rows {
namespace {

namespace od = simdjson::ondemand;

bool IsSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

// A table opened by the file rule (regular files only: a FIFO is refused,
// never read from), read sequentially.
class File {
 public:
  explicit File(const std::filesystem::path& path) : file_(ReadableFile::Open(path, "a JSON table")) {}
  int fd() const { return file_.fd(); }

 private:
  ReadableFile file_;
};

// Reads up to `size` bytes; returns the count (0 at end of file), -1 on error.
long ReadSome(int fd, char* out, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::read(fd, out + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return -1;
    }
    if (n == 0) break;
    done += static_cast<std::size_t>(n);
  }
  return static_cast<long>(done);
}

// End (one past '}') of the object starting at buf[start] == '{', or npos when
// the object does not end inside [start, size). Only tracks nesting and
// strings: simdjson validates the object afterwards. With SSE2, 16 bytes at a
// time: quotes give the in-string mask by a prefix XOR, and only the braces
// and brackets outside strings are visited (a block with a backslash goes
// byte by byte).
std::size_t ScanObject(const char* buf, std::size_t start, std::size_t size) {
  std::size_t depth = 0;
  bool in_string = false;
  std::size_t p = start;
  // Byte-wise up to `limit`; returns the object's end, npos to go on.
  const auto bytewise = [&](std::size_t limit) -> std::size_t {
    while (p < limit) {
      const char c = buf[p];
      if (in_string) {
        if (c == '\\') {
          p += 2;
          continue;
        }
        if (c == '"') in_string = false;
      } else if (c == '"') {
        in_string = true;
      } else if (c == '{' || c == '[') {
        ++depth;
      } else if (c == '}' || c == ']') {
        if (depth == 0) return p;  // unbalanced: let simdjson report it
        if (--depth == 0) return p + 1;
      }
      ++p;
    }
    return std::string::npos;
  };
#if defined(__SSE2__)
  const __m128i quote = _mm_set1_epi8('"'), backslash = _mm_set1_epi8('\\');
  const __m128i open_brace = _mm_set1_epi8('{'), close_brace = _mm_set1_epi8('}');
  const __m128i open_bracket = _mm_set1_epi8('['), close_bracket = _mm_set1_epi8(']');
  const auto mask = [](__m128i a, __m128i b) { return static_cast<unsigned>(_mm_movemask_epi8(_mm_cmpeq_epi8(a, b))); };
  while (p + 16 <= size) {
    __m128i v;
    std::memcpy(&v, buf + p, 16);
    if (mask(v, backslash) != 0) {
      const std::size_t end = bytewise(p + 16);
      if (end != std::string::npos) return end;
      continue;
    }
    unsigned inside = mask(v, quote);
    inside ^= inside << 1;
    inside ^= inside << 2;
    inside ^= inside << 4;
    inside ^= inside << 8;
    inside &= 0xFFFFu;
    if (in_string) inside ^= 0xFFFFu;
    const unsigned outside = ~inside & 0xFFFFu;
    const unsigned opens = (mask(v, open_brace) | mask(v, open_bracket)) & outside;
    unsigned events = ((mask(v, close_brace) | mask(v, close_bracket)) & outside) | opens;
    while (events != 0) {
      const unsigned i = static_cast<unsigned>(__builtin_ctz(events));
      if ((opens >> i) & 1u) {
        ++depth;
      } else {
        if (depth == 0) return p + i;
        if (--depth == 0) return p + i + 1;
      }
      events &= events - 1;
    }
    in_string = ((inside >> 15) & 1u) != 0;
    p += 16;
  }
#endif
  return bytewise(size);
}

std::string ErrorText(simdjson::error_code error) { return simdjson::error_message(error); }

}  // namespace

void RowContext::Fail(const std::string& what) const {
  const std::size_t line = file != nullptr ? LineOfOffset(*file, byte_offset) : 0;
  throw InputError(file != nullptr ? file->string() : std::string("<json>"), line,
                   "row " + std::to_string(row) + ": " + what);
}

std::size_t LineOfOffset(const std::filesystem::path& file, std::uint64_t byte_offset) {
  std::optional<File> opened;
  try {
    opened.emplace(file);
  } catch (const InputError&) {
    return 0;  // the error being reported names the file; no line then
  }
  const File& f = *opened;
  std::vector<char> block(std::size_t{1} << 20);
  std::uint64_t done = 0;
  std::size_t line = 1;
  while (done < byte_offset) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(block.size(), byte_offset - done));
    const long n = ReadSome(f.fd(), block.data(), want);
    if (n <= 0) break;
    line += static_cast<std::size_t>(std::count(block.data(), block.data() + n, '\n'));
    done += static_cast<std::uint64_t>(n);
  }
  return line;
}

void ForEachRow(const std::filesystem::path& file, const RowCallback& callback, std::size_t block_bytes) {
  const File f(file);
  ::posix_fadvise(f.fd(), 0, 0, POSIX_FADV_SEQUENTIAL);
  const auto fail_at = [&](std::uint64_t offset, const std::string& what) {
    throw InputError(file.string(), LineOfOffset(file, offset), what);
  };

  enum class Phase { kStart, kValueOrEnd, kValue, kAfterRow, kDone };
  Phase phase = Phase::kStart;
  // buffer[0] is spare (it becomes the '[' of a batch), data is in [1, 1 + size).
  std::size_t capacity = std::max<std::size_t>(block_bytes, 4096);
  std::unique_ptr<char[]> buffer(new char[capacity + 2 + simdjson::SIMDJSON_PADDING]);
  std::size_t size = 0;          // bytes of data in the buffer
  std::uint64_t base = 0;        // file offset of buffer[1]
  std::size_t row_index = 0;
  bool eof = false;
  od::parser parser;
  std::vector<std::size_t> starts;  // buffer positions of the rows of a batch
  std::vector<std::uint64_t> offsets;

  while (true) {
    // Fill the buffer.
    if (!eof && size < capacity) {
      const long n = ReadSome(f.fd(), buffer.get() + 1 + size, capacity - size);
      if (n < 0) throw InputError(file.string() + ": read error (" + std::strerror(errno) + ")");
      if (n == 0) eof = true;
      size += static_cast<std::size_t>(n);
    }
    char* data = buffer.get();
    const std::size_t end = 1 + size;
    std::size_t p = 1;
    // A UTF-8 byte order mark before the '[' is skipped, as every text reader does.
    if (phase == Phase::kStart && base == 0 && size >= 3 && std::memcmp(data + 1, "\xEF\xBB\xBF", 3) == 0) p += 3;
    std::size_t carry_from = end;  // first byte to keep for the next round
    starts.clear();
    offsets.clear();
    std::size_t last_end = 0;
    while (p < end) {
      if (IsSpace(data[p])) {
        ++p;
        continue;
      }
      const char c = data[p];
      const std::uint64_t offset = base + (p - 1);
      switch (phase) {
        case Phase::kStart:
          if (c != '[') fail_at(offset, std::string("found '") + c + "'; expected a JSON array of table rows '['");
          phase = Phase::kValueOrEnd;
          ++p;
          break;
        case Phase::kValueOrEnd:
        case Phase::kValue: {
          if (c == ']' && phase == Phase::kValueOrEnd) {
            phase = Phase::kDone;
            ++p;
            break;
          }
          if (c != '{') {
            fail_at(offset, "row " + std::to_string(row_index + starts.size()) + ": found '" + std::string(1, c) +
                                "'; expected a JSON object '{'");
          }
          const std::size_t object_end = ScanObject(data, p, end);
          if (object_end == std::string::npos) {
            carry_from = p;
            p = end;
            break;
          }
          starts.push_back(p);
          offsets.push_back(offset);
          last_end = object_end;
          p = object_end;
          phase = Phase::kAfterRow;
          break;
        }
        case Phase::kAfterRow:
          if (c == ',') {
            phase = Phase::kValue;
          } else if (c == ']') {
            phase = Phase::kDone;
          } else {
            fail_at(offset, "after row " + std::to_string(row_index + starts.size() - 1) + ": found '" +
                                std::string(1, c) + "'; expected ',' or ']'");
          }
          ++p;
          break;
        case Phase::kDone:
          fail_at(offset, std::string("found '") + c + "' after the closing ']'; expected the end of the file");
      }
    }

    if (!starts.empty()) {
      // The byte before the first row and the byte after the last one are
      // separators (or spare/padding bytes): turn them into a JSON array.
      const std::size_t first = starts.front() - 1;
      data[first] = '[';
      data[last_end] = ']';
      const std::size_t length = last_end + 1 - first;
      od::document document;
      const auto batch_error = [&](std::size_t i, simdjson::error_code error) {
        RowContext context{&file, row_index + i, offsets[std::min(i, offsets.size() - 1)]};
        context.Fail("invalid JSON (" + ErrorText(error) + "); expected a JSON object");
      };
      if (auto error = parser.iterate(data + first, length, length + simdjson::SIMDJSON_PADDING).get(document)) {
        batch_error(0, error);
      }
      od::array array;
      if (auto error = document.get_array().get(array)) batch_error(0, error);
      std::size_t i = 0;
      for (auto element : array) {
        od::object object;
        if (auto error = element.get_object().get(object)) batch_error(i, error);
        RowContext context{&file, row_index + i, offsets[std::min(i, offsets.size() - 1)]};
        callback(object, context);
        ++i;
      }
      if (i != starts.size()) batch_error(i, simdjson::TAPE_ERROR);
      row_index += starts.size();
    }

    // Keep the unfinished row for the next round.
    const std::size_t keep = end - carry_from;
    if (eof) {
      if (keep > 0) {
        fail_at(base + (carry_from - 1), "truncated: the file ends inside row " + std::to_string(row_index) +
                                             "; expected the row's closing '}' and the array's ']'");
      }
      break;
    }
    if (keep == capacity) {
      // One row larger than the buffer: grow (bounded by the file's size).
      std::unique_ptr<char[]> bigger(new char[2 * capacity + 2 + simdjson::SIMDJSON_PADDING]);
      std::memcpy(bigger.get() + 1, data + carry_from, keep);
      buffer = std::move(bigger);
      capacity *= 2;
    } else if (keep > 0) {
      std::memmove(data + 1, data + carry_from, keep);
    }
    base += (carry_from - 1);
    size = keep;
  }
  if (phase != Phase::kDone) {
    throw InputError(file.string(), LineOfOffset(file, base + size),
                     "truncated: the file ends before the array's closing ']' (after row " +
                         std::to_string(row_index == 0 ? 0 : row_index - 1) + ")");
  }
}

std::string_view GetString(od::value& value, const RowContext& context, std::string_view field) {
  std::string_view out;
  if (auto error = value.get_string().get(out)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected a string");
  }
  return out;
}

double GetDouble(od::value& value, const RowContext& context, std::string_view field) {
  double out = 0;
  if (auto error = value.get_double().get(out)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected a number");
  }
  return out;
}

std::uint64_t GetUint(od::value& value, const RowContext& context, std::string_view field) {
  std::uint64_t out = 0;
  if (auto error = value.get_uint64().get(out)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected a non-negative integer");
  }
  return out;
}

bool GetBool(od::value& value, const RowContext& context, std::string_view field) {
  bool out = false;
  if (auto error = value.get_bool().get(out)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected true or false");
  }
  return out;
}

std::string_view RawKey(od::field& field, const RowContext& context) {
  const char* begin = field.key().raw();
  const char* end = static_cast<const char*>(std::memchr(begin, '"', 4096));
  if (end == nullptr) context.Fail("unreadable field name");
  return std::string_view(begin, static_cast<std::size_t>(end - begin));
}

std::string_view GetRawString(od::value& value, const RowContext& context, std::string_view field) {
  simdjson::ondemand::raw_json_string raw;
  if (auto error = value.get_raw_json_string().get(raw)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected a string");
  }
  const char* begin = raw.raw();
  const char* p = begin;
  while (*p != '"') {
    if (*p == '\\') context.Fail("field '" + std::string(field) + "' has a backslash escape; expected a token");
    ++p;
  }
  return std::string_view(begin, static_cast<std::size_t>(p - begin));
}

std::string_view GetNumberText(od::value& value, const RowContext& context, std::string_view field) {
  od::json_type type;
  if (auto error = value.type().get(type); error || type != od::json_type::number) {
    context.Fail("field '" + std::string(field) + "': not a number; expected a number");
  }
  std::string_view text = value.raw_json_token();
  while (!text.empty() && IsSpace(text.back())) text.remove_suffix(1);
  // Consume the value so that the object iteration goes on past it.
  double ignored = 0;
  if (auto error = value.get_double().get(ignored)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected a number");
  }
  return text;
}

void GetDoubles(od::value& value, const RowContext& context, std::string_view field, double* out,
                std::size_t count) {
  od::array array;
  if (auto error = value.get_array().get(array)) {
    context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected an array of " +
                 std::to_string(count) + " numbers");
  }
  std::size_t n = 0;
  for (auto element : array) {
    double x = 0;
    if (auto error = element.get_double().get(x)) {
      context.Fail("field '" + std::string(field) + "': " + ErrorText(error) + "; expected an array of " +
                   std::to_string(count) + " numbers");
    }
    if (n < count) out[n] = x;
    ++n;
  }
  if (n != count) {
    context.Fail("field '" + std::string(field) + "': " + std::to_string(n) + " values; expected " +
                 std::to_string(count));
  }
}

}  // namespace vo::json_rows
