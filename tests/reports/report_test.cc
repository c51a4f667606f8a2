#include <cstdlib>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "reports/condition_breakdown.h"
#include "benchmark/results_import.h"
#include "reports/leaderboard.h"
#include "reports/report.h"
#include "tests/reports/demo_store.h"
#include "tests/support/fixtures.h"
#include "util/number_format.h"

namespace vo::reports {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path DemoDb() {
  const fs::path db = testing::MakeTempDir("report_demo") / "demo.db";
  testing::BuildDemoStore(db);
  return db;
}

TEST(Leaderboard, ZerovoMeansFollowAggregateDatasetAndItsExclusions) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  const Leaderboard lb = BuildLeaderboard(store, {});
  ASSERT_EQ(lb.datasets, (std::vector<std::string>{"kitti", "nuscenes"}));
  ASSERT_EQ(lb.methods, (std::vector<std::string>{"ZeroVO+", "Classical", "TartanVO"}));
  const LeaderboardRow* row = lb.Find("ZeroVO+", "nuscenes");
  ASSERT_NE(row, nullptr);
  EXPECT_EQ(row->sequences, 5u);
  // Hand-computed from the stored per-sequence values.
  double t = 0, ate = 0;
  std::size_t nt = 0;
  for (const SequenceRow& s : row->per_sequence) {
    if (s.record.scores.t_err) t += *s.record.scores.t_err, ++nt;
    ate += *s.record.scores.ate;
  }
  EXPECT_EQ(nt, 4u);  // scene-0655 is shorter than 100 m
  EXPECT_EQ(row->sequences_with_segments, 4u);
  EXPECT_DOUBLE_EQ(*row->scores.t_err, t / 4);
  EXPECT_DOUBLE_EQ(*row->scores.ate, ate / 5);
  EXPECT_FALSE(row->privileged);
  EXPECT_TRUE(lb.Find("TartanVO", "kitti")->privileged);
  // The failed sequence is counted, not averaged.
  const LeaderboardRow* classical = lb.Find("Classical", "nuscenes");
  EXPECT_EQ(classical->failed, 1u);
  EXPECT_EQ(classical->sequences, 5u);
}

TEST(Leaderboard, KittiProtocolPoolsStoredSegments) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  LeaderboardOptions options;
  options.protocol = &KittiProtocol();
  const Leaderboard lb = BuildLeaderboard(store, options);
  const LeaderboardRow* row = lb.Find("ZeroVO+", "kitti");
  double t = 0;
  std::size_t n = 0;
  for (const SequenceRow& s : row->per_sequence) {
    for (const SegmentError& e : store.Segments(s.run_id, s.record.sequence_id)) t += e.t_err, ++n;
  }
  ASSERT_GT(n, 0u);
  EXPECT_NEAR(*row->scores.t_err, ToPercent(t / static_cast<double>(n)), 1e-12);
  const Leaderboard zerovo = BuildLeaderboard(store, {});
  EXPECT_NE(*row->scores.t_err, *zerovo.Find("ZeroVO+", "kitti")->scores.t_err);  // micro vs macro average
}

TEST(Leaderboard, KittiProtocolSaysNaForImportedRunsWithoutSegments) {
  const fs::path dir = testing::MakeTempDir("report_import_kitti");
  std::ofstream(dir / "r.csv") << "sequence,t_err,r_err,ate,s_err\n00,5,2,100,0.1\n01,,,3,0.2\n";
  ResultsStore store(dir / "r.db");
  StoreImported(store, ReadImportCsv(dir / "r.csv", {"Paper", "kitti"}), {"Paper", "kitti"}, "csv", "r.csv");
  LeaderboardOptions options;
  options.protocol = &KittiProtocol();
  const Leaderboard lb = BuildLeaderboard(store, options);
  const LeaderboardRow* row = lb.Find("Paper", "kitti");
  EXPECT_FALSE(row->scores.t_err.has_value());
  EXPECT_FALSE(row->scores.r_err.has_value());
  EXPECT_DOUBLE_EQ(*row->scores.ate, 51.5);
  ASSERT_EQ(row->notes.size(), 1u);
  EXPECT_THAT(row->notes[0], HasSubstr("pools per-segment errors"));
  ReportDocument doc;
  doc.leaderboard = lb;
  const std::string md = RenderMarkdown(doc);
  EXPECT_THAT(md, HasSubstr("| Paper | n/a | n/a | **51.50** | **0.15** |"));
  EXPECT_THAT(md, HasSubstr("imported results keep per-sequence values only"));
  // Under zerovo the same import has numbers.
  EXPECT_DOUBLE_EQ(*BuildLeaderboard(store, {}).Find("Paper", "kitti")->scores.t_err, 5.0);
}

