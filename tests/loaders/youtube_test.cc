#include "loaders/youtube.h"

#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

const char* kTwoVideoList = R"([
  {"id": 7, "videoid": "abcDEF-_123", "title": "Test drive, rain", "youtuber": "Test Channel",
   "link": "https://www.youtube.com/watch?v=abcDEF-_123", "duration": "00:03", "split": "Train",
   "subset": "Mini", "area": "Japan", "state": "Tokyo", "start_discard": 1, "end_discard": 1, "length": 3},
  {"id": 8, "videoid": "frames00001", "title": "Frames", "youtuber": "Other One", "link": "", "duration": "1:00",
   "split": "Val", "subset": "Full", "area": "Germany", "state": "N/A", "start_discard": 90, "end_discard": 60,
   "length": 60}
])";

TEST(OpenDvList, RealListHas2139VideosWithTheirFields) {
  VO_SKIP_WITHOUT_FIXTURES();
  const std::vector<OpenDvVideo> videos =
      ReadOpenDvVideoList(testing::FixturesDir() / "opendv" / "OpenDV-YouTube.json");
  ASSERT_EQ(videos.size(), 2139u);
  const OpenDvVideo& first = videos.front();
  EXPECT_EQ(first.row, 0u);
  EXPECT_EQ(first.list_id, 1);
  EXPECT_EQ(first.videoid, "--I-TdCe2_g");
  EXPECT_EQ(first.title, "Cairo 4K - Driving Downtown - Egypt");
  EXPECT_EQ(first.youtuber, "J Utah");
  EXPECT_EQ(first.link, "https://www.youtube.com/watch?v=--I-TdCe2_g");
  EXPECT_EQ(first.duration, "43:47");
  EXPECT_EQ(first.split, "train");
  EXPECT_EQ(first.subset, "Mini");
  EXPECT_EQ(first.area, "Arab Republic of Egypt");
  EXPECT_EQ(first.state, "Cairo");
  EXPECT_EQ(first.start_discard, 90);
  EXPECT_EQ(first.end_discard, 30);
  EXPECT_EQ(first.length, 2627);
  EXPECT_EQ(videos.back().list_id, 2143);
  EXPECT_EQ(videos.back().videoid, "wrcDSfbadXw");
  EXPECT_EQ(videos.back().state, "Schwyz");
  // Counted independently with Python's json module: 30 Val, 34 Mini.
  EXPECT_EQ(std::count_if(videos.begin(), videos.end(), [](const OpenDvVideo& v) { return v.split == "val"; }), 30);
  EXPECT_EQ(std::count_if(videos.begin(), videos.end(), [](const OpenDvVideo& v) { return v.subset == "Mini"; }), 34);
}

TEST(OpenDvList, CsvWithTheSameFields) {
  const fs::path dir = testing::MakeTempDir("opendv_csv");
  WriteFile(dir / "list.csv",
            "id,videoid,title,youtuber,link,duration,split,subset,area,state,start_discard,end_discard,length\r\n"
            "1,--I-TdCe2_g,\"Cairo, 4K \"\"Downtown\"\"\",J Utah,https://x,43:47,Train,Mini,Egypt,Cairo,90,30,2627\r\n"
            "2,-0qvF0wddpo,t,4K DRIVE,l,15:39,Val,Full,Argentina,\"Buenos Aires, Cordoba\",N/A,N/A,939\r\n");
  const std::vector<OpenDvVideo> videos = ReadOpenDvVideoList(dir / "list.csv");
  ASSERT_EQ(videos.size(), 2u);
  EXPECT_EQ(videos[0].title, "Cairo, 4K \"Downtown\"");
  EXPECT_EQ(videos[0].end_discard, 30);
  EXPECT_EQ(videos[0].length, 2627);
  EXPECT_EQ(videos[1].state, "Buenos Aires, Cordoba");
  EXPECT_EQ(videos[1].split, "val");
  // N/A discards take OpenDV's defaults.
  EXPECT_EQ(videos[1].start_discard, 90);
  EXPECT_EQ(videos[1].end_discard, 60);

  WriteFile(dir / "bad.csv",
            "videoid,split,start_discard\n"
            "aaaaaaaaaaa,Train,90\n"
            "bbbbbbbbbbb,Train,ninety\n");
  EXPECT_EQ(ErrorOf([&] { ReadOpenDvVideoList(dir / "bad.csv"); }),
            (dir / "bad.csv").string() +
                ":3: row 1 (videoid 'bbbbbbbbbbb'): field 'start_discard' is \"ninety\"; expected a number of "
                "seconds >= 0 (or N/A)");
  WriteFile(dir / "short.csv", "videoid,split\naaaaaaaaaaa\n");
  EXPECT_EQ(ErrorOf([&] { ReadOpenDvVideoList(dir / "short.csv"); }),
            (dir / "short.csv").string() + ":2: row 0: 1 fields; expected 2 as in the header");
}

