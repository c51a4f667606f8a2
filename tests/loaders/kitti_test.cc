#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "loaders/calib_parsers.h"
#include "loaders/kitti_odometry.h"
#include "loaders/loader.h"
#include "metrics/input_error.h"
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

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string TimesAt10Hz(int count) {
  std::string text;
  char line[32];
  for (int i = 0; i < count; ++i) {
    std::snprintf(line, sizeof(line), "%e\n", 0.1 * i);
    text += line;
  }
  return text;
}

fs::path Seq06Fixture() { return testing::FixturesDir() / "kitti" / "seq06_first51"; }

// Copies the first `count` real seq06 frames into <root>/sequences/<id>/<camera>.
void CopyFrames(const fs::path& root, const std::string& id, const std::string& camera, int count) {
  const fs::path dir = root / "sequences" / id / camera;
  fs::create_directories(dir);
  char name[32];
  for (int i = 0; i < count; ++i) {
    std::snprintf(name, sizeof(name), "%06d.png", i);
    fs::copy_file(Seq06Fixture() / "image_l" / name, dir / name);
  }
}

// A KITTI odometry layout for sequence 06 built from the real seq06_first51 fixture.
fs::path BuildSeq06(const std::string& name, bool with_image_1) {
  const fs::path root = testing::MakeTempDir(name);
  CopyFrames(root, "06", "image_0", 51);
  if (with_image_1) CopyFrames(root, "06", "image_1", 51);
  WriteFile(root / "sequences" / "06" / "times.txt", TimesAt10Hz(51));
  WriteFile(root / "sequences" / "06" / "calib.txt", ReadFile(Seq06Fixture() / "calib.txt"));
  WriteFile(root / "poses" / "06.txt", ReadFile(Seq06Fixture() / "poses.txt"));
  return root;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(KittiOdometry, LoadsRealSeq06Frames) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildSeq06("kitti_seq06", false);
  KittiOdometryLoader loader(root, {});
  const Sequence seq = loader.LoadSequence("06");
  EXPECT_EQ(seq.dataset, "kitti");
  EXPECT_EQ(seq.split, "train");
  ASSERT_EQ(seq.frames.size(), 51u);
  EXPECT_EQ(seq.camera.width, 1226);
  EXPECT_EQ(seq.camera.height, 370);
  EXPECT_DOUBLE_EQ(seq.camera.fx, 707.0912);
  EXPECT_DOUBLE_EQ(seq.camera.fy, 707.0912);
  EXPECT_DOUBLE_EQ(seq.camera.cx, 601.8873);
  EXPECT_DOUBLE_EQ(seq.camera.cy, 183.1104);
  EXPECT_EQ(seq.camera.provenance, CameraProvenance::kCalibrated);
  EXPECT_TRUE(seq.has_gt);
  EXPECT_EQ(seq.frames[1].t_ns, 100000000);
  EXPECT_EQ(seq.frames[50].t_ns, 5000000000);
  EXPECT_EQ(seq.frames[1].source_time, "1.000000e-01");
  EXPECT_EQ(fs::path(seq.frames[50].image_path).filename(), "000050.png");
  EXPECT_TRUE(fs::exists(seq.frames[50].image_path));
  // Line 2 of poses.txt, as written in the file.
  ASSERT_TRUE(seq.frames[1].T_world_cam.has_value());
  const Rigid3d& pose = *seq.frames[1].T_world_cam;
  EXPECT_DOUBLE_EQ(pose.translation.x(), -1.401751e-02);
  EXPECT_DOUBLE_EQ(pose.translation.y(), -2.820321e-02);
  EXPECT_DOUBLE_EQ(pose.translation.z(), 1.198998e+00);
  EXPECT_DOUBLE_EQ(pose.rotation(0, 0), 9.999995e-01);
  EXPECT_DOUBLE_EQ(pose.rotation(0, 1), 7.196824e-04);
  EXPECT_DOUBLE_EQ(pose.rotation(2, 1), 1.300585e-04);
  EXPECT_EQ(seq.Tag("time_of_day"), "day");
  EXPECT_EQ(seq.Tag("weather"), "clear");
  EXPECT_EQ(seq.Tag("location"), "karlsruhe");
  EXPECT_EQ(seq.metadata["raw_drive"], "2011_09_30_drive_0020");

  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 1u);
  EXPECT_EQ(infos[0].id, "06");
  EXPECT_EQ(infos[0].frames, 51u);
  EXPECT_TRUE(infos[0].has_gt);

  // The registry finds the layout by itself.
  EXPECT_EQ(OpenDataset(root, "auto", {})->name(), "kitti");
}

