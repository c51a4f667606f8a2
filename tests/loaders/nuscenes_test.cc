#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "loaders/condition_phrases.h"
#include "loaders/dataset_paths.h"
#include "loaders/json_rows.h"
#include "loaders/loader.h"
#include "loaders/nuscenes.h"
#include "loaders/nuscenes_index.h"
#include "util/input_error.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using json = nlohmann::json;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void WriteAll(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

// Hand-built 4x4 rigid transform from a w,x,y,z quaternion and a translation,
// independent of the loader's Rigid3d code path.
Eigen::Matrix4d Transform(double w, double x, double y, double z, const Eigen::Vector3d& t) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  m.topRightCorner<3, 1>() = t;
  return m;
}

void ExpectPose(const Rigid3d& pose, const Eigen::Matrix4d& expected, double tolerance = 1e-9) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(pose.rotation(r, c), expected(r, c), tolerance) << r << "," << c;
    EXPECT_NEAR(pose.translation(r), expected(r, 3), tolerance) << r;
  }
}

std::string Canonical(const fs::path& p) { return fs::weakly_canonical(p).string(); }

// ---------------------------------------------------------------------------
// Description rules: every rule and its traps.

struct RuleCase {
  const char* description;
  const char* time_of_day;  // "" = no tag
  const char* weather;
};

TEST(NuScenesDescriptionRules, EveryRuleAndTrap) {
  const RuleCase cases[] = {
      {"Night, big street, bus stop, high speed", "night", "clear"},  // scene-1077
      {"Night, after rain, many peds, PMD", "night", "wet_after_rain"},  // scene-1094: wet road, not rain
      {"after heavy rain, wet road", "day", "wet_after_rain"},         // "after" earlier in the phrase
      {"Rain, parking lot, peds", "day", "rain"},
      {"heavy rain, construction", "day", "rain"},
      {"Raining hard, night driving", "night", "rain"},
      {"Train station, terrain, brain, drain", "day", "clear"},       // rain only inside other words
      {"Nightlife district, overnight parking", "day", "clear"},      // night only inside other words
      {"Parked after rain; rain again later", "day", "rain"},          // real rain elsewhere wins
      {"", "", ""},                                                    // empty says nothing
  };
  for (const RuleCase& c : cases) {
    const std::vector<ConditionTag> tags = TagsFromDescription(c.description);
    std::string time_of_day, weather;
    for (const ConditionTag& tag : tags) {
      EXPECT_EQ(tag.source, TagSource::kParsedDescription);
      if (tag.key == "time_of_day") time_of_day = tag.value;
      if (tag.key == "weather") weather = tag.value;
    }
    EXPECT_EQ(time_of_day, c.time_of_day) << c.description;
    EXPECT_EQ(weather, c.weather) << c.description;
  }
  // Evidence: the phrase that fired, or the stated default rule.
  const std::vector<ConditionTag> tags = TagsFromDescription("Night, heavy rain, peds");
  ASSERT_EQ(tags.size(), 2u);
  EXPECT_EQ(tags[0].evidence, "Night");
  EXPECT_EQ(tags[1].evidence, "heavy rain");
  const std::vector<ConditionTag> day = TagsFromDescription("Parking lot");
  ASSERT_EQ(day.size(), 2u);
  EXPECT_EQ(day[0].value, "day");
  EXPECT_EQ(day[0].evidence, "no 'night' phrase");
  EXPECT_EQ(day[1].evidence, "no 'rain' phrase");
  const std::vector<ConditionTag> wet = TagsFromDescription("Night, after rain, many peds");
  ASSERT_EQ(wet.size(), 2u);
  EXPECT_EQ(wet[1].value, "wet_after_rain");
  EXPECT_EQ(wet[1].evidence, "after rain");
  EXPECT_EQ(NuScenesDescriptionRules().size(), 2u);
}

TEST(NuScenesHelpers, MicrosecondsAndSplit) {
  EXPECT_EQ(MicrosecondsTextToNanoseconds("1532402927612460", "t"), 1532402927612460000);
  EXPECT_EQ(MicrosecondsTextToNanoseconds("1556675185903083.2", "t"), 1556675185903083200);
  EXPECT_EQ(MicrosecondsTextToNanoseconds("1556675185850000.0", "t"), 1556675185850000000);
  EXPECT_EQ(MicrosecondsTextToNanoseconds("1.0005", "t"), 1001);  // rounded to the nanosecond
  EXPECT_EQ(MicrosecondsTextToNanoseconds("1.00049", "t"), 1000);
  EXPECT_EQ(MicrosecondsTextToNanoseconds("1.5e3", "t"), 1500000);
  EXPECT_THROW(MicrosecondsTextToNanoseconds("99999999999999999999", "t"), InputError);
  EXPECT_THROW(MicrosecondsTextToNanoseconds("", "t"), InputError);
  EXPECT_THROW(MicrosecondsTextToNanoseconds("12.", "t"), InputError);
  EXPECT_EQ(ZeroVoSplit("singapore-onenorth"), "zerovo_train");
  EXPECT_EQ(ZeroVoSplit("boston-seaport"), "zerovo_test");
  EXPECT_EQ(ZeroVoSplit("singapore-queenstown"), "zerovo_test");
  EXPECT_EQ(ZeroVoSplit("singapore-hollandvillage"), "zerovo_test");
  EXPECT_EQ(ZeroVoSplit("Palo Alto"), "other");
}

// ---------------------------------------------------------------------------
// The streaming row reader across tiny blocks.

