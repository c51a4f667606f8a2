#include "loaders/conditions/image_input.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gta_capture_format/validator.h"
#include "util/input_error.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

std::uint32_t BigEndian(const std::uint8_t* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

std::string JpegProblem(const std::vector<std::uint8_t>& b) {
  const std::size_t n = b.size();
  std::size_t pos = 2;
  while (pos < n) {
    if (b[pos] != 0xFF) return "no JPEG marker at byte " + std::to_string(pos) + " (corrupt segment lengths)";
    while (pos < n && b[pos] == 0xFF) ++pos;
    if (pos >= n) break;
    const std::uint8_t marker = b[pos++];
    if (marker == 0xD9) return "";
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;
    if (pos + 2 > n) break;
    const std::size_t length = BigEndian(&b[pos], 2);
    if (length < 2) return "JPEG segment at byte " + std::to_string(pos - 2) + " has length " + std::to_string(length);
    if (pos + length > n) break;
    pos += length;
    if (marker != 0xDA) continue;
    // Entropy-coded data: 0xFF is followed by 0x00 (a stuffed byte) or a
    // restart marker inside it; any other marker ends it.
    while (true) {
      const auto* found = pos < n ? static_cast<const std::uint8_t*>(std::memchr(b.data() + pos, 0xFF, n - pos))
                                  : nullptr;
      if (found == nullptr) return "truncated JPEG: the file ends inside the compressed data, before the end-of-image marker";
      const std::size_t q = static_cast<std::size_t>(found - b.data());
      if (q + 1 >= n) return "truncated JPEG: the file ends inside the compressed data, before the end-of-image marker";
      const std::uint8_t next = b[q + 1];
      if (next == 0x00 || (next >= 0xD0 && next <= 0xD7)) {
        pos = q + 2;
      } else if (next == 0xFF) {
        pos = q + 1;
      } else {
        pos = q;
        break;
      }
    }
  }
  return "truncated JPEG: the file ends before the end-of-image marker (" + std::to_string(n) + " bytes)";
}

std::string PngProblem(const std::vector<std::uint8_t>& b) {
  const std::size_t n = b.size();
  std::size_t pos = 8;
  std::string last = "the signature";
  while (pos + 8 <= n) {
    const std::size_t length = BigEndian(&b[pos], 4);
    const std::string type(reinterpret_cast<const char*>(&b[pos + 4]), 4);
    if (length > 0x7fffffffu) return "PNG chunk " + type + " at byte " + std::to_string(pos) + " has an invalid length";
    if (pos + 12 + length > n) {
      return "truncated PNG: chunk " + type + " at byte " + std::to_string(pos) + " runs past the end of the file (" +
             std::to_string(n) + " bytes)";
    }
    if (type == "IEND") return "";
    last = "chunk " + type;
    pos += 12 + length;
  }
  return "truncated PNG: no IEND chunk; the file ends after " + last + " (" + std::to_string(n) + " bytes)";
}

bool IsJpeg(const std::vector<std::uint8_t>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

bool IsPng(const std::vector<std::uint8_t>& b) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  return b.size() >= 8 && std::equal(kSignature, kSignature + 8, b.begin());
}

void ReadFile(const std::string& path, std::vector<std::uint8_t>& bytes) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) throw InputError(path + ": cannot open (" + std::strerror(errno) + "); expected the frame's image file");
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot stat (" + ec.message() + "); expected the frame's image file");
  if (size == 0) throw InputError(path + ": empty file; expected a JPEG or PNG image");
  bytes.resize(static_cast<std::size_t>(size));
  if (std::fread(bytes.data(), 1, bytes.size(), file.get()) != bytes.size()) {
    throw InputError(path + ": read error (" + std::strerror(errno) + ")");
  }
}

}  // namespace

std::string ImageCompletenessProblem(const std::vector<std::uint8_t>& bytes) {
  if (IsJpeg(bytes)) return JpegProblem(bytes);
  if (IsPng(bytes)) return PngProblem(bytes);
  return "";
}

DecodedFrame FrameDecoder::Read(const Frame& frame) {
  DecodedFrame out;
  if (ParseVideoFrameImagePath(frame.image_path)) {
    out.bgr = video_.Read(frame);
    out.source_width = out.bgr.cols;
    out.source_height = out.bgr.rows;
    return out;
  }
  const std::string& path = frame.image_path;
  ReadFile(path, bytes_);
  if (const std::string problem = ImageCompletenessProblem(bytes_); !problem.empty()) {
    throw InputError(path + ": " + problem + "; expected a complete image");
  }
  int flags = cv::IMREAD_COLOR;
  if (IsJpeg(bytes_)) {
    std::string why;
    const std::optional<ImageSize> size = ReadImageHeaderSize(path, &why);
    if (!size) throw InputError(path + ": JPEG header unreadable (" + why + ")");
    out.source_width = size->width;
    out.source_height = size->height;
    if (size->width >= 8 * kAnalysisWidth) {
      flags = cv::IMREAD_REDUCED_COLOR_8;
    } else if (size->width >= 4 * kAnalysisWidth) {
      flags = cv::IMREAD_REDUCED_COLOR_4;
    } else if (size->width >= 2 * kAnalysisWidth) {
      flags = cv::IMREAD_REDUCED_COLOR_2;
    }
  }
  try {
    out.bgr = cv::imdecode(cv::Mat(1, static_cast<int>(bytes_.size()), CV_8U, bytes_.data()), flags);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode (" + e.what() + "); expected a JPEG or PNG image");
  }
  if (out.bgr.empty()) throw InputError(path + ": cannot decode; expected an image file OpenCV reads (JPEG, PNG)");
  if (out.source_width == 0) {
    out.source_width = out.bgr.cols;
    out.source_height = out.bgr.rows;
  }
  return out;
}

}  // namespace vo::conditions