TEST(KittiOdometry, RightCameraPoseIsOffsetByTheBaseline) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = BuildSeq06("kitti_seq06_cam1", true);
  const Sequence left = KittiOdometryLoader(root, {}).LoadSequence("06");
  const Sequence right = KittiOdometryLoader(root, {{"camera", "image_1"}}).LoadSequence("06");
  ASSERT_EQ(right.frames.size(), 51u);
  // P1[0,3] = -379.8145 = -fx * b: the right camera sits b = 0.5371507 m along cam0's +x.
  const double baseline = 379.8145 / 707.0912;
  for (std::size_t i : {0u, 1u, 50u}) {
    const Rigid3d& l = *left.frames[i].T_world_cam;
    const Rigid3d& r = *right.frames[i].T_world_cam;
    EXPECT_TRUE(r.rotation.isApprox(l.rotation, 1e-15));
    const Eigen::Vector3d expected = l.translation + l.rotation.col(0) * baseline;
    EXPECT_NEAR((r.translation - expected).norm(), 0.0, 1e-12) << "frame " << i;
  }
  EXPECT_NEAR(right.frames[0].T_world_cam->translation.x(), 0.5371507, 1e-6);
  EXPECT_DOUBLE_EQ(right.camera.fx, 707.0912);
}

TEST(KittiOdometry, ColourCameraCentreFromSeq00Calib) {
  VO_SKIP_WITHOUT_FIXTURES();
  const KittiOdometryCalib calib =
      ReadKittiOdometryCalib(testing::FixturesDir() / "kitti" / "calib" / "00-02_calib.txt");
  ASSERT_TRUE(calib.P[2].has_value());
  ASSERT_TRUE(calib.Tr.has_value());
  // Centre of cam2 in cam0 coordinates: -K^-1 P2[:,3] (formats.md 1.1: ~(-0.060, +0.001, -0.004) m).
  const Eigen::Vector3d c2 = CamiFromCam0(*calib.P[2]).Inverse().translation;
  EXPECT_NEAR(c2.x(), -0.0599386, 1e-6);
  EXPECT_NEAR(c2.y(), 0.0011312, 1e-6);
  EXPECT_NEAR(c2.z(), -0.0037798, 1e-6);
  EXPECT_NEAR(CamiFromCam0(*calib.P[1]).Inverse().translation.x(), 386.1448 / 718.856, 1e-12);

  // Through the loader: identity cam0 poses put image_2 at that centre.
  const fs::path root = testing::MakeTempDir("kitti_seq00_cam2");
  CopyFrames(root, "00", "image_2", 2);
  WriteFile(root / "sequences" / "00" / "times.txt", TimesAt10Hz(2));
  WriteFile(root / "sequences" / "00" / "calib.txt",
            ReadFile(testing::FixturesDir() / "kitti" / "calib" / "00-02_calib.txt"));
  WriteFile(root / "poses" / "00.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 2\n");
  const Sequence seq = KittiOdometryLoader(root, {{"camera", "image_2"}}).LoadSequence("00");
  EXPECT_NEAR(seq.frames[0].T_world_cam->translation.x(), -0.0599386, 1e-6);
  EXPECT_NEAR(seq.frames[1].T_world_cam->translation.z(), 2.0 - 0.0037798, 1e-6);
  EXPECT_DOUBLE_EQ(seq.camera.fx, 718.856);
  EXPECT_DOUBLE_EQ(seq.camera.cy, 185.2157);
}

TEST(KittiOdometry, TestSequenceWithoutPosesHasNoGt) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = testing::MakeTempDir("kitti_seq11");
  CopyFrames(root, "11", "image_0", 3);
  WriteFile(root / "sequences" / "11" / "times.txt", TimesAt10Hz(3));
  WriteFile(root / "sequences" / "11" / "calib.txt", ReadFile(Seq06Fixture() / "calib.txt"));
  KittiOdometryLoader loader(root, {});
  const Sequence seq = loader.LoadSequence("11");
  EXPECT_FALSE(seq.has_gt);
  EXPECT_EQ(seq.split, "test");
  ASSERT_EQ(seq.frames.size(), 3u);
  EXPECT_FALSE(seq.frames[2].T_world_cam.has_value());
  EXPECT_TRUE(seq.GroundTruth().empty());
  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 1u);
  EXPECT_FALSE(infos[0].has_gt);
  EXPECT_EQ(infos[0].split, "test");
}