TEST(JsonRows, RowsAcrossBlockBoundariesWithTrickyStrings) {
  const fs::path dir = testing::MakeTempDir("nusc_rows");
  const std::string text =
      "[\n {\"a\": \"x},{\\\"y\", \"n\": [1, [2, 3]], \"b\": \"\\\\\"},\n"
      "  {\"a\": \"second\", \"n\": [], \"b\": \"{[\"} ,{\"a\":\"third\",\"b\":\"\"}\n]\n";
  WriteAll(dir / "t.json", text);
  for (std::size_t block : {std::size_t{8}, std::size_t{13}, std::size_t{64}, std::size_t{1} << 20}) {
    std::vector<std::string> a, b;
    std::vector<std::size_t> rows;
    json_rows::ForEachRow(
        dir / "t.json",
        [&](simdjson::ondemand::object& row, const json_rows::RowContext& context) {
          rows.push_back(context.row);
          for (auto field_result : row) {
            simdjson::ondemand::field field;
            std::string_view key;
            ASSERT_FALSE(std::move(field_result).get(field));
            ASSERT_FALSE(field.unescaped_key().get(key));
            simdjson::ondemand::value value = field.value();
            if (key == "a") a.emplace_back(json_rows::GetString(value, context, key));
            if (key == "b") b.emplace_back(json_rows::GetString(value, context, key));
          }
        },
        block);
    EXPECT_EQ(rows, (std::vector<std::size_t>{0, 1, 2})) << block;
    EXPECT_EQ(a, (std::vector<std::string>{"x},{\"y", "second", "third"})) << block;
    EXPECT_EQ(b, (std::vector<std::string>{"\\", "{[", ""})) << block;
  }
}

TEST(JsonRows, BracesInsideStringsAtEveryAlignment) {
  // No backslashes: the 16-byte scan path, with strings full of braces and
  // brackets straddling block edges at every offset.
  const fs::path dir = testing::MakeTempDir("nusc_rows_align");
  std::string text = "[";
  std::vector<std::string> expected;
  for (int i = 0; i < 60; ++i) {
    std::string value = std::string(static_cast<std::size_t>(i), ' ') + "}]{[],}" +
                        std::string(static_cast<std::size_t>(i % 7), 'x');
    expected.push_back(value);
    text += (i == 0 ? "" : ",") + std::string(static_cast<std::size_t>(i % 5), ' ') + "{\"v\": \"" + value +
            "\", \"n\": [[1], {\"k\": [2]}]}";
  }
  text += "]";
  WriteAll(dir / "t.json", text);
  for (std::size_t block : {std::size_t{1}, std::size_t{4096}, std::size_t{1} << 20}) {
    std::vector<std::string> values;
    json_rows::ForEachRow(
        dir / "t.json",
        [&](simdjson::ondemand::object& row, const json_rows::RowContext& context) {
          simdjson::ondemand::value value;
          ASSERT_FALSE(row.find_field("v").get(value));
          values.emplace_back(json_rows::GetString(value, context, "v"));
        },
        block);
    EXPECT_EQ(values, expected) << block;
  }
}