TEST(ResultsStoreReads, SegmentsOfRunMatchesSegmentsPerSequence) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  const RunRecord run = store.Runs().front();
  const auto all = store.SegmentsOfRun(run.id);
  ASSERT_EQ(all.size(), 3u);
  for (const auto& [id, segments] : all) {
    const std::vector<SegmentError> one = store.Segments(run.id, id);
    ASSERT_EQ(one.size(), segments.size());
    ASSERT_FALSE(one.empty());
    EXPECT_EQ(one.back().t_err, segments.back().t_err);
    EXPECT_EQ(one.front().last, segments.front().last);
  }
  EXPECT_TRUE(store.SegmentsOfRun(9999).empty());
}

TEST(Report, EmptyStoreAndAbsentTagsSaySo) {
  const fs::path db = testing::MakeTempDir("report_empty") / "empty.db";
  ResultsStore store(db);
  ReportOptions options;
  options.by_tags = {"weather"};
  const ReportDocument doc = BuildReport(store, options, true);
  EXPECT_TRUE(doc.leaderboard.rows.empty());
  EXPECT_THAT(RenderMarkdown(doc), HasSubstr("No scored sequence carries the tag(s) weather"));
  EXPECT_THAT(RenderHtml(doc), HasSubstr("No scored sequence carries the tag(s) weather"));
  EXPECT_NO_THROW(nlohmann::json::parse(RenderJson(doc)));
  EXPECT_THAT(RenderLatex(doc), HasSubstr("\\bottomrule"));
}

TEST(Report, MarkdownBoldsTheBestUnprivilegedAndGroupsPrivilegedRowsBelow) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  const std::string md = RenderMarkdown(BuildReport(store, {}, false));
  const std::size_t zero = md.find("| ZeroVO+ |"), classical = md.find("| Classical |"), tartan = md.find("| *TartanVO* † |");
  ASSERT_NE(zero, std::string::npos);
  ASSERT_NE(tartan, std::string::npos);
  EXPECT_LT(zero, tartan);
  EXPECT_LT(classical, tartan);
  EXPECT_THAT(md.substr(zero, md.find('\n', zero) - zero), HasSubstr("**"));
  const std::string tartan_line = md.substr(tartan, md.find('\n', tartan) - tartan);
  EXPECT_THAT(tartan_line, Not(HasSubstr("**")));  // never ranked
  EXPECT_THAT(md, HasSubstr("TartanVO used ground truth in its alignment: per-frame-scale"));
  EXPECT_THAT(md, HasSubstr("vo-bench 0.1.0, protocol zerovo/v1"));
  EXPECT_THAT(md, HasSubstr("in progress, 6 of ? sequences stored, 1 failed"));
  EXPECT_THAT(md, Not(HasSubstr("| 0.00 |")));
}