TEST(KittiOdometry, BadInputNamesFileLineAndExpectation) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = testing::MakeTempDir("kitti_bad");
  const fs::path seq_dir = root / "sequences" / "11";
  CopyFrames(root, "11", "image_0", 4);
  WriteFile(seq_dir / "times.txt", TimesAt10Hz(4));
  KittiOdometryLoader loader(root, {});

  // Second calib line with 11 numbers.
  WriteFile(seq_dir / "calib.txt", "P0: 700 0 600 0 0 700 180 0 0 0 1 0\nP1: 700 0 600 -380 0 700 180 0 0 0 1\n");
  EXPECT_EQ(ErrorOf([&] { loader.LoadSequence("11"); }),
            (seq_dir / "calib.txt").string() + ":2: found 11 numbers; expected 12 (3x4 row-major)");
  WriteFile(seq_dir / "calib.txt", "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n");
  EXPECT_EQ(loader.LoadSequence("11").frames.size(), 4u);

  // times.txt shorter than the image folder.
  WriteFile(seq_dir / "times.txt", TimesAt10Hz(3));
  const std::string short_times = ErrorOf([&] { loader.LoadSequence("11"); });
  EXPECT_THAT(short_times, HasSubstr("times.txt: 3 times"));
  EXPECT_THAT(short_times, HasSubstr("holds 4 images"));

  // A gap in the numbering.
  WriteFile(seq_dir / "times.txt", TimesAt10Hz(4));
  fs::rename(seq_dir / "image_0" / "000002.png", seq_dir / "image_0" / "000009.png");
  EXPECT_EQ(ErrorOf([&] { loader.LoadSequence("11"); }),
            (seq_dir / "image_0" / "000002.png").string() +
                ": missing; expected frame 2 of 4 (times.txt has 4 rows)");
  fs::remove(seq_dir / "image_0" / "000009.png");
  fs::copy_file(Seq06Fixture() / "image_l" / "000002.png", seq_dir / "image_0" / "000002.png");

  // A time that is not a number.
  WriteFile(seq_dir / "times.txt", "0\n0.1\nabc\n0.3\n");
  EXPECT_EQ(ErrorOf([&] { loader.LoadSequence("11"); }),
            (seq_dir / "times.txt").string() + ":3: 'abc' is not a time; expected seconds (e.g. 1.037359e-01)");
  WriteFile(seq_dir / "times.txt", TimesAt10Hz(4));

  // A poses file that does not match the frames (sequence 06 has GT).
  fs::rename(root / "sequences" / "11", root / "sequences" / "06");
  WriteFile(root / "poses" / "06.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_THAT(ErrorOf([&] { loader.LoadSequence("06"); }), HasSubstr("06.txt: 1 poses; expected 4"));

  EXPECT_THAT(ErrorOf([&] { loader.LoadSequence("22"); }), HasSubstr("unknown sequence '22'; expected 00..21"));
  EXPECT_THAT(ErrorOf([&] { KittiOdometryLoader(root, {{"camera", "image_4"}}); }),
              HasSubstr("camera=image_4; expected image_0"));
  EXPECT_THAT(ErrorOf([&] { KittiOdometryLoader(root, {{"cam", "image_0"}}); }), HasSubstr("unknown option 'cam'"));
  // image_2 is not there.
  EXPECT_THAT(ErrorOf([&] { KittiOdometryLoader(root, {{"camera", "image_2"}}).LoadSequence("06"); }),
              HasSubstr("no P2 line"));
}

TEST(KittiOdometry, PngSizeReader) {
  const fs::path dir = testing::MakeTempDir("kitti_png");
  // Signature + IHDR length 13 + "IHDR" + width 1241 + height 376 (+ padding).
  const unsigned char png[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                               0,    0,   4,   0xd9, 0,   0,    1,    0x78, 8, 0, 0, 0, 0};
  WriteFile(dir / "a.png", std::string(reinterpret_cast<const char*>(png), sizeof(png)));
  const ImageSize size = ReadPngSize(dir / "a.png");
  EXPECT_EQ(size.width, 1241);
  EXPECT_EQ(size.height, 376);
  WriteFile(dir / "b.png", "GIF89a not a png at all");
  EXPECT_EQ(ErrorOf([&] { ReadPngSize(dir / "b.png"); }),
            (dir / "b.png").string() + ": no PNG signature; expected a PNG image");
  WriteFile(dir / "c.png", std::string(reinterpret_cast<const char*>(png), 10));
  EXPECT_THAT(ErrorOf([&] { ReadPngSize(dir / "c.png"); }), HasSubstr("no PNG signature"));
}

TEST(KittiCalib, UnlabeledTwoLineFormAndMixedForms) {
  VO_SKIP_WITHOUT_FIXTURES();
  const KittiOdometryCalib calib = ReadKittiOdometryCalib(Seq06Fixture() / "calib.txt");
  ASSERT_TRUE(calib.P[0] && calib.P[1]);
  EXPECT_FALSE(calib.P[2].has_value());
  EXPECT_DOUBLE_EQ((*calib.P[1])(0, 3), -379.8145);
  const fs::path dir = testing::MakeTempDir("kitti_calib");
  WriteFile(dir / "mixed.txt", "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n700 0 600 0 0 700 180 0 0 0 1 0\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiOdometryCalib(dir / "mixed.txt"); }),
              HasSubstr("mixed.txt:2: labeled and unlabeled lines mixed"));
  WriteFile(dir / "badk.txt", "P0: 0 0 600 0 0 700 180 0 0 0 1 0\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiOdometryCalib(dir / "badk.txt"); }),
              HasSubstr("badk.txt:1: P0: K = P[:, 0:3] has fx 0"));
  WriteFile(dir / "nan.txt", "P0: 700 0 600 0 0 700 180 0 0 0 1 nan\n");
  EXPECT_THAT(ErrorOf([&] { ReadKittiOdometryCalib(dir / "nan.txt"); }),
              HasSubstr("nan.txt:1: 'nan' in P0 is not a finite number"));
}

}  // namespace
}  // namespace vo