TEST(JsonRows, BadStructureNamesFileAndLine) {
  const fs::path dir = testing::MakeTempDir("nusc_rows_bad");
  const auto error_of = [&](const std::string& text) {
    WriteAll(dir / "t.json", text);
    try {
      // On-demand parsing validates what it reads: read every "a".
      json_rows::ForEachRow(
          dir / "t.json",
          [](simdjson::ondemand::object& row, const json_rows::RowContext& context) {
            simdjson::ondemand::value value;
            if (!row.find_field("a").get(value)) json_rows::GetUint(value, context, "a");
          },
          8);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("[{\"a\": 1},\n{\"a\": \"unterminated"), HasSubstr("t.json:2: truncated"));
  EXPECT_THAT(error_of("[{\"a\": 1},\n{\"a\": 2}"), HasSubstr("truncated"));
  EXPECT_THAT(error_of("[{\"a\": 1}\n{\"a\": 2}]"), HasSubstr("t.json:2: after row 0"));
  EXPECT_THAT(error_of("{\"a\": 1}"), HasSubstr("expected a JSON array"));
  EXPECT_THAT(error_of("[{\"a\": 1}, 5]"), HasSubstr("row 1"));
  EXPECT_THAT(error_of("[{\"a\": 1},\n\n{\"a\": tru}]"), HasSubstr("t.json:3: row 1: field 'a'"));
  EXPECT_THAT(error_of("[{\"a\": 1}] x"), HasSubstr("after the closing ']'"));
  EXPECT_EQ(error_of("[]"), "no error");
  EXPECT_EQ(error_of(" [ {\"a\": 1} ] \n"), "no error");
}

// ---------------------------------------------------------------------------
// The Lyft L5 sample tables (exact nuScenes schema, tables directly in root).

TEST(NuScenesLoader, LyftFixtureTables) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path root = testing::FixturesDir() / "nuscenes/schema_examples/lyft_v1.01-train_tables";
  const fs::path cache = testing::MakeTempDir("nusc_lyft_cache");
  ASSERT_TRUE(DetectNuScenes(root));
  NuScenesLoader loader(root, {{"cache_dir", cache.string()}});
  EXPECT_EQ(loader.tables_dir(), root);
  EXPECT_EQ(loader.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);
  EXPECT_EQ(loader.index_path().parent_path(), cache);
  EXPECT_FALSE(fs::exists(root / ".vo_bench_index.bin"));  // cache_dir keeps the fixture folder clean
  EXPECT_EQ(loader.channels(),
            (std::vector<std::string>{"CAM_BACK", "CAM_BACK_LEFT", "CAM_BACK_RIGHT", "CAM_FRONT", "CAM_FRONT_LEFT",
                                      "CAM_FRONT_RIGHT", "CAM_FRONT_ZOOMED"}));

  // One scene; 10 sample_data rows = 7 cameras x 1 frame + 3 lidars.
  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 1u);
  const std::string id = "host-a101-lidar0-1240710366399037786-1240710391298976894";
  EXPECT_EQ(infos[0].id, id);
  EXPECT_EQ(infos[0].frames, 1u);
  EXPECT_EQ(infos[0].split, "other");  // Palo Alto is not in the paper's split

  const Sequence s = loader.LoadSequence(id);
  ASSERT_EQ(s.frames.size(), 1u);
  const Frame& f = s.frames[0];
  // sample_data ff8dc9f6...: CAM_FRONT via calibrated_sensor 8e73e320... -> sensor eb9e8f60...
  EXPECT_EQ(f.source_time, "1556675185850000.0");
  EXPECT_EQ(f.t_ns, 1556675185850000000);
  EXPECT_EQ(f.image_path, Canonical(root / "images/host-a101_cam0_1240710385850000006.jpeg"));
  EXPECT_EQ(s.camera.width, 1920);
  EXPECT_EQ(s.camera.height, 1080);
  EXPECT_DOUBLE_EQ(s.camera.fx, 1109.05239567);
  EXPECT_DOUBLE_EQ(s.camera.fy, 1109.05239567);
  EXPECT_DOUBLE_EQ(s.camera.cx, 957.849065461);
  EXPECT_DOUBLE_EQ(s.camera.cy, 539.672710373);
  EXPECT_EQ(s.camera.provenance, CameraProvenance::kCalibrated);
  // calibrated_sensor 8e73e320... translation z: the ego frame is the rear
  // axle centre projected onto the ground, so z is the height above it.
  ASSERT_TRUE(s.camera_height.has_value());
  EXPECT_DOUBLE_EQ(s.camera_height->metres, 1.6584901808053665);
  EXPECT_NE(s.camera_height->source.find("calibrated_sensor.translation z of CAM_FRONT"), std::string::npos);
  // ego_pose c8cc0f98... * calibrated_sensor 8e73e320..., numbers copied from the JSON rows.
  const Eigen::Matrix4d world_ego = Transform(0.9771074820865069, 0.02441896418134605, 0.0005714443495801867,
                                              -0.21133943335362704,
                                              {457.9072504092915, 2679.6595568787397, -18.628687376575407});
  const Eigen::Matrix4d ego_cam = Transform(0.5090416344726354, -0.49422295323980653, 0.4930125688749941,
                                            -0.5035463174283287,
                                            {1.5039405282244198, -0.02676183592864872, 1.6584901808053665});
  ASSERT_TRUE(f.T_world_cam.has_value());
  ExpectPose(*f.T_world_cam, world_ego * ego_cam);
  EXPECT_EQ(s.Tag("location"), "Palo Alto");
  EXPECT_FALSE(s.Tag("time_of_day").has_value());  // empty description: no condition tags
  EXPECT_EQ(s.split, "other");
  EXPECT_TRUE(s.has_gt);

  // Another channel: CAM_BACK = sample_data 6054a129..., ego 4c69be75..., calib 59155106....
  NuScenesLoader back(root, {{"cache_dir", cache.string()}, {"camera", "CAM_BACK"}});
  EXPECT_EQ(back.index_origin(), NuScenesLoader::IndexOrigin::kCache);
  const Sequence sb = back.LoadSequence(id);
  ASSERT_EQ(sb.frames.size(), 1u);
  EXPECT_EQ(sb.frames[0].source_time, "1556675185800000.0");
  ExpectPose(*sb.frames[0].T_world_cam,
             Transform(0.97631738386773, 0.024355142980323354, 0.00012664593502934425, -0.21496785091935613,
                       {457.3505853301973, 2679.91052666971, -18.620076176991617}) *
                 Transform(-0.4944743277529699, 0.5037402715904608, 0.5076908453442883, -0.49395433344067297,
                           {0.8201327486252449, -0.002437920474569259, 1.6531257722973938}));

  EXPECT_THROW(NuScenesLoader(root, {{"cache_dir", cache.string()}, {"camera", "LIDAR_TOP"}}), InputError);
  EXPECT_THROW(NuScenesLoader(root, {{"cache_dir", cache.string()}, {"colour", "red"}}), InputError);
}

// ---------------------------------------------------------------------------
// A small generated dataset in the nuScenes layout.

std::string Tok(int n) {
  char buffer[33];
  std::snprintf(buffer, sizeof(buffer), "%032x", n);
  return buffer;
}

constexpr double kH = 0.70710678118654752;  // cos 45 deg

struct Generated {
  fs::path root;
  fs::path tables;
  std::string hostile_token;
};

