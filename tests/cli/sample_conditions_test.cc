// The condition breakdown the README's demo prints, checked on clips of the
// built-in sample: `classical-metric` (metric scale from the camera height,
// no ground truth) does better on the clear day clip than at night, in fog
// and with raindrops on the lens, on every headline metric, and t_err and
// r_err are defined on every clip (25 s clips: 100 m segments exist).
//
// The clips are those of the default sample (`vo-bench synth` defaults:
// 250 frames at 10 Hz, 640x384, seed 1): a clip's frames depend only on the
// seed, its condition and its index, so rendering four conditions gives
// exactly the sample's clips of them, and clip 0 of every on-road condition
// drives the same route, so the comparison is on paired drives.
//
// One test, one process, each clip rendered and run once: rendering 1,000
// frames and running the pipeline over them is most of its cost, 150 CPU-s
// (302 s wall at load average 7 to 9 on the 2 cores, 2026-12-16).
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "benchmark/results_store.h"
#include "metrics/scores.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::Quoted;
using testing::RunVoBench;

// metric -> condition value -> the method's cell, from `vo-bench report --format json`.
std::map<std::string, double> ConditionCells(const fs::path& db, const std::string& metric,
                                             const std::string& method) {
  const testing::CommandResult r =
      RunVoBench("report --db " + Quoted(db) + " --by condition --metric " + metric + " --format json");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json doc = nlohmann::json::parse(r.output, nullptr, false);
  std::map<std::string, double> cells;
  if (doc.is_discarded()) {
    ADD_FAILURE() << "not JSON: " << r.output;
    return cells;
  }
  for (const nlohmann::json& table : doc.at("conditions")) {
    if (table.at("metric") != metric) continue;
    for (const nlohmann::json& row : table.at("rows")) {
      if (row.at("method") != method) continue;
      for (const nlohmann::json& cell : row.at("cells")) {
        if (!cell.at(metric).is_null()) cells[cell.at("value").get<std::string>()] = cell.at(metric).get<double>();
      }
    }
  }
  return cells;
}

TEST(SampleConditions, ClassicalMetricDoesBestOnTheDayClipOnEveryMetric) {
  const fs::path dir = testing::MakeTempDir("sample_conditions");
  const fs::path sample = dir / "sample", db = dir / "r.db";
  const testing::CommandResult synth =
      RunVoBench("synth --out " + Quoted(sample) + " --clips 1 --conditions day,night,fog,lens_raindrops --jobs 2");
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  const testing::CommandResult run =
      RunVoBench("run --dataset " + Quoted(sample) + " --method classical-metric --jobs 2 --db " + Quoted(db));
  std::cout << run.output;
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("4 scored, 0 failed"));
  EXPECT_THAT(run.output, HasSubstr("alignment none;"));  // metric: nothing taken from GT

  {
    ResultsStore store(db);
    const std::vector<SequenceRecord> records = store.Sequences(store.Runs().at(0).id);
    ASSERT_EQ(records.size(), 4u);
    for (const SequenceRecord& r : records) {
      EXPECT_EQ(r.frames, 250u) << r.sequence_id;
      for (const MetricDefinition* m : HeadlineMetrics()) {
        EXPECT_TRUE((r.scores.*(m->field)).has_value()) << r.sequence_id << " " << m->name;
      }
    }
  }
  for (const MetricDefinition* m : HeadlineMetrics()) {
    const std::string metric(m->name);
    const std::map<std::string, double> cells = ConditionCells(db, metric, "classical-metric");
    std::cout << metric << ":";
    for (const auto& [condition, value] : cells) std::cout << " " << condition << " " << value;
    std::cout << "\n";
    ASSERT_TRUE(cells.count("day")) << m->name;
    for (const char* worse : {"night", "fog", "lens raindrops"}) {
      ASSERT_TRUE(cells.count(worse)) << m->name << " " << worse;
      EXPECT_LT(cells.at("day"), cells.at(worse)) << m->name << ": day against " << worse;
    }
  }
}

}  // namespace
}  // namespace vo
