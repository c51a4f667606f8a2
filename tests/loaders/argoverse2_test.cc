#include "loaders/argoverse2.h"

#include <charconv>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr const char* kLog = "7fab2350-7eaf-3b7e-a39d-6937a4c1bede";
constexpr const char* kOtherLog = "00000000-1111-2222-3333-444444444444";

fs::path FixtureLog() { return vo::testing::FixturesDir() / "argoverse2/sensor/val" / kLog; }
fs::path DecodedLog() { return vo::testing::FixturesDir() / "argoverse2/decoded_csv/sensor/val" / kLog; }

// One row of a decoded pose CSV (timestamp_ns or sensor_name, qw..qz, tx_m..tz_m).
struct CsvPose {
  std::string key;
  Eigen::Quaterniond q;
  Eigen::Vector3d t;
  std::int64_t t_ns = 0;
};

double ParseDouble(const std::string& s) {
  double v = 0;
  EXPECT_EQ(std::from_chars(s.data(), s.data() + s.size(), v).ptr, s.data() + s.size()) << s;
  return v;
}

std::vector<CsvPose> ReadPoseCsv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: key,qw,qx,qy,qz,tx_m,ty_m,tz_m
  std::vector<CsvPose> rows;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    EXPECT_EQ(cells.size(), 8u);
    CsvPose row;
    row.key = cells[0];
    row.q = Eigen::Quaterniond(ParseDouble(cells[1]), ParseDouble(cells[2]), ParseDouble(cells[3]),
                               ParseDouble(cells[4]));
    row.t = Eigen::Vector3d(ParseDouble(cells[5]), ParseDouble(cells[6]), ParseDouble(cells[7]));
    std::from_chars(cells[0].data(), cells[0].data() + cells[0].size(), row.t_ns);
    rows.push_back(row);
  }
  return rows;
}

Eigen::Isometry3d ToIsometry(const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

// Independent interpolation: R = Ra exp(alpha log(Ra^T Rb)), t linear.
Eigen::Isometry3d Interpolate(const CsvPose& a, const CsvPose& b, std::int64_t t_ns) {
  const double alpha = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::Matrix3d Ra = a.q.normalized().toRotationMatrix();
  const Eigen::Matrix3d Rb = b.q.normalized().toRotationMatrix();
  const Eigen::AngleAxisd delta(Ra.transpose() * Rb);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Ra * Eigen::AngleAxisd(alpha * delta.angle(), delta.axis()).toRotationMatrix();
  T.translation() = (1 - alpha) * a.t + alpha * b.t;
  return T;
}

void Touch(const fs::path& path) {
  fs::create_directories(path.parent_path());
  std::ofstream(path).put('\0');
}

// An AV2-like log under root/split/log_id: the real fixture tables, a map file
// named for Pittsburgh, and empty images at the given stamps.
fs::path MakeLog(const fs::path& root, const std::string& split, const std::string& log_id,
                 const std::map<std::string, std::vector<std::int64_t>>& images, bool with_poses = true) {
  const fs::path dir = root / split / log_id;
  fs::create_directories(dir / "calibration");
  fs::create_directories(dir / "map");
  if (with_poses) fs::copy_file(FixtureLog() / "city_SE3_egovehicle.feather", dir / "city_SE3_egovehicle.feather");
  for (const char* f : {"calibration/egovehicle_SE3_sensor.feather", "calibration/intrinsics.feather"}) {
    fs::copy_file(FixtureLog() / f, dir / f);
  }
  Touch(dir / "map" / ("log_map_archive_" + log_id + "____PIT_city_31785.json"));
  Touch(dir / "map" / (log_id + "___img_Sim2_city.json"));
  for (const auto& [camera, stamps] : images) {
    fs::create_directories(dir / "sensors/cameras" / camera);
    for (std::int64_t t : stamps) Touch(dir / "sensors/cameras" / camera / (std::to_string(t) + ".jpg"));
  }
  return dir;
}

class Argoverse2Test : public ::testing::Test {
 protected:
  void SetUp() override {
    if (vo::testing::FixturesDir().empty()) GTEST_SKIP() << "../shared/fixtures is absent";
    poses_ = ReadPoseCsv(DecodedLog() / "city_SE3_egovehicle.csv");
    for (const CsvPose& row : ReadPoseCsv(DecodedLog() / "calibration/egovehicle_SE3_sensor.csv")) {
      sensors_[row.key] = row;
    }
    ASSERT_EQ(poses_.size(), 2706u);
    const std::size_t n = poses_.size();
    stamps_ = {
        poses_[0].t_ns - 1000,                                              // before the first pose: dropped
        poses_[5].t_ns,                                                     // exact
        poses_[100].t_ns + (poses_[101].t_ns - poses_[100].t_ns) / 3,       // interpolated
        poses_[2000].t_ns,                                                  // exact
        poses_[2700].t_ns + (poses_[2701].t_ns - poses_[2700].t_ns) / 2,    // interpolated
        poses_[n - 1].t_ns + 1,                                             // after the last pose: dropped
    };
    ASSERT_GT(poses_[101].t_ns - poses_[100].t_ns, 3);
    ASSERT_GT(poses_[2701].t_ns - poses_[2700].t_ns, 2);
    root_ = vo::testing::MakeTempDir("av2");
    MakeLog(root_, "val", kLog, {{"ring_front_center", stamps_}, {"stereo_front_left", {poses_[10].t_ns, poses_[20].t_ns}}});
    MakeLog(root_, "train", kOtherLog, {});
  }

  std::vector<CsvPose> poses_;
  std::map<std::string, CsvPose> sensors_;
  std::vector<std::int64_t> stamps_;
  fs::path root_;
};

TEST_F(Argoverse2Test, ListsOneSequencePerLogForTheDefaultCamera) {
  const Argoverse2Loader loader(root_, {});
  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 2u);
  EXPECT_EQ(infos[0].id, kOtherLog);  // train before val
  EXPECT_EQ(infos[0].split, "train");
  EXPECT_EQ(infos[0].frames, 0u);
  EXPECT_FALSE(infos[0].has_gt);
  EXPECT_EQ(infos[1].id, kLog);
  EXPECT_EQ(infos[1].split, "val");
  EXPECT_EQ(infos[1].frames, 6u);
  EXPECT_TRUE(infos[1].has_gt);
  ASSERT_EQ(infos[1].tags.size(), 1u);
  EXPECT_EQ(infos[1].tags[0].key, "location");
  EXPECT_EQ(infos[1].tags[0].value, "PIT");
}