TEST(Report, ConditionBreakdownShowsEveryValueWithItsCount) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  ReportOptions options;
  options.by_tags = {"time_of_day", "weather"};
  options.metric = "ate";
  const ReportDocument doc = BuildReport(store, options, false);
  ASSERT_EQ(doc.conditions.size(), 2u);  // kitti and nuscenes
  const ConditionTable& nusc = doc.conditions[1];
  EXPECT_EQ(nusc.dataset, "nuscenes");
  ASSERT_EQ(nusc.values.size(), 4u);
  EXPECT_EQ(nusc.values[0], "day, clear");
  EXPECT_EQ(nusc.value_sequences[0], 2u);
  const auto night_rain = std::find(nusc.values.begin(), nusc.values.end(), "night, rain");
  ASSERT_NE(night_rain, nusc.values.end());  // one sequence: shown, not hidden
  const std::string md = RenderMarkdown(doc);
  EXPECT_THAT(md, HasSubstr("night, rain (1) ‡"));
  EXPECT_THAT(md, HasSubstr("'day, rain', 'night, clear' and 'night, rain' are on only 1 sequence(s) each"));
  // t_err for night, rain: its only sequence has no segment -> n/a (1).
  options.metric = "t_err";
  const std::string md_t = RenderMarkdown(BuildReport(store, options, false));
  EXPECT_THAT(md_t, HasSubstr("n/a (1)"));
}

TEST(ConditionBreakdown, DerivedConditionFollowsTheFirstRuleThatApplies) {
  using nlohmann::json;
  EXPECT_EQ(DerivedCondition(json{{"time_of_day", "day"}, {"weather", "clear"}, {"lens", "clean"}}), "day");
  EXPECT_EQ(DerivedCondition(json{{"time_of_day", "night"}, {"weather", "rain"}}), "night");  // night before rain
  EXPECT_EQ(DerivedCondition(json{{"time_of_day", "day"}, {"weather", "rain"}, {"lens", "raindrops"}}), "lens raindrops");
  EXPECT_EQ(DerivedCondition(json{{"time_of_day", "day"}, {"weather", "fog"}}), "fog");
  EXPECT_EQ(DerivedCondition(json{{"weather", "wet_after_rain"}}), "wet");
  EXPECT_EQ(DerivedCondition(json{{"time_of_day", "day"}, {"lighting", "strong_light"}}), "strong_light");
  EXPECT_EQ(DerivedCondition(json{{"road", "off_road"}, {"weather", "clear"}}), "off_road");
  EXPECT_EQ(DerivedCondition(json{{"location", "boston-seaport"}}), std::nullopt);
  EXPECT_EQ(DerivedCondition(json::object()), std::nullopt);
}

// Repeated --by gives one breakdown each; "condition" is derived when not stored.
TEST(Report, EachBreakdownGroupIsItsOwnTableAndConditionIsDerived) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  ReportOptions options;
  options.breakdowns = {{"time_of_day"}, {"condition"}};
  options.by_tags = {"time_of_day", "condition"};
  const ReportDocument doc = BuildReport(store, options, false);
  ASSERT_EQ(doc.conditions.size(), 4u);  // two groups x (kitti, nuscenes)
  EXPECT_EQ(doc.conditions[0].tags, std::vector<std::string>{"time_of_day"});
  EXPECT_EQ(doc.conditions[2].tags, std::vector<std::string>{"condition"});
  const ConditionTable& nusc = doc.conditions[3];
  EXPECT_EQ(nusc.dataset, "nuscenes");
  EXPECT_NE(std::find(nusc.values.begin(), nusc.values.end(), "night"), nusc.values.end());
  EXPECT_NE(std::find(nusc.values.begin(), nusc.values.end(), "day"), nusc.values.end());
}