// Two scenes (singapore-onenorth "Night, after rain, ..." and boston-seaport
// "Rain, train station"), sensors CAM_FRONT, CAM_BACK, LIDAR_TOP.
// scene-0001 CAM_FRONT: 5 frames, 2 keyframes, written out of time order;
// CAM_BACK: 2 frames; LIDAR_TOP: 2 rows. scene-0002 CAM_FRONT: 3 frames.
// Ego poses: scene 1 identity rotation at x = frame index; scene 2 yawed 90 deg.
Generated WriteDataset(const std::string& name, bool hostile = false) {
  Generated g;
  g.root = testing::MakeTempDir(name);
  g.tables = g.root / "v1.0-mini";
  json sensor = json::array({
      {{"token", Tok(901)}, {"channel", "CAM_FRONT"}, {"modality", "camera"}},
      {{"token", Tok(902)}, {"channel", "CAM_BACK"}, {"modality", "camera"}},
      {{"token", Tok(903)}, {"channel", "LIDAR_TOP"}, {"modality", "lidar"}},
  });
  const json K = json::array({json::array({1266.4, 0.0, 816.3}), json::array({0.0, 1266.4, 491.5}),
                              json::array({0.0, 0.0, 1.0})});
  json calibrated = json::array();
  for (int scene = 1; scene <= 2; ++scene) {
    calibrated.push_back({{"token", Tok(800 + 10 * scene + 1)}, {"sensor_token", Tok(901)},
                          {"translation", {1.5, 0.0, 1.6}}, {"rotation", {0.5, -0.5, 0.5, -0.5}},
                          {"camera_intrinsic", K}});
    calibrated.push_back({{"token", Tok(800 + 10 * scene + 2)}, {"sensor_token", Tok(902)},
                          {"translation", {-1.0, 0.0, 1.6}}, {"rotation", {0.5, 0.5, -0.5, -0.5}},
                          {"camera_intrinsic", K}});
    calibrated.push_back({{"token", Tok(800 + 10 * scene + 3)}, {"sensor_token", Tok(903)},
                          {"translation", {0.9, 0.0, 1.8}}, {"rotation", {1.0, 0.0, 0.0, 0.0}},
                          {"camera_intrinsic", json::array()}});
  }
  json log = json::array({
      {{"token", Tok(701)}, {"logfile", "n015-2018-07-24-11-22-45+0800"}, {"vehicle", "n015"},
       {"date_captured", "2018-07-24"}, {"location", "singapore-onenorth"}},
      {{"token", Tok(702)}, {"logfile", "n008-2018-08-01-15-16-36-0400"}, {"vehicle", "n008"},
       {"date_captured", "2018-08-01"}, {"location", "boston-seaport"}},
  });
  json scene = json::array({
      {{"token", Tok(601)}, {"log_token", Tok(701)}, {"nbr_samples", 2}, {"first_sample_token", Tok(501)},
       {"last_sample_token", Tok(502)}, {"name", "scene-0001"}, {"description", "Night, after rain, many peds"}},
      {{"token", Tok(602)}, {"log_token", Tok(702)}, {"nbr_samples", 1}, {"first_sample_token", Tok(503)},
       {"last_sample_token", Tok(503)}, {"name", "scene-0002"}, {"description", "Rain, train station"}},
  });
  json sample = json::array({
      {{"token", Tok(501)}, {"timestamp", 1000100000}, {"prev", ""}, {"next", Tok(502)}, {"scene_token", Tok(601)}},
      {{"token", Tok(502)}, {"timestamp", 1000400000}, {"prev", Tok(501)}, {"next", ""}, {"scene_token", Tok(601)}},
      {{"token", Tok(503)}, {"timestamp", 2000100000}, {"prev", ""}, {"next", ""}, {"scene_token", Tok(602)}},
  });
  json sample_data = json::array();
  json ego_pose = json::array();
  const auto add = [&](int token, int sample_token, int calib, std::int64_t t_us, bool key, const std::string& file,
                       int width, int height, double x, bool yawed) {
    sample_data.push_back({{"token", Tok(token)}, {"sample_token", Tok(sample_token)}, {"ego_pose_token", Tok(token)},
                           {"calibrated_sensor_token", Tok(calib)}, {"timestamp", t_us}, {"fileformat", "jpg"},
                           {"is_key_frame", key}, {"height", height}, {"width", width}, {"filename", file},
                           {"prev", ""}, {"next", ""}});
    ego_pose.push_back({{"token", Tok(token)}, {"timestamp", t_us}, {"rotation", yawed ? json{kH, 0.0, 0.0, kH}
                                                                                      : json{1.0, 0.0, 0.0, 0.0}},
                        {"translation", {x, 2.0 * x, 0.0}}});
  };
  const std::string front = "n015-2018-07-24-11-22-45+0800__CAM_FRONT__";
  // scene-0001 CAM_FRONT, file order shuffled; t_us = 1000000000 + 83333 * i (12 Hz).
  add(104, 502, 811, 1000333332, false, "sweeps/CAM_FRONT/" + front + "1000333332.jpg", 1600, 900, 4, false);
  add(100, 501, 811, 1000000000, false, "sweeps/CAM_FRONT/" + front + "1000000000.jpg", 1600, 900, 0, false);
  add(102, 501, 811, 1000166666, false, "sweeps/CAM_FRONT/" + front + "1000166666.jpg", 1600, 900, 2, false);
  add(101, 501, 811, 1000083333, true, "samples/CAM_FRONT/" + front + "1000083333.jpg", 1600, 900, 1, false);
  add(103, 502, 811, 1000249999, true, hostile ? "../../etc/passwd" : "samples/CAM_FRONT/" + front + "1000249999.jpg",
      1600, 900, 3, false);
  // scene-0001 CAM_BACK and LIDAR_TOP (lidar rows have width/height 0, as in nuScenes).
  add(110, 501, 812, 1000050000, true, "samples/CAM_BACK/b0.jpg", 1600, 900, 10, false);
  add(111, 502, 812, 1000130000, false, "sweeps/CAM_BACK/b1.jpg", 1600, 900, 11, false);
  add(120, 501, 813, 1000000500, true, "samples/LIDAR_TOP/l0.pcd.bin", 0, 0, 20, false);
  add(121, 502, 813, 1000050500, false, "sweeps/LIDAR_TOP/l1.pcd.bin", 0, 0, 21, false);
  // scene-0002 CAM_FRONT, yawed 90 deg; the middle one is a keyframe.
  add(200, 503, 821, 2000000000, false, "sweeps/CAM_FRONT/s2_0.jpg", 1600, 900, 5, true);
  add(201, 503, 821, 2000083333, true, "samples/CAM_FRONT/s2_1.jpg", 1600, 900, 6, true);
  add(202, 503, 821, 2000166666, false, "sweeps/CAM_FRONT/s2_2.jpg", 1600, 900, 7, true);
  g.hostile_token = Tok(103);

  WriteAll(g.tables / "sensor.json", sensor.dump(1));
  WriteAll(g.tables / "calibrated_sensor.json", calibrated.dump(0));
  WriteAll(g.tables / "log.json", log.dump(2));
  WriteAll(g.tables / "scene.json", scene.dump(2));
  WriteAll(g.tables / "sample.json", sample.dump());
  WriteAll(g.tables / "sample_data.json", sample_data.dump(0));
  WriteAll(g.tables / "ego_pose.json", ego_pose.dump(0));
  WriteAll(g.tables / "map.json", "[]");
  return g;
}

LoaderOptions CacheIn(const fs::path& dir, LoaderOptions options = {}) {
  options["cache_dir"] = dir.string();
  return options;
}

