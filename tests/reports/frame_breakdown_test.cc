// Frame-level breakdowns, drift attribution and failure localisation in
// reports, on stores built the way the runner writes them (scores,
// trajectories with frame ids, diagnostics with frame tags).
#include "reports/frame_breakdown.h"

#include <algorithm>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "benchmark/sequence_diagnostics.h"
#include "metrics/synthetic_drive.h"
#include "reports/condition_breakdown.h"
#include "reports/report.h"
#include "reports/stored_pair.h"
#include "tests/reports/demo_store.h"
#include "tests/support/fixtures.h"

namespace vo::reports {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Frame ids and stamps on both, as Sequence::GroundTruth() and a backend's
// chained estimate carry them.
void WithFrames(Trajectory& t) {
  t.frame_ids.clear();
  t.t_ns.clear();
  for (std::size_t i = 0; i < t.size(); ++i) {
    t.frame_ids.push_back(static_cast<std::int64_t>(i));
    t.t_ns.push_back(static_cast<std::int64_t>(i) * 100'000'000);
  }
}

// One value per frame of a key for frames 0..n-1.
FrameTags Tags(const std::string& key, const std::vector<std::string>& values) {
  std::vector<std::int64_t> frames;
  for (std::size_t i = 0; i < values.size(); ++i) frames.push_back(static_cast<std::int64_t>(i));
  return MakeFrameTags("test-tagger", frames, {{key, values}});
}

// Scores and stores like the runner: record, segments, trajectories and the
// diagnostics (attribution, worst spans, the given frame tags).
void StoreLikeRunner(ResultsStore& store, std::int64_t run, const std::string& id, Trajectory gt, Trajectory est,
                     Alignment alignment, const nlohmann::json& tags, const FrameTags& frame_tags) {
  WithFrames(gt);
  WithFrames(est);
  const TrajectoryPair pair = PairForScoring(gt, est, id);
  const SequenceEvaluation e = EvaluateSequence(pair.gt, pair.est, ZeroVoProtocol(), alignment, id);
  const SequenceRecord r = testing::ScoredRecord(run, id, gt.size(), e, alignment, tags);
  SequenceDiagnostics d = ComputeDiagnostics(pair, e, ZeroVoProtocol(), alignment, RowFrames(gt, pair));
  d.frame_tags = frame_tags;
  for (std::size_t k = 0; k < d.worst_spans.size(); ++k) d.thumbnails.push_back({k, d.worst_spans[k].peak_frame, {0xff, 0xd8, 0x42, 0xff, 0xd9}});
  store.RecordSequence(r, e.segment_errors, gt, est, d);
}

std::vector<std::string> Repeat(const std::string& value, std::size_t n) { return std::vector<std::string>(n, value); }

// Day and night drives whose frames all carry their sequence's time of day.
fs::path ConstantTagStore() {
  const fs::path db = testing::MakeTempDir("frame_breakdown_constant") / "s.db";
  ResultsStore store(db.string());
  struct S {
    const char* id;
    std::size_t frames;
    const char* time;
  };
  const std::vector<S> sequences = {{"d1", 400, "day"}, {"n1", 380, "night"}, {"d2", 300, "day"}, {"n2", 90, "night"}};
  std::uint32_t seed = 1;
  for (const auto& [method, alignment, noise] :
       {std::tuple{"A", "none", EstimateNoise{0.02, 0.001, 1.02, 0.0}},
        std::tuple{"B", "per-frame-scale", EstimateNoise{0.03, 0.002, 1.4, 0.0}}}) {
    const std::int64_t run = store.BeginRun(testing::DemoRun(method, "nuscenes", alignment));
    for (const S& s : sequences) {
      const Trajectory gt = RandomDrive(s.frames, seed + 50);
      StoreLikeRunner(store, run, s.id, gt, NoisyEstimate(gt, seed++, noise), *ParseAlignment(alignment),
                      {{"time_of_day", s.time}}, Tags("time_of_day", Repeat(s.time, s.frames)));
    }
    store.FinishRun(run, "finished");
  }
  return db;
}

TEST(FrameBreakdown, FrameTagsThatHoldForWholeSequencesGiveTheSequenceBreakdown) {
  const fs::path db = ConstantTagStore();
  ResultsStore store(db.string());
  for (const Protocol* protocol : {&ZeroVoProtocol(), &KittiProtocol()}) {
    LeaderboardOptions options;
    options.protocol = protocol;
    const Leaderboard lb = BuildLeaderboard(store, options);
    const std::vector<FrameBreakdownTable> frames = BuildFrameBreakdown(store, lb, "time_of_day");
    const std::vector<ConditionTable> sequences = BuildConditionBreakdown(lb, {"time_of_day"}, "ate");
    ASSERT_EQ(frames.size(), 1u);
    ASSERT_EQ(sequences.size(), 1u);
    const FrameBreakdownTable& f = frames[0];
    const ConditionTable& c = sequences[0];
    ASSERT_EQ(f.values, (std::vector<std::string>{"day", "night"}));
    EXPECT_EQ(f.value_frames, (std::vector<std::size_t>{700, 470}));
    ASSERT_EQ(f.methods, c.methods);
    for (std::size_t m = 0; m < f.methods.size(); ++m) {
      for (std::size_t v = 0; v < f.values.size(); ++v) {
        const std::size_t column = static_cast<std::size_t>(
            std::find(c.values.begin(), c.values.end(), f.values[v]) - c.values.begin());
        ASSERT_LT(column, c.values.size());
        ASSERT_TRUE(f.spans[m][v].ate.has_value());
        EXPECT_NEAR(*f.spans[m][v].ate, *c.cells[m][column].value, 1e-9) << f.methods[m] << " " << f.values[v];
        EXPECT_EQ(f.spans[m][v].spans, 2u);  // one span per sequence
        // Every segment is all-day or all-night: all in the top bin.
        EXPECT_EQ(f.bins[m][v][0].segments + f.bins[m][v][1].segments + f.bins[m][v][2].segments, 0u);
      }
    }
    EXPECT_TRUE(f.privileged[1]);
  }
}

// A straight drive that goes wrong (steps 50 % too long) exactly on the 100
// frames that carry glare, and is exact elsewhere.
fs::path LocalisedErrorStore() {
  const fs::path db = testing::MakeTempDir("frame_breakdown_localised") / "s.db";
  ResultsStore store(db.string());
  const Trajectory gt = StraightDrive(1000, 1.0);
  std::vector<Rigid3d> steps = RelativePoses(gt);
  for (std::size_t i = 400; i < 500; ++i) steps[i - 1].translation *= 1.5;
  const Trajectory est = ChainRelativePoses(steps);
  std::vector<std::string> glare(1000, "no");
  for (std::size_t i = 400; i < 500; ++i) glare[i] = "yes";
  const std::int64_t run = store.BeginRun(testing::DemoRun("M", "argoverse2", "none"));
  StoreLikeRunner(store, run, "drive", gt, est, Alignment::kNone, {{"time_of_day", "day"}}, Tags("glare", glare));
  store.FinishRun(run, "finished");
  return db;
}

TEST(FrameBreakdown, TheErrorIsChargedToTheFramesWhereItWasMade) {
  const fs::path db = LocalisedErrorStore();
  ResultsStore store(db.string());
  const Leaderboard lb = BuildLeaderboard(store, {});
  const std::vector<FrameBreakdownTable> tables = BuildFrameBreakdown(store, lb, "glare");
  ASSERT_EQ(tables.size(), 1u);
  const FrameBreakdownTable& t = tables[0];
  ASSERT_EQ(t.values, (std::vector<std::string>{"no", "yes"}));
  EXPECT_EQ(t.value_frames, (std::vector<std::size_t>{900, 100}));
  const FrameSpanCell& no = t.spans[0][0];
  const FrameSpanCell& yes = t.spans[0][1];
  EXPECT_EQ(no.spans, 2u);  // before and after the glare
  EXPECT_EQ(no.frames, 900u);
  EXPECT_NEAR(*no.ate, 0.0, 1e-9);
  EXPECT_EQ(yes.spans, 1u);
  EXPECT_EQ(yes.frames, 100u);
  EXPECT_GT(*yes.ate, 10.0);
  // Segments mostly in glare drift; segments without a glare frame do not.
  const auto& bins = t.bins[0][1];
  ASSERT_TRUE(bins[3].t_err.has_value());
  ASSERT_TRUE(bins[0].t_err.has_value());
  EXPECT_GT(*bins[3].t_err, 20.0);
  EXPECT_GT(*bins[3].t_err, 3 * *bins[0].t_err);
  std::size_t segments = 0;
  for (const ShareBinCell& b : bins) segments += b.segments;
  EXPECT_EQ(segments, lb.Find("M", "argoverse2")->per_sequence[0].record.segments);
  EXPECT_GT(bins[3].frames, 100u);  // 100 m segments reach past the glare
  EXPECT_LE(bins[3].frames, 1000u);

  // The derived condition per frame: glare in daylight is the paper's "Light".
  const std::vector<FrameBreakdownTable> condition = BuildFrameBreakdown(store, lb, "condition");
  ASSERT_EQ(condition.size(), 1u);
  ASSERT_EQ(condition[0].values, (std::vector<std::string>{"day", "strong_light"}));
  EXPECT_EQ(condition[0].value_frames, (std::vector<std::size_t>{900, 100}));
  EXPECT_NEAR(*condition[0].spans[0][1].ate, *yes.ate, 1e-12);
  // A tag no frame carries: no table.
  EXPECT_TRUE(BuildFrameBreakdown(store, lb, "visibility").empty());
}

TEST(FrameBreakdown, FrameValuesFallBackOnSequenceTags) {
  const FrameTags frames = Tags("glare", {"no", "yes", "", "yes"});
  const nlohmann::json sequence = {{"weather", "rain"}, {"glare", "no"}, {"time_of_day", "night"}};
  EXPECT_EQ(FrameTagValue(frames, sequence, "glare", 1), "yes");
  EXPECT_FALSE(FrameTagValue(frames, sequence, "glare", 2).has_value());  // the frame could not decide
  EXPECT_EQ(FrameTagValue(frames, sequence, "weather", 2), "rain");      // a label holds for every frame
  EXPECT_FALSE(FrameTagValue(frames, sequence, "lens", 0).has_value());
  EXPECT_EQ(FrameTagValue(frames, sequence, "condition", 1), "night");  // night before light
  EXPECT_EQ(FrameTagValue(frames, {{"time_of_day", "day"}}, "condition", 1), "strong_light");
  EXPECT_EQ(FrameTagValue(frames, {{"time_of_day", "day"}}, "condition", 0), "day");
  EXPECT_EQ(ShareBin(0.0), 0u);
  EXPECT_EQ(ShareBin(0.2499), 0u);
  EXPECT_EQ(ShareBin(0.25), 1u);
  EXPECT_EQ(ShareBin(1.0), 3u);
  EXPECT_EQ(ShareBinLabel(3), "75-100%");
}

TEST(Attribution, ReportsTheStoredAttributionUnderTheReportsProtocol) {
  const fs::path db = testing::MakeTempDir("report_attribution") / "s.db";
  {
    ResultsStore store(db.string());
    const std::int64_t run = store.BeginRun(testing::DemoRun("RotationOnly", "kitti", "none"));
    for (std::uint32_t k = 0; k < 3; ++k) {
      const Trajectory gt = RandomDrive(500 + 100 * k, 20 + k);
      StoreLikeRunner(store, run, "0" + std::to_string(k), gt, NoisyEstimate(gt, k, {0.0, 0.003, 1.0, 0.0}),
                      Alignment::kNone, {{"time_of_day", "day"}}, {});
    }
    store.FinishRun(run, "finished");
    const std::int64_t scaled = store.BeginRun(testing::DemoRun("Scaled", "kitti", "per-frame-scale"));
    const Trajectory gt = RandomDrive(500, 20);
    StoreLikeRunner(store, scaled, "00", gt, NoisyEstimate(gt, 3, {0.02, 0.002, 2.0, 0.0}), Alignment::kPerFrameScale,
                    {}, {});
    store.FinishRun(scaled, "finished");
  }
  ResultsStore store(db.string());
  for (const Protocol* protocol : {&ZeroVoProtocol(), &KittiProtocol()}) {
    LeaderboardOptions options;
    options.protocol = protocol;
    const Leaderboard lb = BuildLeaderboard(store, options);
    StoredDiagnostics diagnostics(store, false);
    const std::vector<AttributionTable> tables = BuildAttribution(diagnostics, lb);
    ASSERT_EQ(tables.size(), 1u);
    ASSERT_EQ(tables[0].rows.size(), 2u);
    const AttributionRow& r = tables[0].rows[0];
    EXPECT_EQ(r.method, "RotationOnly");
    EXPECT_EQ(r.sequences.size(), 3u);
    EXPECT_EQ(r.dataset.sequences, 3u);
    EXPECT_GE(*r.dataset.ate.share(DriftPart::kRotation), 0.95);
    EXPECT_GE(*r.dataset.t_err.share(DriftPart::kRotation), 0.95);
    // The dataset value is the leaderboard's (the attribution's v({}) is the stored score).
    EXPECT_NEAR(*r.dataset.ate.total(), *lb.Find("RotationOnly", "kitti")->scores.ate, 1e-9);
    EXPECT_NEAR(*r.dataset.t_err.total(), *lb.Find("RotationOnly", "kitti")->scores.t_err, 1e-9);
    const AttributionRow& s = tables[0].rows[1];
    EXPECT_TRUE(s.privileged);
    EXPECT_NEAR(*s.dataset.ate.contributions[static_cast<std::size_t>(DriftPart::kScale)], 0.0, 1e-9);
    EXPECT_THAT(tables[0].notes.back(), HasSubstr("scale gets no share by construction"));
  }
}

TEST(Report, WritersShowFrameBreakdownsAttributionAndTimelines) {
  const fs::path db = LocalisedErrorStore();
  ResultsStore store(db.string());
  ReportOptions options;
  options.by_frames = {"glare", "lens"};
  options.sequences = true;
  const ReportDocument doc = BuildReport(store, options, true);
  ASSERT_EQ(doc.frame_conditions.size(), 1u);
  EXPECT_THAT(doc.frame_condition_notes.at(0), HasSubstr("lens"));
  ASSERT_EQ(doc.attribution.size(), 1u);
  ASSERT_EQ(doc.timelines.size(), 1u);
  const SequenceTimeline& t = doc.timelines[0];
  ASSERT_FALSE(t.worst_spans.empty());
  // The worst span is where the glare was.
  EXPECT_GE(t.worst_spans[0].peak_frame, 395);
  EXPECT_LE(t.worst_spans[0].peak_frame, 505);
  EXPECT_THAT(t.span_tags[0], HasSubstr("glare=yes"));
  EXPECT_EQ(t.thumbnails.size(), t.worst_spans.size());
  ASSERT_EQ(doc.worst_spans.size(), 1u);

  const std::string md = RenderMarkdown(doc);
  EXPECT_THAT(md, HasSubstr("## Frame-level breakdown: ATE [m] within spans of frames on Argoverse 2 by glare"));
  EXPECT_THAT(md, HasSubstr("(1/100)"));
  EXPECT_THAT(md, HasSubstr("75-100%"));
  EXPECT_THAT(md, HasSubstr("## Drift attribution on Argoverse 2"));
  EXPECT_THAT(md, HasSubstr("No scored frame carries the tag lens."));
  EXPECT_THAT(md, HasSubstr("## Where the error grows fastest"));

  const std::string csv = RenderCsv(doc);
  EXPECT_THAT(csv.substr(0, csv.find('\n')),
              HasSubstr("note,spans,segments,frames,ate_share_rotation,ate_share_scale,ate_share_heading,"
                        "t_err_share_rotation,t_err_share_scale,t_err_share_heading"));
  EXPECT_THAT(csv, HasSubstr("frame_condition,M,argoverse2,,yes,"));
  EXPECT_THAT(csv, HasSubstr("frame_condition_share,M,argoverse2,,yes 75-100%,"));
  EXPECT_THAT(csv, HasSubstr("\nattribution,M,argoverse2,"));
  // Every row has as many columns as the header.
  const std::size_t header_commas = static_cast<std::size_t>(
      std::count(csv.begin(), csv.begin() + static_cast<std::ptrdiff_t>(csv.find('\n')), ','));
  std::size_t start = 0;
  while (start < csv.size()) {
    const std::size_t end = csv.find('\n', start);
    const std::string line = csv.substr(start, end - start);
    if (line.find('"') == std::string::npos) {
      EXPECT_EQ(static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')), header_commas) << line;
    }
    start = end + 1;
  }

  const nlohmann::json j = nlohmann::json::parse(RenderJson(doc));
  const nlohmann::json& cell = j["frame_conditions"][0]["rows"][0]["cells"][1];
  EXPECT_EQ(cell["value"], "yes");
  EXPECT_EQ(cell["spans"]["frames"], 100);
  EXPECT_EQ(cell["segments_by_share"].size(), 4u);
  EXPECT_TRUE(j["attribution"][0]["rows"][0]["ate"]["shares"].contains("scale"));
  // The error is in the step lengths: scale carries it.
  EXPECT_GE(j["attribution"][0]["rows"][0]["ate"]["shares"]["scale"].get<double>(), 0.95);
  EXPECT_EQ(j["sequences"][0]["worst_spans"][0]["peak_frame"], t.worst_spans[0].peak_frame);
  EXPECT_TRUE(j["sequences"][0]["attribution"].contains("subsets"));

  const std::string html = RenderHtml(doc);
  EXPECT_THAT(html, HasSubstr("id=\"frame-conditions\""));
  EXPECT_THAT(html, HasSubstr("id=\"attribution\""));
  EXPECT_THAT(html, HasSubstr("id=\"failures-where\""));
  EXPECT_THAT(html, HasSubstr("src=\"data:image/jpeg;base64,/9hC/9k=\""));
  EXPECT_THAT(html, HasSubstr("glare=yes"));

  const std::string tex = RenderLatex(doc);
  EXPECT_THAT(tex, HasSubstr("ATE [m] within spans of frames on Argoverse 2 by glare"));
  EXPECT_THAT(tex, HasSubstr("Drift attribution on Argoverse 2"));
}

// Imported results keep per-sequence values only: no frame breakdown, said so.
TEST(FrameBreakdown, SequencesWithoutTrajectoriesAreNamedInTheNotes) {
  const fs::path db = testing::MakeTempDir("frame_breakdown_imported") / "s.db";
  {
    ResultsStore store(db.string());
    const std::int64_t run = store.BeginRun(testing::DemoRun("Imported", "nuscenes", "none", "imported"));
    SequenceRecord r;
    r.run_id = run;
    r.sequence_id = "scene-1";
    r.tags = {{"time_of_day", "night"}};
    r.scores.ate = 3.0;
    r.alignment = "none";
    store.RecordSequence(r, {}, {}, {});
    const Trajectory gt = RandomDrive(200, 4);
    StoreLikeRunner(store, run, "scene-2", gt, NoisyEstimate(gt, 4), Alignment::kNone, {{"time_of_day", "night"}}, {});
    store.FinishRun(run, "finished");
  }
  ResultsStore store(db.string());
  const Leaderboard lb = BuildLeaderboard(store, {});
  const std::vector<FrameBreakdownTable> tables = BuildFrameBreakdown(store, lb, "time_of_day");
  ASSERT_EQ(tables.size(), 1u);
  EXPECT_EQ(tables[0].spans[0][0].spans, 1u);
  ASSERT_EQ(tables[0].notes.size(), 2u);
  EXPECT_THAT(tables[0].notes[0], HasSubstr("1 scored sequence(s) without stored trajectories"));
  EXPECT_THAT(tables[0].notes[1], HasSubstr("without frame tags"));
}

}  // namespace
}  // namespace vo::reports