TEST_F(Argoverse2Test, RingFrontCenterTrajectoryMatchesTheDecodedTables) {
  const Argoverse2Loader loader(root_, {});
  const Sequence seq = loader.LoadSequence(kLog);
  EXPECT_EQ(seq.dataset, "argoverse2");
  EXPECT_EQ(seq.split, "val");
  EXPECT_TRUE(seq.has_gt);
  ASSERT_EQ(seq.frames.size(), 4u);
  EXPECT_EQ(seq.metadata["frames_dropped_outside_poses"], 2);
  EXPECT_EQ(seq.metadata["frames_interpolated_pose"], 2);
  EXPECT_EQ(seq.metadata["frames_exact_pose"], 2);
  EXPECT_EQ(seq.metadata["ego_pose_rows"], 2706);
  EXPECT_EQ(seq.metadata["log"], kLog);
  EXPECT_EQ(seq.metadata["camera"], "ring_front_center");
  EXPECT_EQ(seq.metadata["city"], "PIT");
  EXPECT_EQ(seq.metadata["city_name"], "Pittsburgh");
  ASSERT_TRUE(seq.Tag("location"));
  EXPECT_EQ(*seq.Tag("location"), "PIT");
  EXPECT_EQ(seq.tags[0].source, TagSource::kDatasetField);
  EXPECT_EQ(seq.tags[0].evidence, "map/log_map_archive_" + std::string(kLog) + "____PIT_city_31785.json");

  // intrinsics.csv row ring_front_center.
  EXPECT_EQ(seq.camera.fx, 1776.0414843455);
  EXPECT_EQ(seq.camera.fy, 1776.0414843455);
  EXPECT_EQ(seq.camera.cx, 777.9905731522801);
  EXPECT_EQ(seq.camera.cy, 1013.5243245107571);
  EXPECT_EQ(seq.camera.width, 1550);
  EXPECT_EQ(seq.camera.height, 2048);
  EXPECT_EQ(seq.camera.provenance, CameraProvenance::kCalibrated);

  const CsvPose& ego_cam = sensors_.at("ring_front_center");
  // Camera height: egovehicle_SE3_sensor tz_m of the camera plus the rear
  // axle's ~0.33 m above the ground (the egovehicle origin).
  ASSERT_TRUE(seq.camera_height.has_value());
  EXPECT_DOUBLE_EQ(seq.camera_height->metres, ego_cam.t.z() + 0.33);
  EXPECT_GT(seq.camera_height->metres, 1.5);
  EXPECT_LT(seq.camera_height->metres, 2.2);
  EXPECT_NE(seq.camera_height->source.find("egovehicle_SE3_sensor"), std::string::npos);
  const Eigen::Isometry3d T_ego_cam = ToIsometry(ego_cam.q, ego_cam.t);
  const std::vector<Eigen::Isometry3d> T_city_ego = {
      ToIsometry(poses_[5].q, poses_[5].t), Interpolate(poses_[100], poses_[101], stamps_[2]),
      ToIsometry(poses_[2000].q, poses_[2000].t), Interpolate(poses_[2700], poses_[2701], stamps_[4])};
  const std::vector<bool> interpolated = {false, true, false, true};
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    const Frame& f = seq.frames[i];
    EXPECT_EQ(f.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(f.t_ns, stamps_[i + 1]);
    EXPECT_EQ(f.source_time, std::to_string(stamps_[i + 1]));
    EXPECT_EQ(f.image_path, fs::canonical(root_ / "val" / kLog / "sensors/cameras/ring_front_center" /
                                          (std::to_string(stamps_[i + 1]) + ".jpg"))
                                .string());
    EXPECT_EQ(f.pose_interpolated, interpolated[i]);
    ASSERT_TRUE(f.T_world_cam);
    const Eigen::Isometry3d expected = T_city_ego[i] * T_ego_cam;
    EXPECT_LT((f.T_world_cam->rotation - expected.linear()).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((f.T_world_cam->translation - expected.translation()).cwiseAbs().maxCoeff(), 1e-9);
    // AV2 cameras have OpenCV axes: the optical axis (camera z) of the front
    // camera is the vehicle's forward axis (ego x).
    EXPECT_GT(f.T_world_cam->rotation.col(2).dot(T_city_ego[i].linear().col(0)), 0.999);
  }
  EXPECT_EQ(seq.GroundTruth().size(), 4u);
}

TEST_F(Argoverse2Test, AllCamerasListsEveryCameraFolderAsItsOwnSequence) {
  const Argoverse2Loader loader(root_, {{"camera", "all"}});
  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 2u);  // the train log has no camera folders
  EXPECT_EQ(infos[0].id, std::string(kLog) + "/ring_front_center");
  EXPECT_EQ(infos[1].id, std::string(kLog) + "/stereo_front_left");
  EXPECT_EQ(infos[1].frames, 2u);
  const Sequence stereo = loader.LoadSequence(std::string(kLog) + "/stereo_front_left");
  ASSERT_EQ(stereo.frames.size(), 2u);
  EXPECT_EQ(stereo.camera.width, 2048);
  EXPECT_EQ(stereo.camera.height, 1550);
  const CsvPose& ego_cam = sensors_.at("stereo_front_left");
  const Eigen::Isometry3d expected = ToIsometry(poses_[20].q, poses_[20].t) * ToIsometry(ego_cam.q, ego_cam.t);
  EXPECT_FALSE(stereo.frames[1].pose_interpolated);
  EXPECT_LT((stereo.frames[1].T_world_cam->translation - expected.translation()).norm(), 1e-9);
  EXPECT_THROW(loader.LoadSequence(kLog), InputError);  // camera=all ids carry the camera
  EXPECT_THROW(loader.LoadSequence(std::string(kLog) + "/lidar"), InputError);
}