TEST(NuScenesLoader, GeneratedDatasetFramesPosesTagsSplit) {
  const Generated g = WriteDataset("nusc_gen");
  ASSERT_TRUE(DetectNuScenes(g.root));
  EXPECT_FALSE(DetectNuScenes(g.root / "v1.0-mini" / "nothing"));
  NuScenesLoader loader(g.root, {});
  EXPECT_EQ(loader.tables_dir(), g.tables);
  // Opening never writes into the dataset (issue 11): the index goes to the user's cache folder.
  EXPECT_FALSE(fs::exists(g.tables / ".vo_bench_index.bin"));
  ASSERT_FALSE(loader.index_path().empty());
  EXPECT_EQ(loader.index_path().parent_path(), UserCacheDir());
  EXPECT_EQ(loader.channels(), (std::vector<std::string>{"CAM_BACK", "CAM_FRONT"}));

  const std::vector<SequenceInfo> infos = loader.ListSequences();
  ASSERT_EQ(infos.size(), 2u);
  EXPECT_EQ(infos[0].id, "scene-0001");
  EXPECT_EQ(infos[0].frames, 5u);
  EXPECT_EQ(infos[0].split, "zerovo_train");
  EXPECT_EQ(infos[1].id, "scene-0002");
  EXPECT_EQ(infos[1].frames, 3u);
  EXPECT_EQ(infos[1].split, "zerovo_test");

  const Sequence s1 = loader.LoadSequence("scene-0001");
  EXPECT_EQ(s1.dataset, "nuscenes");
  ASSERT_EQ(s1.frames.size(), 5u);
  const std::int64_t expected_us[] = {1000000000, 1000083333, 1000166666, 1000249999, 1000333332};
  for (std::size_t i = 0; i < 5; ++i) {
    const Frame& f = s1.frames[i];
    EXPECT_EQ(f.index, static_cast<std::int64_t>(i));
    EXPECT_EQ(f.t_ns, expected_us[i] * 1000);
    EXPECT_EQ(f.source_time, std::to_string(expected_us[i]));
    const bool key = i == 1 || i == 3;
    EXPECT_EQ(f.image_path, Canonical(g.root / (key ? "samples" : "sweeps") / "CAM_FRONT" /
                                      ("n015-2018-07-24-11-22-45+0800__CAM_FRONT__" +
                                       std::to_string(expected_us[i]) + ".jpg")));
    // Ego at (i, 2i, 0), identity rotation; CAM_FRONT at (1.5, 0, 1.6) looking along ego x:
    // camera z (forward) = world x, camera x (right) = world -y, camera y (down) = world -z.
    Eigen::Matrix4d expected = Eigen::Matrix4d::Identity();
    expected.topLeftCorner<3, 3>() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    expected.topRightCorner<3, 1>() = Eigen::Vector3d(double(i) + 1.5, 2.0 * double(i), 1.6);
    ASSERT_TRUE(f.T_world_cam.has_value());
    ExpectPose(*f.T_world_cam, expected);
    EXPECT_FALSE(f.camera.has_value());
  }
  EXPECT_EQ(s1.camera.width, 1600);
  EXPECT_EQ(s1.camera.height, 900);
  EXPECT_DOUBLE_EQ(s1.camera.fx, 1266.4);
  EXPECT_DOUBLE_EQ(s1.camera.cx, 816.3);
  EXPECT_DOUBLE_EQ(s1.camera.cy, 491.5);
  EXPECT_EQ(s1.split, "zerovo_train");
  EXPECT_EQ(s1.Tag("location"), "singapore-onenorth");
  EXPECT_EQ(s1.Tag("time_of_day"), "night");
  EXPECT_EQ(s1.Tag("weather"), "wet_after_rain");  // "after rain" is not rain
  EXPECT_EQ(s1.metadata["keyframe_indices"], json({1, 3}));
  EXPECT_EQ(s1.metadata["logfile"], "n015-2018-07-24-11-22-45+0800");
  EXPECT_EQ(s1.metadata["description"], "Night, after rain, many peds");

  const Sequence s2 = loader.LoadSequence("scene-0002");
  ASSERT_EQ(s2.frames.size(), 3u);
  EXPECT_EQ(s2.split, "zerovo_test");
  EXPECT_EQ(s2.Tag("location"), "boston-seaport");
  EXPECT_EQ(s2.Tag("time_of_day"), "day");
  EXPECT_EQ(s2.Tag("weather"), "rain");  // "train" in the same description does not matter
  // Ego yawed +90 deg at (7, 14, 0): forward is world +y; the camera sits 1.5 m ahead of the ego.
  Eigen::Matrix4d expected = Eigen::Matrix4d::Identity();
  expected.topLeftCorner<3, 3>() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  expected.topRightCorner<3, 1>() = Eigen::Vector3d(7.0, 14.0 + 1.5, 1.6);
  ExpectPose(*s2.frames[2].T_world_cam, expected);

  // Keyframes only: the 2 Hz samples.
  NuScenesLoader keys(g.root, {{"keyframes_only", "true"}});
  EXPECT_EQ(keys.index_origin(), NuScenesLoader::IndexOrigin::kCache);
  const std::vector<SequenceInfo> key_infos = keys.ListSequences();
  ASSERT_EQ(key_infos.size(), 2u);
  EXPECT_EQ(key_infos[0].frames, 2u);
  EXPECT_EQ(key_infos[1].frames, 1u);
  const Sequence k1 = keys.LoadSequence("scene-0001");
  ASSERT_EQ(k1.frames.size(), 2u);
  EXPECT_EQ(k1.frames[0].t_ns, 1000083333000);
  EXPECT_EQ(k1.frames[1].t_ns, 1000249999000);
  EXPECT_EQ(k1.frames[1].index, 1);

  // CAM_BACK: two frames in scene-0001, none in scene-0002 (not listed).
  NuScenesLoader back(g.root, {{"camera", "CAM_BACK"}});
  const std::vector<SequenceInfo> back_infos = back.ListSequences();
  ASSERT_EQ(back_infos.size(), 1u);
  EXPECT_EQ(back_infos[0].frames, 2u);
  EXPECT_THROW(back.LoadSequence("scene-0002"), InputError);
  EXPECT_THROW(back.LoadSequence("scene-9999"), InputError);
  const Sequence b = back.LoadSequence("scene-0001");
  ASSERT_EQ(b.frames.size(), 2u);
  // CAM_BACK rotation (0.5, 0.5, -0.5, -0.5) looks along ego -x.
  Eigen::Matrix4d back_expected = Eigen::Matrix4d::Identity();
  back_expected.topLeftCorner<3, 3>() = Eigen::Quaterniond(0.5, 0.5, -0.5, -0.5).toRotationMatrix();
  back_expected.topRightCorner<3, 1>() = Eigen::Vector3d(10.0 - 1.0, 20.0, 1.6);
  ExpectPose(*b.frames[0].T_world_cam, back_expected);
  EXPECT_NEAR(b.frames[0].T_world_cam->rotation(0, 2), -1.0, 1e-12);

  // Through the registry.
  ASSERT_NE(FindLoader("nuscenes"), nullptr);
  const std::unique_ptr<DatasetLoader> via_registry = OpenDataset(g.root, "nuscenes", {});
  EXPECT_EQ(via_registry->name(), "nuscenes");
  EXPECT_EQ(via_registry->ListSequences().size(), 2u);
}