TEST(OpenDvList, MalformedRowsNameTheRow) {
  const fs::path dir = testing::MakeTempDir("opendv_bad");
  const fs::path list = dir / "list.json";
  auto error_for = [&](const std::string& rows) {
    WriteFile(list, "[{\"videoid\": \"aaaaaaaaaaa\", \"split\": \"Train\"}, " + rows + "]");
    return ErrorOf([&] { ReadOpenDvVideoList(list); });
  };
  const std::string file = list.string();
  EXPECT_EQ(error_for("{\"split\": \"Train\"}"), file + ": row 1: no 'videoid' field; expected a string");
  EXPECT_EQ(error_for("[1, 2]"), file + ": row 1: is [1,2]; expected an object with videoid, split, ...");
  EXPECT_EQ(error_for("{\"videoid\": \"../../etc\", \"split\": \"Train\"}"),
            file + ": row 1: videoid '../../etc' is not a YouTube id; expected letters, digits, '-' and '_'");
  EXPECT_EQ(error_for("{\"videoid\": \"bbbbbbbbbbb\", \"split\": \"Test\"}"),
            file + ": row 1 (videoid 'bbbbbbbbbbb'): split 'Test'; expected Train or Val");
  EXPECT_EQ(error_for("{\"videoid\": \"bbbbbbbbbbb\", \"split\": \"Val\", \"end_discard\": -5}"),
            file + ": row 1 (videoid 'bbbbbbbbbbb'): end_discard -5.000000; expected >= 0");
  EXPECT_EQ(error_for("{\"videoid\": \"bbbbbbbbbbb\", \"split\": \"Val\", \"youtuber\": 12}"),
            file + ": row 1 (videoid 'bbbbbbbbbbb'): field 'youtuber' is 12; expected a string");
  EXPECT_EQ(error_for("{\"videoid\": \"bbbbbbbbbbb\", \"split\": \"Val\", \"length\": 1.5}"),
            file + ": row 1 (videoid 'bbbbbbbbbbb'): field 'length' is 1.500000; expected an integer");
  EXPECT_EQ(error_for("{\"videoid\": \"aaaaaaaaaaa\", \"split\": \"Val\"}"),
            file + ": row 1 (videoid 'aaaaaaaaaaa'): same videoid as row 0; expected each video once");
  WriteFile(list, "{\"videoid\": 1}");
  EXPECT_EQ(ErrorOf([&] { ReadOpenDvVideoList(list); }),
            file + ": top level is not a list; expected a list of video objects");
  WriteFile(list, "[{\"videoid\": ");
  EXPECT_THAT(ErrorOf([&] { ReadOpenDvVideoList(list); }), HasSubstr(file + ": not JSON (byte 14)"));
}

