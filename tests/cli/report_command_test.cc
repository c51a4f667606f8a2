#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "benchmark/results_store.h"
#include "tests/cli/cli_runner.h"
#include "tests/reports/demo_store.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing::RunVoBench;

using testing::Quoted;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(ImportCommand, CsvAndJsonLayoutsBecomeImportedRuns) {
  const fs::path dir = testing::MakeTempDir("import_cli");
  std::ofstream(dir / "r.csv") << "method,dataset,sequence,t_err,r_err,ate,s_err,tag.weather\n"
                                  "XVO,nuscenes,scene-1,12.5,5.1,8.3,0.16,rain\n"
                                  "XVO,nuscenes,\"scene,2\",,,4.0,0.1,clear\n";
  std::ofstream(dir / "r.json") << R"([{"sequence": "00", "t_err": 16.8, "r_err": 3.8, "ate": 168.4, "s_err": 0.17},
                                      {"sequence": "01", "t_err": null, "r_err": null, "ate": 2.5, "s_err": 0.0,
                                       "alignment": "per-frame-scale"}])";
  const fs::path db = dir / "r.db";
  testing::CommandResult r = RunVoBench("import csv " + Quoted(dir / "r.csv") + " --method XVO --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 sequences imported"));
  r = RunVoBench("import json " + Quoted(dir / "r.json") + " --method DPVO --dataset kitti --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ResultsStore store(db);
  const std::vector<RunRecord> runs = store.Runs();
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].method_kind, "imported");
  EXPECT_EQ(runs[0].status, "finished");
  const std::vector<SequenceRecord> seqs = store.Sequences(runs[0].id);
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[0].sequence_id, "scene,2");  // ordered by id
  EXPECT_FALSE(seqs[0].scores.t_err.has_value());
  EXPECT_EQ(seqs[1].tags["weather"], "rain");
  const std::vector<SequenceRecord> dpvo = store.Sequences(runs[1].id);
  EXPECT_TRUE(dpvo[1].privileged);
  // Report: DPVO is privileged (one sequence used per-frame scale), listed below.
  r = RunVoBench("report --db " + Quoted(db) + " --format md --by weather");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("| *DPVO* † |"));
  EXPECT_THAT(r.output, HasSubstr("DPVO used ground truth in its alignment"));
  EXPECT_THAT(r.output, HasSubstr("rain (1)"));
}

TEST(ImportCommand, BadInputNamesFileLineAndExpectation) {
  const fs::path dir = testing::MakeTempDir("import_bad");
  const fs::path db = dir / "r.db";
  std::ofstream(dir / "a.csv") << "sequence,t_err,r_err,ate,s_err\n00,1,2,3,0.1\n01,1,x,3,0.1\n";
  testing::CommandResult r = RunVoBench("import csv " + Quoted(dir / "a.csv") + " --method M --dataset kitti --db " + Quoted(db));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.output, HasSubstr("a.csv:3: column r_err: 'x' is not a number"));
  std::ofstream(dir / "b.csv") << "sequence,t_err,ate,s_err\n00,1,3,0.1\n";
  r = RunVoBench("import csv " + Quoted(dir / "b.csv") + " --method M --dataset kitti --db " + Quoted(db));
  EXPECT_THAT(r.output, HasSubstr("b.csv:1: no 'r_err' column; expected a header"));
  std::ofstream(dir / "c.csv") << "sequence,t_err,r_err,ate,s_err\n00,1,2,3\n";
  r = RunVoBench("import csv " + Quoted(dir / "c.csv") + " --method M --dataset kitti --db " + Quoted(db));
  EXPECT_THAT(r.output, HasSubstr("c.csv:2: 4 fields; expected 5"));
  std::ofstream(dir / "d.json") << R"([{"sequence": "00", "t_err": "1", "r_err": 2, "ate": 3, "s_err": 0}])";
  r = RunVoBench("import json " + Quoted(dir / "d.json") + " --method M --dataset kitti --db " + Quoted(db));
  EXPECT_THAT(r.output, HasSubstr("d.json: [0].t_err: \"1\"; expected a number or null"));
  std::ofstream(dir / "KITTI.json") << R"({"000": {"00": [1, 2, 3]}})";
  r = RunVoBench("import zerovo " + Quoted(dir / "KITTI.json") + " --method M --db " + Quoted(db));
  EXPECT_THAT(r.output, HasSubstr("KITTI.json: \"000\".\"00\": [1,2,3]; expected [t_err %, r_err deg/100m, ATE m, s_err]"));
  std::ofstream(dir / "e.csv") << "method,sequence,t_err,r_err,ate,s_err\nOther,00,1,2,3,0.1\n";
  r = RunVoBench("import csv " + Quoted(dir / "e.csv") + " --method M --dataset kitti --db " + Quoted(db));
  EXPECT_THAT(r.output, HasSubstr("e.csv:2: method 'Other' differs from --method M"));
  std::ofstream(dir / "f.csv") << "sequence,t_err,r_err,ate,s_err,alignment\n00,1,2,3,0.1,sim3\n01,1,2,3,0.1,se3\n";
  r = RunVoBench("import csv " + Quoted(dir / "f.csv") + " --method M --dataset kitti --db " + Quoted(db));
  EXPECT_THAT(r.output, HasSubstr("dataset kitti mixes alignments (se3, sim3); expected one alignment per dataset"));
  EXPECT_FALSE(fs::exists(db));  // nothing stored from bad input
}