TEST(NuScenesLoader, IndexCacheIsReusedAndInvalidated) {
  const Generated g = WriteDataset("nusc_cache");
  const fs::path cache = testing::MakeTempDir("nusc_cache_dir");
  NuScenesLoader first(g.root, CacheIn(cache));
  EXPECT_EQ(first.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);
  EXPECT_TRUE(fs::exists(first.index_path()));
  EXPECT_EQ(first.index_path().parent_path(), cache);
  EXPECT_FALSE(fs::exists(g.tables / ".vo_bench_index.bin"));

  NuScenesLoader second(g.root, CacheIn(cache));
  EXPECT_EQ(second.index_origin(), NuScenesLoader::IndexOrigin::kCache);
  const Sequence a = first.LoadSequence("scene-0001");
  const Sequence b = second.LoadSequence("scene-0001");
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].t_ns, b.frames[i].t_ns);
    EXPECT_EQ(a.frames[i].image_path, b.frames[i].image_path);
    EXPECT_EQ(a.frames[i].T_world_cam->translation, b.frames[i].T_world_cam->translation);
  }

  // A changed table (size and mtime) invalidates the index.
  {
    std::ofstream out(g.tables / "ego_pose.json", std::ios::app);
    out << "\n";
  }
  NuScenesLoader third(g.root, CacheIn(cache));
  EXPECT_EQ(third.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);
  EXPECT_THAT(third.index_note(), HasSubstr("tables changed"));
  NuScenesLoader fourth(g.root, CacheIn(cache));
  EXPECT_EQ(fourth.index_origin(), NuScenesLoader::IndexOrigin::kCache);
  NuScenesLoader forced(g.root, CacheIn(cache, {{"rebuild_index", "true"}}));
  EXPECT_EQ(forced.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);

  // A table changed after the index was read is not reread, but a new open notices.
  const std::string sample_data = ReadAll(g.tables / "sample_data.json");
  WriteAll(g.tables / "sample_data.json", sample_data + " ");
  NuScenesLoader fifth(g.root, CacheIn(cache));
  EXPECT_EQ(fifth.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);

  // Edited in place with the same size and the mtime put back (a sync tool,
  // a restore): the content hash tells, and the new description is served.
  NuScenesLoader before_edit(g.root, CacheIn(cache));
  ASSERT_EQ(before_edit.index_origin(), NuScenesLoader::IndexOrigin::kCache);
  const fs::path scene_table = g.tables / "scene.json";
  const auto mtime = fs::last_write_time(scene_table);
  const std::string scenes = ReadAll(scene_table);
  const std::size_t at = scenes.find("Night, after rain");
  ASSERT_NE(at, std::string::npos);
  std::string edited = scenes;
  edited.replace(at, 17, "Day,   sunny road");
  ASSERT_EQ(edited.size(), scenes.size());
  WriteAll(scene_table, edited);
  fs::last_write_time(scene_table, mtime);
  ASSERT_EQ(fs::file_size(scene_table), scenes.size());
  NuScenesLoader after_edit(g.root, CacheIn(cache));
  EXPECT_EQ(after_edit.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);
  EXPECT_THAT(after_edit.index_note(), HasSubstr("tables changed"));
  EXPECT_EQ(after_edit.LoadSequence("scene-0001").Tag("time_of_day"), "day");
}

// The nuscenes_index_fuzzer's seed (tests/fuzz/corpus/nuscenes_index_fuzzer)
// is an index this loader built from the generated tables; it must stay an
// index of the current format, so that fuzzing starts from an input that
// reaches the block decoder. VO_BENCH_WRITE_FUZZ_SEEDS=1 rewrites it.
TEST(NuScenesLoader, FuzzSeedIsAValidIndex) {
  namespace ni = nuscenes_index;
  const fs::path seed = fs::path(VO_BENCH_FUZZ_CORPUS) / "nuscenes_index_fuzzer" / "generated.bin";
  if (const char* write = std::getenv("VO_BENCH_WRITE_FUZZ_SEEDS"); write != nullptr && std::string(write) == "1") {
    const Generated g = WriteDataset("nusc_seed");
    const fs::path cache = testing::MakeTempDir("nusc_seed_cache");
    const NuScenesLoader loader(g.root, CacheIn(cache));
    fs::create_directories(seed.parent_path());
    fs::copy_file(loader.index_path(), seed, fs::copy_options::overwrite_existing);
  }
  ASSERT_TRUE(fs::is_regular_file(seed)) << seed << " is missing: VO_BENCH_WRITE_FUZZ_SEEDS=1";
  const ni::Directory directory = ni::ReadDirectory(seed);
  EXPECT_EQ(directory.scenes.size(), 2u);
  std::size_t frames = 0;
  for (const ni::Block& block : directory.blocks) {
    const ni::DecodedBlock decoded =
        ni::DecodeFrames(ni::ReadBlock(seed, block), block.frames, directory.calibs.size(), seed.string());
    frames += decoded.frames.size();
  }
  EXPECT_EQ(frames, 10u);  // 5 + 2 + 3 camera frames, 2 lidar rows are not indexed
}

