#include <cmath>
#include <cstdlib>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/conventions.h"
#include "loaders/gta.h"
#include "loaders/loader.h"
#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

GtaClip MakeClip(const std::string& id, int frames, double yaw_deg, const std::string& game_weather,
                 const std::string& clock) {
  GtaClip clip;
  clip.clip_id = id;
  clip.width = 1920;
  clip.height = 1080;
  clip.game_weather = game_weather;
  clip.game_clock_start = clock;
  for (int i = 0; i < frames; ++i) {
    GtaFrame f;
    f.index = i;
    f.t_ns = 1'000'000'000LL + i * 100'000'000LL;
    f.image = GtaDefaultImagePath(i);
    f.position_m = {-1.0 * i, 5.0, 10.0};  // heading west at 10 m/s
    f.rotation_deg = {0, 0, yaw_deg};
    f.fov_v_deg = i == 2 ? 60.0 : 50.0;
    clip.frames.push_back(f);
  }
  return clip;
}

// Two clips: a rainy night on road, a clear day off road. Images are not needed by the loader.
fs::path MakeDataset() {
  const fs::path root = testing::MakeTempDir("gta_loader");
  GtaDataset dataset;
  dataset.manifest.name = "test";
  dataset.clips.push_back(MakeClip("night_rain", 4, 90, "THUNDER", "23:10:00"));
  dataset.clips.back().capture_tool = "DeepGTAV";
  dataset.clips.back().camera_height_m = 1.8;
  dataset.clips.back().tags.road = "on_road";
  dataset.clips.back().tags.lens = "raindrops";
  dataset.clips.push_back(MakeClip("day_clear", 3, 90, "EXTRASUNNY", "12:00:00"));
  dataset.clips.back().tags.road = "off_road";
  dataset.clips.back().tags.terrain = "desert";
  WriteGtaDataset(root, dataset);
  return root;
}

TEST(GtaLoader, DetectsAndListsClipsWithTags) {
  const fs::path root = MakeDataset();
  EXPECT_TRUE(DetectGta(root));
  EXPECT_FALSE(DetectGta(root / "clips"));
  const auto loader = OpenDataset(root, "auto", {});
  EXPECT_EQ(loader->name(), "gta");
  const std::vector<SequenceInfo> infos = loader->ListSequences();
  ASSERT_EQ(infos.size(), 2u);
  EXPECT_EQ(infos[0].id, "night_rain");
  EXPECT_EQ(infos[0].frames, 4u);
  EXPECT_EQ(infos[0].split, "test");
  EXPECT_TRUE(infos[0].has_gt);

  SequenceSelection rain;
  rain.tags = {{"weather", "rain"}, {"time_of_day", "night"}};
  const auto selected = SelectSequences(infos, rain);
  ASSERT_EQ(selected.size(), 1u);
  EXPECT_EQ(selected[0].id, "night_rain");
  SequenceSelection off_road;
  off_road.tags = {{"road", "off_road"}, {"weather", "clear"}, {"time_of_day", "day"}};
  ASSERT_EQ(SelectSequences(infos, off_road).size(), 1u);
  EXPECT_EQ(SelectSequences(infos, off_road)[0].id, "day_clear");
}

