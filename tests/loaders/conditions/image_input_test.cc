// Frames that cannot be measured are refused with the file and the reason:
// truncated JPEG and PNG files (which libjpeg would otherwise decode into
// grey rows), empty files, files that are not images, missing files. A
// sequence with such a frame is still tagged; the frame names its error.

#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "gta_capture_format/validator.h"
#include "loaders/conditions/image_input.h"
#include "loaders/conditions/sequence_tagger.h"
#include "tests/support/fixtures.h"
#include "util/input_error.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void Write(const fs::path& path, const std::vector<std::uint8_t>& bytes, std::size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(n));
}

cv::Mat Picture(int width, int height) {
  cv::Mat image(height, width, CV_8UC3);
  cv::randu(image, cv::Scalar(0, 0, 0), cv::Scalar(255, 255, 255));
  cv::GaussianBlur(image, image, cv::Size(0, 0), 2.0);
  return image;
}

Frame FrameAt(const fs::path& path, std::int64_t index = 0) {
  Frame f;
  f.index = index;
  f.image_path = path.string();
  return f;
}

std::string ReadError(const fs::path& path) {
  FrameDecoder decoder;
  try {
    decoder.Read(FrameAt(path));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

class ImageInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("conditions_image_input");
    ASSERT_TRUE(cv::imwrite((dir_ / "full.jpg").string(), Picture(1280, 720)));
    ASSERT_TRUE(cv::imwrite((dir_ / "full.png").string(), Picture(200, 120)));
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ImageInput, CompleteFilesPassAndJpegsDecodeReduced) {
  EXPECT_EQ(ImageCompletenessProblem(Bytes(dir_ / "full.jpg")), "");
  EXPECT_EQ(ImageCompletenessProblem(Bytes(dir_ / "full.png")), "");
  FrameDecoder decoder;
  const DecodedFrame jpeg = decoder.Read(FrameAt(dir_ / "full.jpg"));
  EXPECT_EQ(jpeg.source_width, 1280);
  EXPECT_EQ(jpeg.source_height, 720);
  EXPECT_EQ(jpeg.bgr.cols, 1280 / 4);  // DCT scaling: the largest reduction keeping 320 px
  const DecodedFrame png = decoder.Read(FrameAt(dir_ / "full.png"));
  EXPECT_EQ(png.bgr.cols, 200);
}

TEST_F(ImageInput, BytesAfterTheEndOfImageAreAllowed) {
  std::vector<std::uint8_t> bytes = Bytes(dir_ / "full.jpg");
  bytes.insert(bytes.end(), {0x00, 0x11, 0x22, 0xFF});
  EXPECT_EQ(ImageCompletenessProblem(bytes), "");
}

TEST_F(ImageInput, TruncatedJpegIsNamed) {
  const std::vector<std::uint8_t> bytes = Bytes(dir_ / "full.jpg");
  Write(dir_ / "cut.jpg", bytes, bytes.size() * 6 / 10);
  const std::string error = ReadError(dir_ / "cut.jpg");
  EXPECT_NE(error.find((dir_ / "cut.jpg").string()), std::string::npos) << error;
  EXPECT_NE(error.find("truncated JPEG"), std::string::npos) << error;
  // Cut inside the headers as well.
  Write(dir_ / "head.jpg", bytes, 100);
  EXPECT_NE(ReadError(dir_ / "head.jpg").find("truncated JPEG"), std::string::npos);
}

TEST_F(ImageInput, EveryPrefixOfAJpegOrPngIsIncomplete) {
  ASSERT_TRUE(cv::imwrite((dir_ / "small.jpg").string(), Picture(64, 48)));
  ASSERT_TRUE(cv::imwrite((dir_ / "small.png").string(), Picture(64, 48)));
  for (const char* name : {"small.jpg", "small.png"}) {
    const std::vector<std::uint8_t> bytes = Bytes(dir_ / name);
    ASSERT_EQ(ImageCompletenessProblem(bytes), "") << name;
    for (std::size_t n = 8; n < bytes.size(); ++n) {
      const std::vector<std::uint8_t> prefix(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_NE(ImageCompletenessProblem(prefix), "") << name << " cut at " << n << " of " << bytes.size();
    }
  }
}

TEST_F(ImageInput, TruncatedPngIsNamed) {
  const std::vector<std::uint8_t> bytes = Bytes(dir_ / "full.png");
  Write(dir_ / "cut.png", bytes, bytes.size() - 20);
  const std::string error = ReadError(dir_ / "cut.png");
  EXPECT_NE(error.find("truncated PNG"), std::string::npos) << error;
  EXPECT_NE(error.find((dir_ / "cut.png").string()), std::string::npos) << error;
}

TEST_F(ImageInput, EmptyMissingAndNonImageFiles) {
  Write(dir_ / "empty.jpg", {}, 0);
  EXPECT_NE(ReadError(dir_ / "empty.jpg").find("empty file"), std::string::npos);
  EXPECT_NE(ReadError(dir_ / "missing.jpg").find("cannot open"), std::string::npos);
  const std::string text = "not an image at all\n";
  Write(dir_ / "text.png", std::vector<std::uint8_t>(text.begin(), text.end()), text.size());
  EXPECT_NE(ReadError(dir_ / "text.png").find("cannot decode"), std::string::npos);
}

TEST_F(ImageInput, ASequenceWithABadFrameNamesItAndTagsTheRest) {
  const std::vector<std::uint8_t> bytes = Bytes(dir_ / "full.jpg");
  Write(dir_ / "cut.jpg", bytes, bytes.size() / 2);
  Sequence sequence;
  sequence.id = "three";
  sequence.frames = {FrameAt(dir_ / "full.jpg", 0), FrameAt(dir_ / "cut.jpg", 1), FrameAt(dir_ / "full.jpg", 2)};
  const SequenceConditions c = TagSequence(sequence);
  ASSERT_EQ(c.frames.size(), 3u);
  EXPECT_EQ(c.failed_frames(), 1u);
  EXPECT_TRUE(c.frames[0].error.empty());
  EXPECT_EQ(c.frames[1].error.rfind("frame 1: ", 0), 0u) << c.frames[1].error;
  EXPECT_NE(c.frames[1].error.find("cut.jpg"), std::string::npos);
  EXPECT_FALSE(c.frames[2].Decide().tags.empty());
  // Too short for the lens window: said once, with the frames it had.
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_NE(c.warnings[0].find("2 readable frames (between frames 0 and 2)"), std::string::npos) << c.warnings[0];
}

}  // namespace
}  // namespace vo::conditions