// index_beside_data=true writes the index into the tables folder, or, when
// that fails, into the user's cache folder.
TEST(NuScenesLoader, IndexBesideDataFallsBackToUserCache) {
  const LoaderOptions beside = {{"index_beside_data", "true"}};
  {
    const Generated writable = WriteDataset("nusc_beside");
    EXPECT_EQ(NuScenesLoader(writable.root, beside).index_path(), writable.tables / ".vo_bench_index.bin");
    // Without the option the index found there is read, and nothing new is written.
    NuScenesLoader plain(writable.root, {});
    EXPECT_EQ(plain.index_origin(), NuScenesLoader::IndexOrigin::kCache);
    EXPECT_EQ(plain.index_path(), writable.tables / ".vo_bench_index.bin");
  }
  const Generated g = WriteDataset("nusc_xdg");
  // The index cannot be written in place (a directory holds its name), as
  // when the data folder is read-only (chmod does not stop root, so this test
  // blocks the name instead).
  fs::create_directories(g.tables / ".vo_bench_index.bin");
  const fs::path xdg = testing::MakeTempDir("nusc_xdg_home");
  const char* old = std::getenv("XDG_CACHE_HOME");
  const std::string saved = old != nullptr ? old : "";
  setenv("XDG_CACHE_HOME", xdg.c_str(), 1);
  {
    NuScenesLoader first(g.root, beside);
    EXPECT_EQ(first.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);
    EXPECT_EQ(first.index_path().parent_path(), xdg / "vo-bench");
    EXPECT_THAT(first.index_path().filename().string(), ::testing::StartsWith("nuscenes-v1.0-mini-"));
    EXPECT_THAT(first.index_note(), HasSubstr(".vo_bench_index.bin: is a directory; expected a file name to write"));
    NuScenesLoader second(g.root, beside);
    EXPECT_EQ(second.index_origin(), NuScenesLoader::IndexOrigin::kCache);
    EXPECT_EQ(second.index_path(), first.index_path());
    EXPECT_EQ(second.LoadSequence("scene-0002").frames.size(), 3u);
  }
  // Nowhere to write: the index stays in memory and everything still works.
  fs::remove_all(xdg / "vo-bench");
  WriteAll(xdg / "vo-bench", "a file where the cache folder should be");
  {
    NuScenesLoader memory(g.root, beside);
    EXPECT_EQ(memory.index_origin(), NuScenesLoader::IndexOrigin::kBuilt);
    EXPECT_TRUE(memory.index_path().empty());
    EXPECT_EQ(memory.LoadSequence("scene-0001").frames.size(), 5u);
  }
  if (old != nullptr) {
    setenv("XDG_CACHE_HOME", saved.c_str(), 1);
  } else {
    unsetenv("XDG_CACHE_HOME");
  }
}

TEST(NuScenesLoader, CorruptIndexIsRebuiltOrRejectedNeverTrusted) {
  namespace ni = nuscenes_index;
  const Generated g = WriteDataset("nusc_corrupt");
  const LoaderOptions beside = {{"index_beside_data", "true"}};
  const fs::path index = NuScenesLoader(g.root, beside).index_path();
  ASSERT_EQ(index, g.tables / ".vo_bench_index.bin");
  const std::string good = ReadAll(index);
  const auto u64_at = [](const std::string& bytes, std::size_t offset) {
    std::uint64_t v;
    std::memcpy(&v, bytes.data() + offset, 8);
    return v;
  };
  const std::size_t dir_offset = static_cast<std::size_t>(u64_at(good, 24));
  const std::size_t dir_size = static_cast<std::size_t>(u64_at(good, 32));
  ASSERT_EQ(dir_offset + dir_size, good.size());
  // Patches a u32 of the directory and fixes the checksum, so that only the
  // bounds checks stand between the count and an allocation.
  const auto patched = [&](std::size_t dir_field_offset, std::uint32_t value) {
    std::string bytes = good;
    std::memcpy(bytes.data() + dir_offset + dir_field_offset, &value, 4);
    const std::uint64_t checksum = ni::Checksum(bytes.data() + dir_offset, dir_size);
    std::memcpy(bytes.data() + 40, &checksum, 8);
    return bytes;
  };
  const auto expect_rebuilt = [&](const std::string& bytes, const std::string& why) {
    WriteAll(index, bytes);
    try {
      ni::ReadDirectory(index);
      ADD_FAILURE() << "accepted: " << why;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(index.string())) << why;
      EXPECT_THAT(e.what(), HasSubstr(why));
    }
    NuScenesLoader loader(g.root, beside);
    EXPECT_EQ(loader.index_origin(), NuScenesLoader::IndexOrigin::kBuilt) << why;
    EXPECT_EQ(loader.LoadSequence("scene-0001").frames.size(), 5u);
    NuScenesLoader again(g.root, beside);
    EXPECT_EQ(again.index_origin(), NuScenesLoader::IndexOrigin::kCache) << why;
  };
  expect_rebuilt(patched(12, 0xFFFFFFFFu), "need at least");  // scene count 4 billion
  expect_rebuilt(patched(0, 0x7FFFFFFFu), "need at least");   // source count
  expect_rebuilt(good.substr(0, good.size() - 3), "consistent sizes");  // truncated
  expect_rebuilt(good.substr(0, 20), "header");
  std::string flipped = good;
  flipped[dir_offset + dir_size / 2] ^= 0x5A;
  expect_rebuilt(flipped, "checksum mismatch");
  std::string magic = good;
  magic[0] = 'X';
  expect_rebuilt(magic, "bad magic");

  // A block's frame count far beyond its bytes (checksum fixed): rejected.
  const ni::Directory directory = ni::ReadDirectory(index);
  ASSERT_FALSE(directory.blocks.empty());
  const std::string rebuilt = ReadAll(index);
  std::size_t blocks_at = rebuilt.size() - directory.blocks.size() * 40;  // blocks are the directory's tail
  std::string huge_frames = rebuilt;
  const std::uint32_t huge = 0xFFFFFFF0u;
  std::memcpy(huge_frames.data() + blocks_at + 8, &huge, 4);
  const std::uint64_t d_off = u64_at(rebuilt, 24), d_size = u64_at(rebuilt, 32);
  const std::uint64_t checksum = ni::Checksum(huge_frames.data() + d_off, d_size);
  std::memcpy(huge_frames.data() + 40, &checksum, 8);
  WriteAll(index, huge_frames);
  EXPECT_THROW(ni::ReadDirectory(index), InputError);
  EXPECT_EQ(NuScenesLoader(g.root, beside).index_origin(), NuScenesLoader::IndexOrigin::kBuilt);

  // A flipped byte inside a frame block: the directory is intact, the block is refused.
  std::string block_flip = ReadAll(index);
  const ni::Directory d2 = ni::ReadDirectory(index);
  block_flip[d2.blocks[0].offset + 9] ^= 0x01;
  WriteAll(index, block_flip);
  NuScenesLoader loader(g.root, beside);
  EXPECT_EQ(loader.index_origin(), NuScenesLoader::IndexOrigin::kCache);
  try {
    // d2.blocks[0] is scene-0001 CAM_BACK; open that channel.
    NuScenesLoader back(g.root, {{"camera", "CAM_BACK"}, {"index_beside_data", "true"}});
    back.LoadSequence("scene-0001");
    ADD_FAILURE() << "a corrupted block was trusted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("checksum mismatch"));
  }
  // Frame decoding refuses a count the bytes cannot hold, before allocating.
  EXPECT_THROW(ni::DecodeFrames(std::string(100, '\0'), 1000000000, 1, "block"), InputError);
}