TEST(Report, CsvAndJsonCarryFullPrecisionAndNullForUndefined) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  ReportOptions options;
  options.sequences = true;
  const ReportDocument doc = BuildReport(store, options, false);
  const nlohmann::json j = nlohmann::json::parse(RenderJson(doc));
  ASSERT_TRUE(j["leaderboard"].is_array());
  ASSERT_EQ(j["leaderboard"].size(), 6u);
  const LeaderboardRow* row = doc.leaderboard.Find("ZeroVO+", "kitti");
  bool found = false;
  for (const auto& r : j["leaderboard"]) {
    for (const char* key : {"method", "dataset", "t_err", "r_err", "ate", "s_err", "sequences", "privileged"}) {
      EXPECT_TRUE(r.contains(key)) << key;
    }
    if (r["method"] == "ZeroVO+" && r["dataset"] == "kitti") {
      found = true;
      EXPECT_EQ(r["ate"].get<double>(), *row->scores.ate);  // bit-exact
      EXPECT_EQ(r["t_err"].get<double>(), *row->scores.t_err);
    }
  }
  EXPECT_TRUE(found);
  bool null_seen = false;
  for (const auto& s : j["sequences"]) null_seen = null_seen || (s["sequence"] == "scene-0655" && s["t_err"].is_null());
  EXPECT_TRUE(null_seen);

  const std::string csv = RenderCsv(doc);
  const std::string prefix = "leaderboard,ZeroVO+,kitti,";
  const std::size_t at = csv.find(prefix);
  ASSERT_NE(at, std::string::npos);
  const std::string line = csv.substr(at, csv.find('\n', at) - at);
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  ASSERT_GE(cells.size(), 15u);
  EXPECT_EQ(std::strtod(cells[11].c_str(), nullptr), *row->scores.t_err);
  EXPECT_EQ(std::strtod(cells[13].c_str(), nullptr), *row->scores.ate);
  EXPECT_THAT(csv, HasSubstr("sequence,ZeroVO+,nuscenes,scene-0655,,ok,false,none,,,,,,"));
}

TEST(Report, LatexIsABalancedBooktabsFragmentAndCompilesWhenPdflatexIsThere) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  ReportOptions options;
  options.by_tags = {"weather"};
  options.sequences = true;
  const std::string tex = RenderLatex(BuildReport(store, options, false));
  auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t p = tex.find(s); p != std::string::npos; p = tex.find(s, p + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("\\begin{tabular}"), count("\\end{tabular}"));
  EXPECT_EQ(count("\\toprule"), count("\\bottomrule"));
  EXPECT_THAT(tex, HasSubstr("\\textcolor{gray}{TartanVO$^\\dagger$}"));
  EXPECT_THAT(tex, HasSubstr("\\textbf{"));
  EXPECT_THAT(tex, HasSubstr("\\multicolumn{4}{c}{\\textbf{KITTI}}"));
  int depth = 0;
  for (std::size_t i = 0; i < tex.size(); ++i) {
    if (tex[i] == '\\' && i + 1 < tex.size()) {
      ++i;
      continue;
    }
    if (tex[i] == '{') ++depth;
    if (tex[i] == '}') --depth;
    ASSERT_GE(depth, 0);
  }
  EXPECT_EQ(depth, 0);

  if (std::system("command -v pdflatex > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "pdflatex is absent (apt-get install texlive-latex-base texlive-latex-recommended): "
                    "only the structural checks ran";
  }
  const fs::path dir = testing::MakeTempDir("report_tex");
  std::ofstream(dir / "report.tex") << tex;
  std::ofstream(dir / "main.tex") << "\\documentclass{article}\n\\usepackage[T1]{fontenc}\n\\usepackage{booktabs}\n"
                                     "\\usepackage{xcolor}\n\\usepackage[landscape,margin=1cm]{geometry}\n"
                                     "\\begin{document}\n\\input{report.tex}\n\\end{document}\n";
  const std::string cmd = "cd '" + dir.string() + "' && pdflatex -interaction=nonstopmode -halt-on-error main.tex > log.txt 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir / "log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_EQ(rc, 0) << text.substr(text.size() > 3000 ? text.size() - 3000 : 0);
  EXPECT_TRUE(fs::exists(dir / "main.pdf"));
}