TEST(GtaLoader, SequenceFramesPosesCameraAndTags) {
  const fs::path root = MakeDataset();
  const auto loader = OpenDataset(root, "gta", {});
  const Sequence seq = loader->LoadSequence("night_rain");
  EXPECT_EQ(seq.dataset, "gta");
  EXPECT_EQ(seq.id, "night_rain");
  EXPECT_TRUE(seq.has_gt);
  ASSERT_EQ(seq.frames.size(), 4u);
  EXPECT_EQ(seq.frames[1].t_ns, 1'100'000'000LL);
  EXPECT_EQ(seq.frames[1].source_time, "1100000000");
  EXPECT_EQ(seq.frames[3].image_path, fs::weakly_canonical(root / "clips/night_rain/images/000003.jpg").string());

  // yaw 90, zero pitch/roll: OpenCV forward = west, right = north, down = -up; not re-based.
  const Rigid3d& pose = *seq.frames[3].T_world_cam;
  EXPECT_LT((pose.rotation.col(2) - Eigen::Vector3d(-1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((pose.rotation.col(0) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-15);
  EXPECT_LT((pose.rotation.col(1) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-15);
  EXPECT_EQ(pose.translation, Eigen::Vector3d(-3, 5, 10));
  // GT trajectory: 1 m per frame along the camera's +z.
  const Rigid3d step = RelativePose(*seq.frames[0].T_world_cam, *seq.frames[1].T_world_cam);
  EXPECT_LT((step.translation - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);

  EXPECT_EQ(seq.camera.width, 1920);
  EXPECT_EQ(seq.camera.height, 1080);
  EXPECT_NEAR(seq.camera.fy, 1158.0337370751618, 1e-9);
  EXPECT_EQ(seq.camera.fx, seq.camera.fy);
  EXPECT_EQ(seq.camera.cx, 960.0);
  EXPECT_EQ(seq.camera.cy, 540.0);
  EXPECT_EQ(seq.camera.provenance, CameraProvenance::kCalibrated);
  EXPECT_FALSE(seq.frames[1].camera.has_value());
  ASSERT_TRUE(seq.frames[2].camera.has_value());  // the 60-degree frame
  EXPECT_NEAR(seq.frames[2].camera->fy, 935.3074360871938, 1e-9);

  EXPECT_EQ(seq.Tag("weather"), "rain");
  EXPECT_EQ(seq.Tag("time_of_day"), "night");
  EXPECT_EQ(seq.Tag("lens"), "raindrops");
  EXPECT_EQ(seq.Tag("terrain"), std::nullopt);
  for (const ConditionTag& tag : seq.tags) {
    EXPECT_EQ(tag.source, TagSource::kCaptureMetadata);
    EXPECT_EQ(tag.evidence, "clip.json tags." + tag.key);
  }
  ASSERT_TRUE(seq.camera_height.has_value());
  EXPECT_EQ(seq.camera_height->metres, 1.8);
  EXPECT_EQ(seq.camera_height->source, "clip.json camera_height_m (capture tool DeepGTAV)");
  EXPECT_FALSE(loader->LoadSequence("day_clear").camera_height.has_value());  // not in its clip.json
  EXPECT_EQ(seq.metadata["game_weather"], "THUNDER");
  EXPECT_EQ(seq.metadata["rotation_order"], "ZXY");
  EXPECT_EQ(seq.GroundTruth().poses.size(), 4u);
}

TEST(GtaLoader, RefusesUnknownIdsOptionsAndReversedTime) {
  const fs::path root = MakeDataset();
  EXPECT_THROW(OpenGta(root, {{"camera", "front"}}), InputError);
  const auto loader = OpenGta(root, {});
  try {
    loader->LoadSequence("nope");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (root / "dataset.json").string() + ": no clip 'nope'; expected a clip id it lists");
  }
  GtaClip bad = MakeClip("day_clear", 3, 0, "CLEAR", "12:00:00");
  bad.frames[2].t_ns = bad.frames[1].t_ns;
  WriteGtaClip(GtaClipDir(root, "day_clear"), bad);
  try {
    loader->LoadSequence("day_clear");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("frames.csv:4: t_ns 1100000000 not after the previous frame's "
                                                 "1100000000; expected strictly increasing clip time"));
  }
}

// Where `vo-bench run --dataset` and vobench.open find a dataset: a folder, or a
// loader name whose root is in VO_BENCH_<NAME>_ROOT.
TEST(LocateDataset, FolderOrNameWithItsVariable) {
  const fs::path root = testing::MakeTempDir("locate");
  const DatasetLocation folder = LocateDataset(root.string(), "--dataset");
  EXPECT_EQ(folder.root, root);
  EXPECT_EQ(folder.kind, "auto");
  EXPECT_TRUE(folder.variable.empty());
  ::unsetenv("VO_BENCH_KITTI_RAW_ROOT");
  const DatasetLocation unset = LocateDataset("kitti_raw", "--dataset");
  EXPECT_TRUE(unset.root.empty());
  EXPECT_EQ(unset.kind, "kitti_raw");
  EXPECT_EQ(unset.variable, "VO_BENCH_KITTI_RAW_ROOT");
  ::setenv("VO_BENCH_KITTI_RAW_ROOT", root.c_str(), 1);
  EXPECT_EQ(LocateDataset("kitti_raw", "--dataset").root, root);
  ::setenv("VO_BENCH_KITTI_RAW_ROOT", (root / "missing").c_str(), 1);
  try {
    LocateDataset("kitti_raw", "--dataset");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "VO_BENCH_KITTI_RAW_ROOT=" + (root / "missing").string() + ": not a directory");
  }
  ::unsetenv("VO_BENCH_KITTI_RAW_ROOT");
  // A mistyped name is a usage error with a suggestion; a path that is not there, bad input.
  try {
    LocateDataset("kitty", "--dataset");
    ADD_FAILURE() << "no OptionError";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "--dataset");
    EXPECT_THAT(e.what(), HasSubstr("--dataset kitty: not a directory and not a dataset name ("));
    EXPECT_THAT(e.what(), HasSubstr("did you mean 'kitti'"));
  }
  try {
    LocateDataset((root / "no" / "such").string(), "path_or_name");
    ADD_FAILURE() << "no InputError";
  } catch (const OptionError&) {
    ADD_FAILURE() << "a missing path is bad input, not a usage error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("path_or_name " + (root / "no" / "such").string() + ": not a directory"));
  }
}

}  // namespace
}  // namespace vo