TEST(YouTube, FrameFolderLoadsItsFrames) {
  const fs::path root = testing::MakeTempDir("youtube_frames");
  WriteFile(root / "meta" / "OpenDV-YouTube.json", kTwoVideoList);
  const fs::path dir = root / "val_images" / "Other_One" / "frames00001";
  fs::create_directories(dir);
  for (int i = 0; i < 3; ++i) {
    const cv::Mat image(24, 32, CV_8UC3, cv::Scalar(40.0 * i, 10, 200));
    ASSERT_TRUE(cv::imwrite((dir / ("00000000" + std::to_string(i) + ".jpg")).string(), image));
  }
  WriteFile(dir / "notes.txt", "not a frame");

  const std::unique_ptr<DatasetLoader> loader = OpenDataset(root, "auto", {});
  EXPECT_EQ(loader->name(), "youtube");
  const std::vector<SequenceInfo> infos = loader->ListSequences();
  ASSERT_EQ(infos.size(), 1u);  // the other listed video has no data here
  EXPECT_EQ(infos[0].id, "frames00001");
  EXPECT_EQ(infos[0].split, "val");

  const Sequence seq = loader->LoadSequence("frames00001");
  EXPECT_EQ(seq.dataset, "youtube");
  EXPECT_FALSE(seq.has_gt);
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_EQ(seq.camera.width, 32);
  EXPECT_EQ(seq.camera.height, 24);
  EXPECT_EQ(seq.camera.provenance, CameraProvenance::kUnknown);
  EXPECT_FALSE(seq.camera.has_intrinsics());
  EXPECT_EQ(fs::path(seq.frames[2].image_path), fs::weakly_canonical(dir / "000000002.jpg"));
  EXPECT_EQ(seq.frames[0].t_ns, 90'000'000'000);  // start_discard 90 s
  EXPECT_EQ(seq.frames[2].t_ns, 90'200'000'000);
  EXPECT_FALSE(seq.frames[1].T_world_cam.has_value());
  EXPECT_EQ(seq.Tag("area"), "Germany");
  EXPECT_FALSE(seq.Tag("state").has_value());  // N/A
  ASSERT_EQ(seq.tags.size(), 1u);
  EXPECT_EQ(seq.tags[0].source, TagSource::kInferred);
  EXPECT_THAT(seq.tags[0].evidence, HasSubstr("inferred by GPT"));
  EXPECT_EQ(seq.metadata["timing"], "nominal");
  // Pixels through the one reader the runner uses.
  const cv::Mat pixels = ReadFrameImage(seq.frames[2]);
  ASSERT_EQ(pixels.cols, 32);
  EXPECT_NEAR(pixels.at<cv::Vec3b>(12, 16)[0], 80, 4);

  const Sequence part = loader->LoadSequence("frames00001:1-2");
  ASSERT_EQ(part.frames.size(), 2u);
  EXPECT_EQ(part.frames[0].index, 0);
  EXPECT_EQ(part.frames[0].t_ns, 90'100'000'000);

  fs::remove(dir / "000000001.jpg");
  EXPECT_EQ(ErrorOf([&] { loader->LoadSequence("frames00001"); }),
            (fs::weakly_canonical(dir) / "000000001.jpg").string() +
                ": missing; expected frames 0 to 2 without gaps");
  EXPECT_THAT(ErrorOf([&] { loader->LoadSequence("zzzzzzzzzzz"); }), HasSubstr("unknown sequence 'zzzzzzzzzzz'"));
  EXPECT_THAT(ErrorOf([&] { loader->LoadSequence("abcDEF-_123"); }), HasSubstr("no frame folder or video"));
  EXPECT_THAT(ErrorOf([&] { loader->LoadSequence("frames00001:5-2"); }), HasSubstr("expected <videoid> or"));
}

TEST(YouTube, SymlinkedClipFolderOutsideTheRootIsRefused) {
  const fs::path root = testing::MakeTempDir("youtube_hostile");
  const fs::path outside = testing::MakeTempDir("youtube_outside");
  WriteFile(root / "meta" / "OpenDV-YouTube.json", kTwoVideoList);
  const cv::Mat image(24, 32, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(cv::imwrite((outside / "000000000.jpg").string(), image));
  fs::create_directories(root / "val_images");
  fs::create_directory_symlink(outside, root / "val_images" / "frames00001");
  const std::unique_ptr<DatasetLoader> loader = OpenDataset(root, "youtube", {});
  EXPECT_THAT(ErrorOf([&] { loader->LoadSequence("frames00001"); }), HasSubstr("outside the dataset root"));
}

TEST(YouTube, VideoIsSampledAt10HzAfterTheDiscards) {
  const fs::path root = testing::MakeTempDir("youtube_video");
  const fs::path list = root / "lists" / "mine.json";
  WriteFile(list, kTwoVideoList);
  const fs::path video = root / "videos" / "Test_Channel" / "abcDEF-_123.avi";
  fs::create_directories(video.parent_path());
  {
    // 3 s at 30 fps; frame k has gray level 2k + 20 so a read frame tells its index.
    cv::VideoWriter writer(video.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30.0, cv::Size(64, 48));
    ASSERT_TRUE(writer.isOpened());
    for (int k = 0; k < 90; ++k) writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(2 * k + 20)));
  }
  YouTubeLoader loader(root, {{"list", list.string()}});
  const Sequence seq = loader.LoadSequence("abcDEF-_123");
  // int(10 * (90 // 30 - 1 - 1)) = 10 samples: video frames 30, 33, ..., 57.
  ASSERT_EQ(seq.frames.size(), 10u);
  EXPECT_EQ(seq.split, "train");
  EXPECT_EQ(seq.camera.width, 64);
  EXPECT_EQ(seq.camera.height, 48);
  EXPECT_EQ(seq.frames[0].image_path, fs::weakly_canonical(video).string() + "#frame=30");
  EXPECT_EQ(seq.frames[9].image_path, fs::weakly_canonical(video).string() + "#frame=57");
  EXPECT_EQ(seq.frames[0].t_ns, 1'000'000'000);
  EXPECT_EQ(seq.frames[9].t_ns, 1'900'000'000);
  EXPECT_EQ(seq.Tag("state"), "Tokyo");
  EXPECT_EQ(seq.metadata["video_fps"], 30.0);

  FrameImageReader reader;
  for (std::size_t i = 0; i < seq.frames.size(); ++i) {
    const cv::Mat pixels = reader.Read(seq.frames[i]);
    ASSERT_EQ(pixels.rows, 48);
    EXPECT_NEAR(pixels.at<cv::Vec3b>(24, 32)[1], 2 * (30 + 3 * static_cast<int>(i)) + 20, 3) << "sample " << i;
  }
  // Backwards: a seek.
  EXPECT_NEAR(reader.Read(seq.frames[1]).at<cv::Vec3b>(0, 0)[2], 2 * 33 + 20, 3);
  EXPECT_NEAR(ReadFrameImage(seq.frames[4]).at<cv::Vec3b>(0, 0)[0], 2 * 42 + 20, 3);

  const Sequence part = loader.LoadSequence("abcDEF-_123:8-20");
  ASSERT_EQ(part.frames.size(), 2u);
  EXPECT_EQ(part.frames[1].image_path, fs::weakly_canonical(video).string() + "#frame=57");

  Frame outside;
  outside.image_path = fs::weakly_canonical(video).string() + "#frame=500";
  EXPECT_THAT(ErrorOf([&] { reader.Read(outside); }), HasSubstr("cannot decode video frame 500"));
}

TEST(YouTube, SamplingArithmetic) {
  // 29.97 fps, 100 s video, discards 10 + 5: int(10 * (floor(2997 / 29.97) - 15)) = 850 samples.
  const std::vector<std::int64_t> frames = OpenDvSampleFrames(2997, 29.97, 10, 5, "v.mp4");
  ASSERT_EQ(frames.size(), 850u);
  EXPECT_EQ(frames[0], 299);            // int(10 * 29.97)
  EXPECT_EQ(frames[1], 299 + 3);        // round(2.997)
  EXPECT_EQ(frames[10], 299 + 30);      // round(29.97)
  EXPECT_EQ(frames[849], 299 + 2544);   // round(849 * 2.997) = round(2544.453)
  EXPECT_THAT(ErrorOf([] { OpenDvSampleFrames(90, 30, 2, 1, "v.mp4"); }),
              HasSubstr("v.mp4: 3.000000 s of video; the list's discards (2.000000 s + 1.000000 s) leave no frame"));
  EXPECT_THAT(ErrorOf([] { OpenDvSampleFrames(90, 0, 0, 0, "v.mp4"); }), HasSubstr("frame rate 0.000000"));
  EXPECT_THAT(ErrorOf([] { OpenDvSampleFrames(1'000'000'000, 1, 0, 0, "v.mp4"); }), HasSubstr("48 h"));
  EXPECT_EQ(ParseVideoFrameImagePath("/a/b#c.mp4#frame=12")->video_path, "/a/b#c.mp4");
  EXPECT_EQ(ParseVideoFrameImagePath("/a/b#c.mp4#frame=12")->frame, 12);
  EXPECT_FALSE(ParseVideoFrameImagePath("/a/b.jpg").has_value());
  EXPECT_FALSE(ParseVideoFrameImagePath("/a/b.mp4#frame=-1").has_value());
}

}  // namespace
}  // namespace vo