// Every format shows the pose errors with the pairs they were computed on;
// the JSON carries every statistic of every sequence.
TEST(Report, PoseErrorsWithTheirRpeProtocolInEveryFormat) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  ReportOptions options;
  options.sequences = true;
  const ReportDocument doc = BuildReport(store, options, false);
  const LeaderboardRow* row = doc.leaderboard.Find("ZeroVO+", "kitti");
  ASSERT_NE(row, nullptr);
  ASSERT_TRUE(row->rpe.has_value());
  double sum = 0;
  for (const SequenceRow& s : row->per_sequence) sum += *s.record.scores.rpe_trans;
  EXPECT_DOUBLE_EQ(*row->scores.rpe_trans, sum / static_cast<double>(row->per_sequence.size()));
  const std::string pairs = "delta 1 (frames), consecutive pairs from GT";
  const std::string md = RenderMarkdown(doc);
  EXPECT_THAT(md, HasSubstr("## Pose errors (APE, RPE)"));
  EXPECT_THAT(md, HasSubstr(pairs));
  EXPECT_THAT(md, HasSubstr("RPE\\_trans \\[m\\]"));
  EXPECT_THAT(RenderLatex(doc), HasSubstr(pairs));
  EXPECT_THAT(RenderHtml(doc), HasSubstr(pairs));
  const std::string csv = RenderCsv(doc);
  EXPECT_THAT(csv, HasSubstr(",ape_rot,rpe_trans,rpe_rot,trial,rpe,note,"));
  EXPECT_THAT(csv, HasSubstr(pairs));
  const nlohmann::json j = nlohmann::json::parse(RenderJson(doc));
  bool found = false;
  for (const auto& s : j["sequences"]) {
    if (s["method"] != "ZeroVO+" || s["dataset"] != "kitti" || s["status"] != "ok") continue;
    found = true;
    EXPECT_EQ(s["rpe"]["unit"], "frames");
    EXPECT_GT(s["rpe"]["trans"]["count"].get<std::size_t>(), 0u);
    for (const char* k : {"rmse", "mean", "median", "std", "min", "max", "sse"}) {
      EXPECT_TRUE(s["ape"]["rot"][k].is_number()) << k;
    }
  }
  EXPECT_TRUE(found);
}