TEST_F(Argoverse2Test, LogWithoutTheCameraLoadsEmptyWithAReason) {
  const Argoverse2Loader loader(root_, {});
  const Sequence seq = loader.LoadSequence(kOtherLog);
  EXPECT_TRUE(seq.frames.empty());
  EXPECT_FALSE(seq.has_gt);
  EXPECT_EQ(seq.metadata["missing_camera"],
            "no image folder train/" + std::string(kOtherLog) + "/sensors/cameras/ring_front_center");
}

TEST_F(Argoverse2Test, LogWithoutPosesHasFramesButNoGroundTruth) {
  const fs::path root = vo::testing::MakeTempDir("av2_noposes");
  MakeLog(root, "test", kLog, {{"ring_front_center", {stamps_[1], stamps_[2]}}}, false);
  const Sequence seq = Argoverse2Loader(root, {}).LoadSequence(kLog);
  ASSERT_EQ(seq.frames.size(), 2u);
  EXPECT_FALSE(seq.has_gt);
  EXPECT_FALSE(seq.frames[0].T_world_cam);
  EXPECT_EQ(seq.split, "test");
}

TEST_F(Argoverse2Test, OptionsAndIdsAreChecked) {
  EXPECT_THROW(Argoverse2Loader(root_, {{"camera", "ring_front_centre"}}), InputError);
  try {
    Argoverse2Loader(root_, {{"keyframes_only", "true"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("unknown option 'keyframes_only'"));
  }
  const Argoverse2Loader loader(root_, {});
  EXPECT_THROW(loader.LoadSequence("no-such-log"), InputError);
  EXPECT_THROW(loader.LoadSequence(".."), InputError);
  EXPECT_THROW(loader.LoadSequence("../val"), InputError);
}

TEST_F(Argoverse2Test, MissingIntrinsicsAndBadImageNamesAreInputErrors) {
  const fs::path root = vo::testing::MakeTempDir("av2_bad");
  const fs::path log = MakeLog(root, "val", kLog, {{"ring_front_center", {stamps_[1]}}});
  Touch(log / "sensors/cameras/ring_front_center/12ab.jpg");
  try {
    Argoverse2Loader(root, {}).LoadSequence(kLog);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("12ab.jpg: image file name is not <timestamp_ns>.jpg"));
  }
  fs::remove(log / "sensors/cameras/ring_front_center/12ab.jpg");
  fs::remove(log / "calibration/intrinsics.feather");
  try {
    Argoverse2Loader(root, {}).LoadSequence(kLog);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("calibration/intrinsics.feather: cannot open: No such file or directory"));
  }
}