TEST(NuScenesLoader, HostileFilenameIsRefused) {
  const Generated g = WriteDataset("nusc_hostile", /*hostile=*/true);
  NuScenesLoader loader(g.root, {});
  try {
    loader.LoadSequence("scene-0001");
    ADD_FAILURE() << "../../etc/passwd was accepted";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("sample_data.json"));
    EXPECT_THAT(e.what(), HasSubstr("token " + g.hostile_token));
    EXPECT_THAT(e.what(), HasSubstr("field 'filename'"));
    EXPECT_THAT(e.what(), HasSubstr("outside the dataset root"));
  }
  EXPECT_EQ(loader.LoadSequence("scene-0002").frames.size(), 3u);  // costs that sequence only
}

TEST(NuScenesLoader, BrokenTablesNameFileTableAndField) {
  const auto error_of = [](const Generated& g) {
    try {
      NuScenesLoader loader(g.root, {});
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  {
    // Truncated sample_data.json.
    const Generated g = WriteDataset("nusc_trunc");
    const std::string text = ReadAll(g.tables / "sample_data.json");
    WriteAll(g.tables / "sample_data.json", text.substr(0, text.size() / 2));
    const std::string error = error_of(g);
    EXPECT_THAT(error, HasSubstr((g.tables / "sample_data.json").string()));
    EXPECT_THAT(error, HasSubstr("truncated"));
  }
  {
    // Truncated right before the closing bracket.
    const Generated g = WriteDataset("nusc_trunc2");
    const std::string text = ReadAll(g.tables / "ego_pose.json");
    WriteAll(g.tables / "ego_pose.json", text.substr(0, text.rfind(']')));
    const std::string error = error_of(g);
    EXPECT_THAT(error, HasSubstr("ego_pose.json"));
    EXPECT_THAT(error, HasSubstr("truncated"));
  }
  {
    // sample_data without the filename column.
    const Generated g = WriteDataset("nusc_nofile");
    json rows = json::parse(ReadAll(g.tables / "sample_data.json"));
    for (json& row : rows) row.erase("filename");
    WriteAll(g.tables / "sample_data.json", rows.dump(0));
    const std::string error = error_of(g);
    EXPECT_THAT(error, HasSubstr("sample_data.json:"));
    EXPECT_THAT(error, HasSubstr("table sample_data"));
    EXPECT_THAT(error, HasSubstr("missing field 'filename'"));
  }
  {
    // ego_pose without rotation.
    const Generated g = WriteDataset("nusc_norot");
    json rows = json::parse(ReadAll(g.tables / "ego_pose.json"));
    rows[3].erase("rotation");
    WriteAll(g.tables / "ego_pose.json", rows.dump(0));
    const std::string error = error_of(g);
    EXPECT_THAT(error, HasSubstr("ego_pose.json"));
    EXPECT_THAT(error, HasSubstr("row 3"));
    EXPECT_THAT(error, HasSubstr("missing field 'rotation'"));
  }
  {
    // A camera row whose ego pose is missing.
    const Generated g = WriteDataset("nusc_noego");
    json rows = json::parse(ReadAll(g.tables / "ego_pose.json"));
    rows.erase(rows.begin() + 1);
    WriteAll(g.tables / "ego_pose.json", rows.dump(0));
    const std::string error = error_of(g);
    EXPECT_THAT(error, HasSubstr("token " + Tok(100)));
    EXPECT_THAT(error, HasSubstr("'ego_pose_token'"));
  }
  {
    // A non-unit quaternion.
    const Generated g = WriteDataset("nusc_badq");
    json rows = json::parse(ReadAll(g.tables / "calibrated_sensor.json"));
    rows[0]["rotation"] = {0.0, 0.0, 0.0, 0.0};
    WriteAll(g.tables / "calibrated_sensor.json", rows.dump(0));
    const std::string error = error_of(g);
    EXPECT_THAT(error, HasSubstr("calibrated_sensor.json"));
    EXPECT_THAT(error, HasSubstr("'rotation'"));
  }
  {
    // A missing table.
    const Generated g = WriteDataset("nusc_notable");
    fs::remove(g.tables / "log.json");
    EXPECT_FALSE(DetectNuScenes(g.root));
    EXPECT_THAT(error_of(g), HasSubstr("no nuScenes tables"));
  }
}

}  // namespace
}  // namespace vo