// Three runs of one configuration that differ in the seed only form one
// entry: the mean of the trial aggregates, their spread, and per sequence the
// spread of its scores. An older configuration is named, not mixed in.
TEST(Leaderboard, RepeatedTrialsFormOneEntryWithTheirSpread) {
  const fs::path db = testing::MakeTempDir("report_trials") / "trials.db";
  ResultsStore store(db);
  {
    RunRecord old = testing::DemoRun("Noisy", "kitti", "none");
    old.trial_key = "other-configuration";
    const std::int64_t run = store.BeginRun(old);
    const Trajectory gt = RandomDrive(900, 40);
    testing::StoreScored(store, run, "00", gt, NoisyEstimate(gt, 1), Alignment::kNone, {});
    store.FinishRun(run, "finished");
  }
  std::vector<double> trial_ate;
  std::vector<std::vector<double>> sequence_ate(2);
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    RunRecord r = testing::DemoRun("Noisy", "kitti", "none");
    r.config_key = "noisy-seed-" + std::to_string(seed);
    r.trial_key = "noisy";
    r.options = {{"seed", seed}};
    const std::int64_t run = store.BeginRun(r);
    double sum = 0;
    for (std::uint32_t s = 0; s < 2; ++s) {
      const Trajectory gt = RandomDrive(900 + 100 * s, 40 + s);
      EstimateNoise noise;
      noise.translation_sigma_m *= seed;
      const Trajectory est = NoisyEstimate(gt, 100 * seed + s, noise);
      testing::StoreScored(store, run, "0" + std::to_string(s), gt, est, Alignment::kNone, {});
      const double ate = *EvaluateSequence(gt, est, ZeroVoProtocol(), Alignment::kNone).scores.ate;
      sequence_ate[s].push_back(ate);
      sum += ate;
    }
    trial_ate.push_back(sum / 2);
    store.FinishRun(run, "finished");
  }
  const Leaderboard lb = BuildLeaderboard(store, {});
  const LeaderboardRow* row = lb.Find("Noisy", "kitti");
  ASSERT_NE(row, nullptr);
  ASSERT_EQ(row->trials.size(), 3u);
  EXPECT_TRUE(row->repeated());
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(row->trials[k].seed, k + 1);
    EXPECT_DOUBLE_EQ(*row->trials[k].scores.ate, trial_ate[k]);
  }
  const Statistics expected = ComputeStatistics(trial_ate);
  EXPECT_DOUBLE_EQ(*row->scores.ate, expected.mean);
  const Statistics* spread = TrialSpreadOf(*row, "ate");
  ASSERT_NE(spread, nullptr);
  EXPECT_DOUBLE_EQ(spread->std, expected.std);
  EXPECT_DOUBLE_EQ(spread->median, expected.median);
  EXPECT_EQ(spread->count, 3u);
  const Statistics* seq = TrialSpreadOf(*row, "01", "ate");
  ASSERT_NE(seq, nullptr);
  EXPECT_DOUBLE_EQ(seq->mean, ComputeStatistics(sequence_ate[1]).mean);
  // The sequence's row holds that mean too (the tables, distributions and JSON show it).
  ASSERT_EQ(row->per_sequence.size(), 2u);
  EXPECT_DOUBLE_EQ(*row->per_sequence[1].record.scores.ate, ComputeStatistics(sequence_ate[1]).mean);
  EXPECT_THAT(row->notes.back(), HasSubstr("other configurations of Noisy on kitti not shown (runs 1)"));

  ReportOptions options;
  options.sequences = true;
  ReportDocument doc = BuildReport(store, options, false);
  const std::string md = RenderMarkdown(doc);
  EXPECT_THAT(md, HasSubstr("## Repeated trials"));
  EXPECT_THAT(md, HasSubstr(FormatFixed(expected.mean, kTableDecimals) + " ± " + FormatFixed(expected.std, kTableDecimals)));
  EXPECT_THAT(RenderHtml(doc), HasSubstr("id=\"trials\""));
  EXPECT_THAT(RenderHtml(doc), HasSubstr("seeds 1, 2, 3"));
  EXPECT_THAT(RenderLatex(doc), HasSubstr("$\\pm$"));
  const nlohmann::json j = nlohmann::json::parse(RenderJson(doc));
  ASSERT_EQ(j["leaderboard"].size(), 1u);
  EXPECT_EQ(j["leaderboard"][0]["trials"].size(), 3u);
  EXPECT_DOUBLE_EQ(j["leaderboard"][0]["trial_spread"]["ate"]["std"].get<double>(), expected.std);
  EXPECT_DOUBLE_EQ(j["leaderboard"][0]["trial_spread"]["ate"]["max"].get<double>(), expected.max);
  const std::string csv = RenderCsv(doc);
  std::size_t trial_rows = 0;
  for (std::size_t at = csv.find("\ntrial,"); at != std::string::npos; at = csv.find("\ntrial,", at + 1)) ++trial_rows;
  EXPECT_EQ(trial_rows, 3u);
}

TEST(Report, HtmlIsSelfContained) {
  const fs::path db = DemoDb();
  ResultsStore store(db);
  ReportOptions options;
  options.by_tags = {"time_of_day"};
  options.sequences = true;
  const std::string html = RenderHtml(BuildReport(store, options, true));
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  // The only sources are the embedded figures (cairo SVG as data: URIs).
  std::size_t sources = 0, embedded = 0;
  for (std::size_t at = html.find("src=\""); at != std::string::npos; at = html.find("src=\"", at + 1)) {
    ++sources;
    embedded += html.compare(at, 31, "src=\"data:image/svg+xml;base64,") == 0 ? 1 : 0;
  }
  EXPECT_GT(sources, 0u);
  EXPECT_EQ(sources, embedded);
  EXPECT_THAT(html, Not(HasSubstr("<link")));
  EXPECT_THAT(html, HasSubstr("<style>"));
  EXPECT_THAT(html, HasSubstr("<script>"));
  EXPECT_THAT(html, HasSubstr("<img class=\"plot\""));
  EXPECT_THAT(html, HasSubstr("id=\"pose-errors\""));
  EXPECT_THAT(html, HasSubstr("tracking lost at frame 212"));
  EXPECT_THAT(html, HasSubstr("per segment length"));
  EXPECT_THAT(html, HasSubstr("tbody class=\"privileged\""));
}

}  // namespace
}  // namespace vo::reports
