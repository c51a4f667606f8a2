#include "loaders/image_file.h"

#include <new>

#include <opencv2/imgcodecs.hpp>

#include "gta_capture_format/validator.h"
#include "util/input_error.h"
#include "util/input_file.h"

namespace vo {

cv::Mat DecodeImageFile(const std::string& path, int flags) {
  const std::string bytes = ReadWholeFile(path, kMaxImageFileBytes, "an image file");
  // A cut JPEG would decode with grey rows and only a warning.
  if (const std::string problem = ImageCompletenessProblem(AsBytes(bytes)); !problem.empty()) {
    throw InputError(path, 0, problem + "; expected a complete image");
  }
  cv::Mat image;
  try {
    const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1,
                         const_cast<char*>(bytes.data()));  // imdecode only reads it
    image = cv::imdecode(buffer, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path, 0, std::string("cannot decode (") + e.what() + "); expected an image file OpenCV reads");
  } catch (const std::bad_alloc&) {
    throw InputError(path, 0, "not enough memory to decode; expected an image of a size this machine can hold");
  }
  if (image.empty()) throw InputError(path, 0, "cannot decode; expected an image file OpenCV reads");
  return image;
}

}  // namespace vo
