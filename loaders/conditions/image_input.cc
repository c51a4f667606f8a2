#include "loaders/conditions/image_input.h"

#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gta_capture_format/validator.h"
#include "loaders/image_file.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo::conditions {
namespace {

bool IsJpeg(const std::string& b) {
  return b.size() >= 3 && static_cast<unsigned char>(b[0]) == 0xFF && static_cast<unsigned char>(b[1]) == 0xD8 &&
         static_cast<unsigned char>(b[2]) == 0xFF;
}

}  // namespace

DecodedFrame FrameDecoder::Read(const Frame& frame) {
  DecodedFrame out;
  if (ParseVideoFrameImagePath(frame.image_path)) {
    out.bgr = video_.Read(frame);
    out.source_width = out.bgr.cols;
    out.source_height = out.bgr.rows;
    return out;
  }
  const std::string& path = frame.image_path;
  // The file rule (util/input_file.h): a FIFO or a device is refused, the
  // size is bounded before anything is allocated.
  bytes_ = ReadWholeFile(path, kMaxImageFileBytes, "the frame's image file");
  if (bytes_.empty()) throw InputError(path + ": empty file; expected a JPEG or PNG image");
  if (const std::string problem = ImageCompletenessProblem(AsBytes(bytes_)); !problem.empty()) {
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
