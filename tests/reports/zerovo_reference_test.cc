#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::RunVoBench;

using testing::Quoted;

// ZeroVO paper, Table 1 (t_err, r_err, ATE, s_err), as printed.
const std::map<std::string, std::map<std::string, std::array<double, 4>>> kTable1 = {
    {"ZeroVO",
     {{"kitti", {7.69, 2.72, 105.07, 0.07}},
      {"nuscenes", {10.98, 4.48, 6.79, 0.14}},
      {"argoverse2", {6.83, 3.13, 4.10, 0.11}},
      {"gta", {14.74, 10.63, 8.55, 0.17}}}},
    {"ZeroVO+",
     {{"kitti", {6.81, 2.69, 104.69, 0.06}},
      {"nuscenes", {9.74, 4.37, 6.03, 0.12}},
      {"argoverse2", {4.64, 2.83, 3.05, 0.09}},
      {"gta", {13.42, 7.99, 8.24, 0.17}}}}};

// The two cells the fixtures README names: the paper printed another run.
bool KnownDifference(const std::string& method, const std::string& dataset, int metric) {
  return (method == "ZeroVO+" && dataset == "kitti" && metric == 2) ||
         (method == "ZeroVO" && dataset == "nuscenes" && metric == 3);
}

class ZerovoReference : public ::testing::Test {
 protected:
  void SetUp() override {
    if (testing::FixturesDir().empty()) GTEST_SKIP() << "../shared/fixtures is absent: skipping the real-data check";
    db_ = testing::MakeTempDir("zerovo_ref") / "zerovo.db";
    const fs::path results = testing::FixturesDir() / "zerovo_results";
    for (const char* method : {"ZeroVO", "ZeroVO+"}) {
      const testing::CommandResult r = RunVoBench("import zerovo " + Quoted(results / method) + " --method '" +
                                                  method + "' --db " + Quoted(db_));
      ASSERT_EQ(r.exit_code, 0) << r.output;
    }
  }
  fs::path db_;
};

TEST_F(ZerovoReference, ImportedAveragesReproduceTable1) {
  const testing::CommandResult r = RunVoBench("report --db " + Quoted(db_) + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j["leaderboard"].size(), 8u);
  std::size_t checked = 0;
  for (const auto& row : j["leaderboard"]) {
    const std::string method = row["method"], dataset = row["dataset"];
    const auto& printed = kTable1.at(method).at(dataset);
    const char* keys[] = {"t_err", "r_err", "ate", "s_err"};
    for (int m = 0; m < 4; ++m) {
      const double v = row[keys[m]].get<double>();
      const double tolerance = KnownDifference(method, dataset, m) ? 0.2 : 0.03;
      EXPECT_NEAR(v, printed[static_cast<std::size_t>(m)], tolerance) << method << " " << dataset << " " << keys[m];
      ++checked;
    }
    EXPECT_FALSE(row["privileged"].get<bool>());
  }
  EXPECT_EQ(checked, 32u);
  // The exclusions of the zerovo protocol (docs/design METRICS.md).
  for (const auto& row : j["leaderboard"]) {
    if (row["dataset"] == "nuscenes") {
      EXPECT_EQ(row["sequences"], 667);
      EXPECT_EQ(row["sequences_with_segments"], 358);
    }
    if (row["dataset"] == "gta") {
      EXPECT_EQ(row["sequences"], 922);
      EXPECT_EQ(row["sequences_with_segments"], 157);
    }
    if (row["dataset"] == "argoverse2") {
      EXPECT_EQ(row["sequences"], 958);
    }
    if (row["dataset"] == "kitti") {
      EXPECT_EQ(row["sequences"], 11);
    }
  }
}

TEST_F(ZerovoReference, MarkdownPrintsTheTwoDecimalTable) {
  const testing::CommandResult r = RunVoBench("report --db " + Quoted(db_) + " --format md");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Column groups in the paper's order, then the file averages to two decimals.
  EXPECT_THAT(r.output, HasSubstr("| Method | KITTI t\\_err \\[%\\] |"));
  EXPECT_THAT(r.output, HasSubstr("| ZeroVO | 7.68 | 2.72 | 105.05 | 0.07 | 10.98 | 4.48 | 6.79 | 0.13 | 6.82 | 3.13 "
                                  "| 4.10 | 0.12 | 14.77 | 10.64 | 8.53 | **0.17** |"));
  EXPECT_THAT(r.output, HasSubstr("| ZeroVO+ | **6.82** | **2.69** | **104.85** | **0.06** | **9.74** | **4.38** | "
                                  "**6.03** | **0.12** | **4.64** | **2.84** | **3.05** | **0.09** | **13.42** | "
                                  "**7.99** | **8.23** | **0.17** |"));  // 0.17 as printed: both bold (issue 11)
  // Every printed cell against the paper: within 0.03 (+ 0.005 of rounding)
  // but the two named cells.
  for (const auto& [method, datasets] : kTable1) {
    const std::string head = "| " + method + " |";
    const std::size_t at = r.output.find(head);
    ASSERT_NE(at, std::string::npos);
    std::string line = r.output.substr(at + head.size(), r.output.find('\n', at) - at - head.size());
    std::vector<double> cells;
    for (std::size_t p = 0; p < line.size();) {
      const std::size_t bar = line.find('|', p);
      std::string cell = line.substr(p, bar - p);
      cell.erase(std::remove(cell.begin(), cell.end(), '*'), cell.end());
      cells.push_back(std::strtod(cell.c_str(), nullptr));
      if (bar == std::string::npos) break;
      p = bar + 1;
    }
    ASSERT_GE(cells.size(), 16u) << line;
    const char* order[] = {"kitti", "nuscenes", "argoverse2", "gta"};
    for (int d = 0; d < 4; ++d) {
      for (int m = 0; m < 4; ++m) {
        const double printed = datasets.at(order[d])[static_cast<std::size_t>(m)];
        const double shown = cells[static_cast<std::size_t>(d * 4 + m)];
        const double tolerance = KnownDifference(method, order[d], m) ? 0.2 : 0.035;
        EXPECT_NEAR(shown, printed, tolerance) << method << " " << order[d] << " metric " << m;
      }
    }
  }
}

TEST_F(ZerovoReference, KittiProtocolSaysWhyImportedRunsHaveNoPooledMean) {
  const testing::CommandResult r = RunVoBench("report --db " + Quoted(db_) + " --protocol kitti --format md");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("| ZeroVO | n/a | n/a | 105.05 | 0.07 |"));
  EXPECT_THAT(r.output, HasSubstr("pools per-segment errors"));
  EXPECT_THAT(r.output, HasSubstr("protocol kitti/v1"));
}

}  // namespace
}  // namespace vo