TEST(ReportCommand, WritesEveryFormatAndRejectsUnknownNames) {
  const fs::path dir = testing::MakeTempDir("report_cli");
  const fs::path db = dir / "demo.db";
  testing::BuildDemoStore(db);
  for (const char* format : {"md", "tex", "html", "csv", "json"}) {
    const fs::path out = dir / (std::string("report.") + format);
    const testing::CommandResult r =
        RunVoBench("report --db " + Quoted(db) + " --format " + format + " --by time_of_day,weather --out " + Quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_GT(fs::file_size(out), 500u) << format;
  }
  EXPECT_NO_THROW(nlohmann::json::parse(Slurp(dir / "report.json")));
  testing::CommandResult r = RunVoBench("report --db " + Quoted(db) + " --methods ZeroVO+,Nope");
  EXPECT_EQ(r.exit_code, 2);  // a usage error
  EXPECT_THAT(r.output, HasSubstr("--methods Nope: no run of that name in the store; expected ZeroVO+, Classical or TartanVO"));
  r = RunVoBench("report --db " + Quoted(db) + " --metric speed");
  EXPECT_THAT(r.output, HasSubstr("--metric speed: expected t_err, r_err, ate or s_err"));
  r = RunVoBench("report --db " + Quoted(dir / "absent.db"));
  EXPECT_THAT(r.output, HasSubstr("no such results store"));
  r = RunVoBench("report --db " + Quoted(db) + " --datasets nuscenes --methods TartanVO,ZeroVO+ --sequences");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, Not(HasSubstr("KITTI")));
  EXPECT_LT(r.output.find("| ZeroVO+ |"), r.output.find("| *TartanVO* † |"));
  EXPECT_THAT(r.output, HasSubstr("### nuScenes: ZeroVO+ per sequence"));
}

