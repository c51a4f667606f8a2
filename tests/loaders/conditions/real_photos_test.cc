// The per-frame measures on the 16 real driving photographs of
// ../shared/fixtures/conditions (ACDC, DENSE, RobotCar, CULane, RADIATE),
// against the labels and provenance of its labels.csv. Every labelled image
// of a tag counts; "unknown" labels are left out. The confusion matrices are
// printed (docs/conditions.md quotes them).

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "loaders/conditions/frame_measures.h"
#include "loaders/conditions/image_input.h"
#include "tests/support/fixtures.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

// One CSV record: fields separated by ',', a field in double quotes may hold
// commas and "" for a quote.
std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

struct Photo {
  std::string file, time_of_day, weather, glare, lens;
  FrameDecisions decisions;
  std::string Tag(std::string_view key) const {
    for (const TagDecision& t : decisions.tags) {
      if (t.key == key) return std::string(t.value);
    }
    return "-";
  }
};

std::vector<Photo> TagPhotos() {
  const fs::path dir = testing::FixturesDir() / "conditions";
  std::ifstream in(dir / "labels.csv");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> header = CsvFields(line);
  std::map<std::string, std::size_t> column;
  for (std::size_t i = 0; i < header.size(); ++i) column[header[i]] = i;
  std::vector<Photo> photos;
  FrameDecoder decoder;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> f = CsvFields(line);
    Photo p{f.at(column.at("file")), f.at(column.at("time_of_day")), f.at(column.at("weather")),
            f.at(column.at("glare")), f.at(column.at("lens")), {}};
    Frame frame;
    frame.image_path = (dir / "images" / p.file).string();
    p.decisions = DecideFrame(MeasureFrame(PrepareAnalysisFrame(decoder.Read(frame).bgr)));
    photos.push_back(std::move(p));
  }
  return photos;
}

// label -> measured -> count; prints it and returns the accuracy.
double Confusion(const std::string& title, const std::vector<std::pair<std::string, std::string>>& pairs) {
  std::map<std::string, std::map<std::string, int>> table;
  int right = 0;
  for (const auto& [label, measured] : pairs) {
    ++table[label][measured];
    right += label == measured ? 1 : 0;
  }
  std::cout << title << " (label -> measured), " << pairs.size() << " labelled photos:\n";
  for (const auto& [label, row] : table) {
    std::cout << "  " << label << ":";
    for (const auto& [measured, n] : row) std::cout << " " << measured << " " << n;
    std::cout << "\n";
  }
  const double accuracy = pairs.empty() ? 0.0 : static_cast<double>(right) / static_cast<double>(pairs.size());
  std::cout << "  accuracy " << accuracy << "\n";
  return accuracy;
}

class RealPhotos : public ::testing::Test {
 protected:
  void SetUp() override {
    VO_SKIP_WITHOUT_FIXTURES();
    if (!fs::is_regular_file(testing::FixturesDir() / "conditions" / "labels.csv")) {
      GTEST_SKIP() << "../shared/fixtures/conditions/labels.csv is absent: skipping the real-photo check";
    }
    photos_ = TagPhotos();
    ASSERT_EQ(photos_.size(), 16u);
  }
  std::vector<Photo> photos_;
};

TEST_F(RealPhotos, NightAndDayFromLuminance) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const Photo& p : photos_) {
    if (p.time_of_day == "day" || p.time_of_day == "night") pairs.emplace_back(p.time_of_day, p.Tag(kTimeOfDayKey));
  }
  ASSERT_GE(std::count_if(pairs.begin(), pairs.end(), [](const auto& x) { return x.first == "night"; }), 1);
  EXPECT_GE(Confusion("time_of_day", pairs), 0.95);
}

TEST_F(RealPhotos, FogFromContrastAndDarkChannel) {
  // weather fog -> visibility fog; rain, snow and clear -> visibility clear.
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const Photo& p : photos_) {
    if (p.weather == "unknown") continue;
    pairs.emplace_back(p.weather == "fog" ? "fog" : "clear", p.Tag(kVisibilityKey));
  }
  ASSERT_GE(std::count_if(pairs.begin(), pairs.end(), [](const auto& x) { return x.first == "fog"; }), 1);
  EXPECT_GE(Confusion("visibility", pairs), 0.8);
}

TEST_F(RealPhotos, GlareFromClippedBlobs) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const Photo& p : photos_) {
    if (p.glare == "yes" || p.glare == "no") pairs.emplace_back(p.glare, p.Tag(kGlareKey));
  }
  ASSERT_GE(std::count_if(pairs.begin(), pairs.end(), [](const auto& x) { return x.first == "yes"; }), 1);
  EXPECT_GE(Confusion("glare", pairs), 0.8);
}

// kClearContrast is this median (docs/conditions.md): clear-weather frames
// from a dataset outside the test photographs.
TEST(ClearWeatherReference, IsTheMedianContrastOfKitti06) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path dir = testing::FixturesDir() / "kitti" / "seq06_first51" / "image_l";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  std::vector<double> contrast;
  FrameDecoder decoder;
  for (const auto& entry : fs::directory_iterator(dir)) {
    Frame frame;
    frame.image_path = entry.path().string();
    contrast.push_back(MeasureFrame(PrepareAnalysisFrame(decoder.Read(frame).bgr)).contrast);
  }
  ASSERT_EQ(contrast.size(), 51u);
  std::nth_element(contrast.begin(), contrast.begin() + 25, contrast.end());
  EXPECT_NEAR(contrast[25], kClearContrast, 0.005);
}

TEST_F(RealPhotos, EveryPhotoPrintedWithItsMeasures) {
  // The per-photo table of docs/conditions.md; asserts that every measure a
  // tag rests on is finite on real photos (edge blur may be n/a only on a
  // frame without edges, which none of these is).
  for (const Photo& p : photos_) {
    std::cout << p.file << ":";
    for (const TagDecision& t : p.decisions.tags) std::cout << " " << t.key << "=" << t.value;
    std::cout << " |";
    for (const MeasureReport& m : p.decisions.measures) {
      std::cout << " " << m.name << "=" << m.value;
      EXPECT_TRUE(std::isfinite(m.value)) << p.file << " " << m.name;
    }
    std::cout << "\n";
    EXPECT_EQ(p.decisions.tags.size(), 4u) << p.file;  // time_of_day, glare, visibility, motion_blur
  }
}

}  // namespace
}  // namespace vo::conditions