TEST_F(Argoverse2Test, SymlinksOutOfTheRootAreRefused) {
  const fs::path outside = vo::testing::MakeTempDir("av2_outside");
  Touch(outside / (std::to_string(stamps_[1]) + ".jpg"));
  // A camera folder that is a symlink to a folder outside the root.
  const fs::path root = vo::testing::MakeTempDir("av2_symlink_dir");
  const fs::path log = MakeLog(root, "val", kLog, {});
  fs::create_directories(log / "sensors/cameras");
  fs::create_directory_symlink(outside, log / "sensors/cameras/ring_front_center");
  const Argoverse2Loader loader(root, {});
  try {
    loader.LoadSequence(kLog);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("outside the dataset root"));
  }
  EXPECT_THROW(loader.ListSequences(), InputError);
  // One image that is a symlink to a file outside the root.
  const fs::path root2 = vo::testing::MakeTempDir("av2_symlink_file");
  const fs::path log2 = MakeLog(root2, "val", kLog, {{"ring_front_center", {stamps_[2]}}});
  fs::create_symlink(outside / (std::to_string(stamps_[1]) + ".jpg"),
                     log2 / "sensors/cameras/ring_front_center" / (std::to_string(stamps_[1]) + ".jpg"));
  try {
    Argoverse2Loader(root2, {}).LoadSequence(kLog);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("outside the dataset root"));
  }
}

TEST_F(Argoverse2Test, RegisteredAndDetected) {
  EXPECT_TRUE(DetectArgoverse2(root_));
  EXPECT_FALSE(DetectArgoverse2(vo::testing::MakeTempDir("av2_empty")));
  ASSERT_NE(FindLoader("argoverse2"), nullptr);
  EXPECT_EQ(OpenDataset(root_, "argoverse2", {})->name(), "argoverse2");
  EXPECT_EQ(OpenDataset(root_, "auto", {})->name(), "argoverse2");
}

TEST_F(Argoverse2Test, TheRealFixtureLogHasNoImages) {
  const fs::path root = vo::testing::FixturesDir() / "argoverse2/sensor";
  EXPECT_TRUE(DetectArgoverse2(root));
  const Argoverse2Loader loader(root, {});
  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 1u);
  EXPECT_EQ(infos[0].id, kLog);
  EXPECT_EQ(infos[0].frames, 0u);
  EXPECT_TRUE(infos[0].tags.empty());  // only the Sim2 map JSON, no vector map
  const Sequence seq = loader.LoadSequence(kLog);
  EXPECT_TRUE(seq.frames.empty());
  EXPECT_TRUE(seq.metadata.contains("missing_camera"));
}

TEST(Argoverse2, CityFromMapFileName) {
  EXPECT_EQ(Argoverse2CityFromMapFileName(
                "log_map_archive_0c6e62d7-bdfa-3061-8d3d-03b13aa21f68____PIT_city_31785.json"),
            "PIT");
  EXPECT_EQ(Argoverse2CityFromMapFileName("log_map_archive_x____WDC_city_1.json"), "WDC");
  EXPECT_EQ(Argoverse2CityFromMapFileName("log_map_archive_x__ATX_city_77.json"), "ATX");
  EXPECT_EQ(Argoverse2CityFromMapFileName("7fab2350-7eaf-3b7e-a39d-6937a4c1bede___img_Sim2_city.json"), "");
  EXPECT_EQ(Argoverse2CityFromMapFileName("log_map_archive_x____pit_city_1.json"), "");
  EXPECT_EQ(Argoverse2CityFromMapFileName("log_map_archive_x____PIT_city_1.npy"), "");
  EXPECT_EQ(Argoverse2CameraNames().size(), 9u);
}

}  // namespace
}  // namespace vo
