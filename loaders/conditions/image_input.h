#pragma once

// Frames as the condition measures read them: checked for completeness before
// decoding (libjpeg decodes a truncated JPEG into an image whose missing rows
// are grey, with only a warning on stderr; a measure would then describe the
// grey), and decoded at a reduced size when the format allows it, since no
// measure needs more than kAnalysisWidth pixels across.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "loaders/conditions/frame_measures.h"
#include "loaders/sequence.h"
#include "loaders/youtube.h"

namespace vo::conditions {

struct DecodedFrame {
  cv::Mat bgr;  // CV_8UC3
  int source_width = 0;
  int source_height = 0;
};

// Reads frames of one sequence in order (a video's samples are read forward,
// FrameImageReader). JPEGs are decoded by libjpeg's DCT scaling at 1/2, 1/4
// or 1/8 of their size, the largest reduction that keeps at least
// kAnalysisWidth pixels across. Throws InputError naming the image and what
// is wrong with it (missing, empty, truncated, not decodable).
class FrameDecoder {
 public:
  DecodedFrame Read(const Frame& frame);

 private:
  FrameImageReader video_;
  std::string bytes_;
};

}  // namespace vo::conditions