TEST(ReportCommand, MeasuredRunsReportUnderBothProtocolsFromStoredSegments) {
  const fs::path root = testing::MakeGeneratedKittiDataset("report_run_kitti", {1300, 1200}, 5);
  const fs::path dir = testing::MakeTempDir("report_run");
  const fs::path db = dir / "r.db";
  testing::CommandResult r = RunVoBench("run --dataset " + Quoted(root) + " --method oracle --db " + Quoted(db));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunVoBench("report --db " + Quoted(db) + " --protocol kitti --format json --sequences");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json kitti = nlohmann::json::parse(r.output);
  ASSERT_EQ(kitti["leaderboard"].size(), 1u);
  const nlohmann::json& row = kitti["leaderboard"][0];
  EXPECT_EQ(row["method"], "oracle");
  EXPECT_EQ(row["dataset"], "kitti");
  EXPECT_EQ(row["sequences"], 2);
  ASSERT_TRUE(row["t_err"].is_number()) << r.output;
  // The pooled mean, recomputed here from the stored segments.
  ResultsStore store(db);
  const std::int64_t run = store.Runs().front().id;
  double t = 0;
  std::size_t n = 0;
  for (const auto& [id, segments] : store.SegmentsOfRun(run)) {
    for (const SegmentError& e : segments) t += e.t_err, ++n;
  }
  ASSERT_GT(n, 0u);
  EXPECT_NEAR(row["t_err"].get<double>(), 100.0 * t / static_cast<double>(n), 1e-9);
  r = RunVoBench("report --db " + Quoted(db) + " --format html --out " + Quoted(dir / "r.html"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string html = Slurp(dir / "r.html");
  EXPECT_THAT(html, HasSubstr("KITTI 00 (top-down, day)"));  // with the condition it stands for
  EXPECT_THAT(html, HasSubstr("KITTI: t_err per segment length"));
}

// Renders the HTML report in headless Chromium: the page must paint (a
// screenshot that is not blank) and the DOM must hold the tables and plots.
TEST(ReportCommand, HtmlRendersInHeadlessChromium) {
  const char* chromium = nullptr;
  for (const char* c : {"/usr/bin/chromium", "/usr/bin/chromium-browser"}) {
    if (fs::exists(c)) chromium = c;
  }
  if (chromium == nullptr) GTEST_SKIP() << "chromium is absent (apt-get install chromium): skipping the browser check";
  const fs::path dir = testing::MakeTempDir("report_chromium");
  const fs::path db = dir / "demo.db";
  testing::BuildDemoStore(db);
  const fs::path html = dir / "report.html";
  testing::CommandResult r = RunVoBench("report --db " + Quoted(db) + " --format html --by time_of_day,weather --out " + Quoted(html));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string flags = " --headless --no-sandbox --disable-gpu --disable-background-networking "
                            "--disable-component-update --disable-sync --no-first-run --user-data-dir=" +
                            Quoted(dir / "profile") + " ";
  const fs::path png = dir / "report.png";
  const std::string shot = std::string(chromium) + flags + "--screenshot=" + Quoted(png) +
                           " --window-size=1280,2000 " + Quoted("file://" + html.string()) + " > " +
                           Quoted(dir / "shot.log") + " 2>&1";
  ASSERT_EQ(std::system(shot.c_str()), 0) << Slurp(dir / "shot.log");
  const cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << "no screenshot: " << Slurp(dir / "shot.log");
  EXPECT_EQ(image.cols, 1280);
  cv::Scalar mean, stddev;
  cv::meanStdDev(image, mean, stddev);
  EXPECT_GT(stddev[0], 20.0) << "the screenshot looks blank";
  const std::string dump = std::string(chromium) + flags + "--dump-dom " + Quoted("file://" + html.string()) + " > " +
                           Quoted(dir / "dom.html") + " 2> " + Quoted(dir / "dom.log");
  ASSERT_EQ(std::system(dump.c_str()), 0) << Slurp(dir / "dom.log");
  const std::string dom = Slurp(dir / "dom.html");
  EXPECT_THAT(dom, HasSubstr("<table class=\"sortable leaderboard\">"));
  EXPECT_THAT(dom, HasSubstr("<svg class=\"plot\""));
  EXPECT_THAT(dom, HasSubstr("polyline"));
  EXPECT_THAT(dom, HasSubstr("Condition breakdown"));
  EXPECT_THAT(dom, HasSubstr("tracking lost at frame 212"));
  // VO_BENCH_KEEP_SCREENSHOT=FILE.png keeps the screenshot (and the page as FILE.png.html) to look at.
  if (const char* keep = std::getenv("VO_BENCH_KEEP_SCREENSHOT")) {
    fs::copy_file(png, keep, fs::copy_options::overwrite_existing);
    fs::copy_file(html, std::string(keep) + ".html", fs::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace vo
