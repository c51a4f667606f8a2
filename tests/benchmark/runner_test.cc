#include "benchmark/runner.h"

#include <filesystem>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <sqlite3.h>

#include "benchmark/backend_factory.h"
#include "benchmark/backends/oracle_backend.h"
#include "util/input_error.h"
#include "metrics/axes.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"
#include "tests/support/generated_kitti.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

fs::path MakeKittiDataset(const std::vector<std::size_t>& frames) {
  return testing::MakeGeneratedKittiDataset("runner_kitti", frames, 3);
}

MethodManifest OracleManifest() {
  MethodManifest m;
  m.name = "oracle";
  m.kind = MethodKind::kBuiltin;
  m.builtin = "oracle";
  m.translation = TranslationScale::kMetric;
  m.file = "/nonexistent/oracle.json";
  return m;
}

RunOptions Options(const fs::path& root) {
  RunOptions o;
  o.dataset_kind = "kitti";
  o.dataset_root = root;
  return o;
}

TEST(Runner, ZeroNoiseOracleScoresZeroOnEveryMetric) {
  const fs::path root = MakeKittiDataset({300, 250});
  ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
  const MethodManifest method = OracleManifest();
  const RunSummary summary = RunBenchmark(Options(root), method, MakeBackendFactory(method), store);
  EXPECT_EQ(summary.selected, 2u);
  EXPECT_EQ(summary.scored, 2u);
  EXPECT_EQ(summary.failed, 0u);
  const std::vector<SequenceRecord> records = store.Sequences(summary.run_id);
  ASSERT_EQ(records.size(), 2u);
  for (const SequenceRecord& r : records) {
    EXPECT_EQ(r.status, SequenceStatus::kOk) << r.reason;
    ASSERT_TRUE(r.scores.t_err && r.scores.r_err && r.scores.ate && r.scores.s_err) << r.sequence_id;
    EXPECT_NEAR(*r.scores.t_err, 0.0, 1e-9);
    EXPECT_NEAR(*r.scores.r_err, 0.0, 1e-4);
    EXPECT_NEAR(*r.scores.ate, 0.0, 1e-9);
    EXPECT_NEAR(*r.scores.s_err, 0.0, 1e-9);
    EXPECT_FALSE(r.privileged);
    EXPECT_GT(r.segments, 0u);
    EXPECT_EQ(r.tags["time_of_day"], "day");
    // Trajectories and segments are kept for re-scoring under another protocol.
    EXPECT_EQ(store.LoadTrajectory(summary.run_id, r.sequence_id, "estimate").size(), r.frames);
    EXPECT_EQ(store.LoadTrajectory(summary.run_id, r.sequence_id, "gt").size(), r.frames);
    EXPECT_EQ(store.Segments(summary.run_id, r.sequence_id).size(), r.segments);
  }
  EXPECT_EQ(store.Runs().back().status, "finished");
}

// A backend that fails on one sequence: that sequence is recorded failed with
// the reason; the run goes on and finishes.
class FailOnSequence : public Backend {
 public:
  explicit FailOnSequence(std::string bad) : bad_(std::move(bad)), oracle_(MakeOracleBackend(OracleOptions{})) {}
  std::string name() const override { return "fail_on"; }
  TranslationScale scale() const override { return TranslationScale::kMetric; }
  void BeginSequence(const SequenceBegin& b) override {
    current_ = b.sequence_id;
    oracle_->BeginSequence(b);
  }
  std::optional<Rigid3d> ProcessFrame(const FrameInput& f) override {
    if (current_ == bad_ && f.index == 5) throw BackendError(BackendFailure::kCrashed, "child exited with signal 11");
    return oracle_->ProcessFrame(f);
  }
  void EndSequence() override { oracle_->EndSequence(); }

 private:
  std::string bad_, current_;
  std::unique_ptr<Backend> oracle_;
};

TEST(Runner, AFailingBackendCostsThatSequenceOnly) {
  const fs::path root = MakeKittiDataset({150, 150, 150});
  ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
  const RunSummary summary = RunBenchmark(Options(root), OracleManifest(),
                                          [] { return std::make_unique<FailOnSequence>("01"); }, store);
  EXPECT_EQ(summary.scored, 2u);
  EXPECT_EQ(summary.failed, 1u);
  for (const SequenceRecord& r : store.Sequences(summary.run_id)) {
    if (r.sequence_id == "01") {
      EXPECT_EQ(r.status, SequenceStatus::kFailed);
      EXPECT_THAT(r.reason, ::testing::HasSubstr("crashed: child exited with signal 11"));
      EXPECT_FALSE(r.scores.ate.has_value());
    } else {
      EXPECT_EQ(r.status, SequenceStatus::kOk);
    }
  }
}

TEST(Runner, ResumeCompletesOnlyTheMissingSequences) {
  const fs::path root = MakeKittiDataset({150, 150, 150});
  const fs::path db = testing::MakeTempDir("runner_db") / "results.db";
  const MethodManifest method = OracleManifest();
  RunOptions o = Options(root);
  {
    // A first run that stored only sequence 00 before it was killed.
    ResultsStore store(db);
    RunOptions first = o;
    first.selection.ids = {"00"};
    RunBenchmark(first, method, MakeBackendFactory(method), store);
    sqlite3* raw = nullptr;
    ASSERT_EQ(sqlite3_open(db.c_str(), &raw), SQLITE_OK);
    sqlite3_exec(raw, "UPDATE runs SET status = 'running', finished_at = ''", nullptr, nullptr, nullptr);
    sqlite3_close(raw);
  }
  ResultsStore store(db);
  o.resume = true;
  const RunSummary summary = RunBenchmark(o, method, MakeBackendFactory(method), store);
  EXPECT_EQ(summary.resumed, 1u);
  EXPECT_EQ(summary.scored, 2u);
  EXPECT_EQ(store.Runs().size(), 1u);  // the same run, completed
  EXPECT_EQ(store.Sequences(summary.run_id).size(), 3u);
  EXPECT_EQ(store.Runs().front().status, "finished");
}

TEST(Runner, ShardsSplitSequencesAndMergeIntoOneStore) {
  const fs::path root = MakeKittiDataset({150, 150, 150});
  const fs::path dir = testing::MakeTempDir("runner_shards");
  const MethodManifest method = OracleManifest();
  for (std::size_t shard = 0; shard < 2; ++shard) {
    ResultsStore store(dir / ("shard" + std::to_string(shard) + ".db"));
    RunOptions o = Options(root);
    o.shard_index = shard;
    o.shard_count = 2;
    const RunSummary s = RunBenchmark(o, method, MakeBackendFactory(method), store);
    EXPECT_EQ(s.selected, shard == 0 ? 2u : 1u);
    EXPECT_EQ(store.Runs().at(0).options["selected"], s.selected);  // reports say "N of M stored"
  }
  ResultsStore merged(dir / "all.db");
  EXPECT_EQ(merged.MergeFrom(dir / "shard0.db"), 1u);
  EXPECT_EQ(merged.MergeFrom(dir / "shard1.db"), 1u);
  EXPECT_EQ(merged.MergeFrom(dir / "shard1.db"), 0u);  // already there
  std::size_t sequences = 0;
  for (const RunRecord& run : merged.Runs()) sequences += merged.Sequences(run.id).size();
  EXPECT_EQ(sequences, 3u);
  EXPECT_EQ(merged.Runs()[0].config_key, merged.Runs()[1].config_key);
}

// Wraps the oracle and records what the runner hands over per frame.
class RecordingOracle : public Backend {
 public:
  RecordingOracle(std::vector<bool>* decoded, std::chrono::microseconds delay)
      : decoded_(decoded), delay_(delay), oracle_(MakeOracleBackend(OracleOptions{})) {}
  std::string name() const override { return "recording"; }
  TranslationScale scale() const override { return TranslationScale::kMetric; }
  void BeginSequence(const SequenceBegin& b) override { oracle_->BeginSequence(b); }
  std::optional<Rigid3d> ProcessFrame(const FrameInput& f) override {
    if (decoded_ != nullptr) decoded_->push_back(!f.image.empty());
    std::this_thread::sleep_for(delay_);
    return oracle_->ProcessFrame(f);
  }
  void EndSequence() override { oracle_->EndSequence(); }

 private:
  std::vector<bool>* decoded_;
  std::chrono::microseconds delay_;
  std::unique_ptr<Backend> oracle_;
};

TEST(Runner, DecodesImagesOnlyForMethodsThatAskForPixels) {
  const fs::path root = MakeKittiDataset({20});
  for (const char* images : {"decoded", "paths"}) {
    ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
    MethodManifest method = OracleManifest();
    method.images = *ParseImageDelivery(images);
    std::vector<bool> decoded;
    RunOptions o = Options(root);
    o.progress_interval_s = 0;
    RunBenchmark(o, method, [&] { return std::make_unique<RecordingOracle>(&decoded, std::chrono::microseconds(0)); },
                 store);
    ASSERT_EQ(decoded.size(), 20u);
    const bool expected = std::string(images) == "decoded";
    for (bool d : decoded) EXPECT_EQ(d, expected) << images;
  }
}

// While sequences run the runner emits a live line (sequences done, frames/s,
// ETA) at the set interval, and one line per stored sequence.
TEST(Runner, LiveProgressLineCountsSequencesFramesAndEta) {
  const fs::path root = MakeKittiDataset({60, 60});
  ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
  RunOptions o = Options(root);
  o.progress_interval_s = 0.02;
  std::vector<std::string> live, stored;
  o.progress = [&](const std::string& line, bool transient) { (transient ? live : stored).push_back(line); };
  RunBenchmark(o, OracleManifest(),
               [] { return std::make_unique<RecordingOracle>(nullptr, std::chrono::microseconds(3000)); }, store);
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_THAT(stored[0], ::testing::StartsWith("[1/2] 0"));
  EXPECT_THAT(stored[1], ::testing::StartsWith("[2/2] 0"));
  // 120 frames x 3 ms = 0.36 s at a 20 ms interval: several live lines.
  ASSERT_GE(live.size(), 3u);
  for (const std::string& line : live) {
    EXPECT_THAT(line, ::testing::MatchesRegex(R"(\[[0-2]/2 sequences\] [0-9]+ frames, [0-9.]+ frames/s, ETA ([0-9hms]+|\?))"))
        << line;
  }
  EXPECT_THAT(live.front(), ::testing::StartsWith("[0/2 sequences]"));
}

// The classical backend end to end through the runner on the 51 real KITTI
// 06 frames: loader, prefetch, backend, per-frame GT scale, store.
TEST(Runner, ClassicalOnRealKitti06FramesScoresWithinTheMeasuredBound) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path fixture = testing::FixturesDir() / "kitti" / "seq06_first51";
  const fs::path root = testing::MakeTempDir("runner_kitti06");
  const fs::path seq = root / "sequences" / "06";
  fs::create_directories(seq / "image_0");
  fs::create_directories(root / "poses");
  std::ofstream times(seq / "times.txt");
  for (int i = 0; i < 51; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", i);
    // Copies: a link would resolve outside the dataset root, which loaders refuse.
    fs::copy_file(fixture / "image_l" / name, seq / "image_0" / name);
    times << i * 0.1 << "\n";
  }
  times.close();
  fs::copy_file(fixture / "calib.txt", seq / "calib.txt");
  fs::copy_file(fixture / "poses.txt", root / "poses" / "06.txt");

  // The clip is 50 m long: the paper's 100-800 m segments do not fit, so
  // score 10-40 m segments (the same protocol otherwise).
  Protocol short_segments = ZeroVoProtocol();
  short_segments.name = "zerovo-short";
  short_segments.segments.lengths_m = {10, 20, 30, 40};
  RunOptions o = Options(root);
  o.protocol = &short_segments;
  const MethodManifest method = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "classical.json");
  ResultsStore store(testing::MakeTempDir("runner_db") / "results.db");
  const RunSummary summary = RunBenchmark(o, method, MakeBackendFactory(method), store);
  ASSERT_EQ(summary.scored, 1u);
  const SequenceRecord r = store.Sequences(summary.run_id).at(0);
  ASSERT_EQ(r.status, SequenceStatus::kOk) << r.reason;
  EXPECT_TRUE(r.privileged);
  EXPECT_EQ(r.alignment, "per-frame-scale");
  EXPECT_EQ(r.segments, 14u);
  ASSERT_TRUE(r.scores.t_err && r.scores.r_err && r.scores.ate);
  std::cout << "classical through the runner, KITTI 06 frames 0-50: t_err " << *r.scores.t_err << " %, r_err " << *r.scores.r_err
            << " deg/100m, ATE " << *r.scores.ate << " m, " << r.frames_per_s << " frames/s\n";
  // The backend test measured t_err 0.76 %, r_err 2.05 deg/100 m on these
  // frames; the runner must hand over the same images and score the same.
  EXPECT_LT(*r.scores.t_err, 2.0);
  EXPECT_LT(*r.scores.r_err, 5.0);
  EXPECT_LT(*r.scores.ate, 1.0);
}

// A KITTI odometry layout for a sequence whose images are never decoded (the
// methods below score trajectory files): every frame is one real KITTI 06
// frame, times at 10 Hz, GT from `poses`.
fs::path PoseOnlyKittiLayout(const std::string& name, const std::string& id, const fs::path& poses) {
  const fs::path fixture = testing::FixturesDir() / "kitti" / "seq06_first51";
  const Trajectory gt = ReadTrajectory(poses, TrajectoryFormat::kKitti);
  const fs::path root = testing::MakeTempDir(name);
  const fs::path seq = root / "sequences" / id;
  fs::create_directories(seq / "image_0");
  fs::create_directories(root / "poses");
  std::ofstream times(seq / "times.txt");
  // One copy inside the root (a link out of it is refused), hard-linked as
  // every frame: files of the dataset, one frame of disk however many.
  const fs::path first = seq / "image_0" / "000000.png";
  fs::copy_file(fixture / "image_l" / "000000.png", first);
  for (std::size_t i = 0; i < gt.size(); ++i) {
    char file[32];
    std::snprintf(file, sizeof file, "%06zu.png", i);
    if (i > 0) fs::create_hard_link(first, seq / "image_0" / file);
    times << static_cast<double>(i) * 0.1 << "\n";
  }
  times.close();
  fs::copy_file(fixture / "calib.txt", seq / "calib.txt");
  fs::copy_file(poses, root / "poses" / (id + ".txt"));
  return root;
}

struct PredictionRun {
  SequenceRecord record;
  Trajectory gt, estimate;
};

PredictionRun ScorePredictions(const fs::path& root, const MethodManifest& method, const fs::path& predictions) {
  RunOptions o = Options(root);
  o.predictions_dir = predictions;
  ResultsStore store(testing::MakeTempDir("runner_predictions_db") / "results.db");
  const RunSummary summary = RunBenchmark(o, method, MakeBackendFactory(method), store);
  PredictionRun out;
  out.record = store.Sequences(summary.run_id).at(0);
  if (out.record.status == SequenceStatus::kOk) {
    out.gt = store.LoadTrajectory(summary.run_id, out.record.sequence_id, "gt");
    out.estimate = store.LoadTrajectory(summary.run_id, out.record.sequence_id, "estimate");
  }
  return out;
}

// The published TartanVO KITTI 10 trajectory (castacks/tartanvo results/,
// 7 columns, NED axes) scored through methods/tartanvo.json: as the paper's
// grey row (per-frame GT scale, privileged), and re-scored from the store
// after an SE(3) alignment, which must give TartanVO's own ATE 11.8605 m.
// SE(3) ATE does not see whether the axes were converted (the alignment
// absorbs any fixed rotation of the positions); t_err does, because segment
// errors compare motions in the camera's own axes. So the same file read as
// if it were in camera axes must keep that ATE but score a t_err off by an
// order of magnitude.
TEST(Predictions, TartanVoKitti10ThroughItsManifestGivesThePublishedSe3Ate) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const fs::path root = PoseOnlyKittiLayout("runner_tartanvo10", "10", kitti / "poses" / "10.txt");
  const fs::path predictions = testing::MakeTempDir("runner_tartanvo10_predictions");
  fs::create_symlink(kitti / "estimates" / "10_tartanvo_tum.txt", predictions / "10.txt");

  const MethodManifest method = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "tartanvo.json");
  EXPECT_EQ(method.prediction_axes, Axes::kNed);
  const PredictionRun ned = ScorePredictions(root, method, predictions);
  ASSERT_EQ(ned.record.status, SequenceStatus::kOk) << ned.record.reason;
  EXPECT_EQ(ned.record.frames, 1201u);
  EXPECT_TRUE(ned.record.privileged);
  EXPECT_EQ(ned.record.alignment, "per-frame-scale");
  ASSERT_TRUE(ned.record.scores.t_err && ned.record.scores.r_err && ned.record.scores.ate);
  const SequenceEvaluation se3 = EvaluateSequence(ned.gt, ned.estimate, ZeroVoProtocol(), Alignment::kSe3, "10");
  std::cout << "tartanvo KITTI 10 through methods/tartanvo.json: per-frame scale t_err " << *ned.record.scores.t_err
            << " %, r_err " << *ned.record.scores.r_err << " deg/100m, ATE " << *ned.record.scores.ate << " m; SE(3) ATE "
            << *se3.scores.ate << " m, t_err " << *se3.scores.t_err << " %\n";
  EXPECT_NEAR(*se3.scores.ate, 11.8605, 0.5e-4);

  MethodManifest camera_axes = method;
  camera_axes.prediction_axes = Axes::kRdf;
  const PredictionRun rdf = ScorePredictions(root, camera_axes, predictions);
  ASSERT_EQ(rdf.record.status, SequenceStatus::kOk) << rdf.record.reason;
  const SequenceEvaluation rdf_se3 = EvaluateSequence(rdf.gt, rdf.estimate, ZeroVoProtocol(), Alignment::kSe3, "10");
  std::cout << "the same file read as camera axes: per-frame scale t_err " << *rdf.record.scores.t_err << " %, SE(3) ATE "
            << *rdf_se3.scores.ate << " m\n";
  EXPECT_NEAR(*rdf_se3.scores.ate, 11.8605, 0.5e-4);
  EXPECT_GT(*rdf.record.scores.t_err, 10.0 * *ned.record.scores.t_err);
  // Issue 11: the wrong axes are said, the right ones are not.
  EXPECT_FALSE(ned.record.metadata.contains(kAxesWarningKey)) << ned.record.metadata.dump();
  ASSERT_TRUE(rdf.record.metadata.contains(kAxesWarningKey));
  const std::string warning = rdf.record.metadata[kAxesWarningKey].get<std::string>();
  EXPECT_NE(warning.find("moves mostly along its x axis and the ground truth along its z axis, read as rdf"),
            std::string::npos) << warning;
  EXPECT_NE(warning.find("ned"), std::string::npos) << warning;
}

// DPVO's KITTI script stamps poses with the frame index (every 2nd frame
// with its default stride); dpvo.json says so, and the runner pairs by frame.
// Here the file holds GT poses at frames 0, 2, ..., 50 of the KITTI 06
// fixture, so every error is 0; a fractional stamp is an error naming the file.
TEST(Predictions, FrameIndexStampsPairByFrame) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path poses = testing::FixturesDir() / "kitti" / "seq06_first51" / "poses.txt";
  const fs::path root = PoseOnlyKittiLayout("runner_dpvo06", "06", poses);
  const Trajectory gt = ReadTrajectory(poses, TrajectoryFormat::kKitti);
  const fs::path predictions = testing::MakeTempDir("runner_dpvo06_predictions");
  Trajectory every_second;
  for (std::size_t i = 0; i < gt.size(); i += 2) {
    every_second.poses.push_back(gt.poses[i]);
    every_second.t_ns.push_back(static_cast<std::int64_t>(i) * 1'000'000'000);
  }
  WriteTrajectory(predictions / "06.txt", every_second, TrajectoryFormat::kTum);
  const MethodManifest method = ReadMethodManifest(fs::path(VO_BENCH_SOURCE_DIR) / "methods" / "dpvo.json");
  EXPECT_EQ(method.prediction_stamps, PredictionStamps::kFrameIndex);
  const PredictionRun run = ScorePredictions(root, method, predictions);
  ASSERT_EQ(run.record.status, SequenceStatus::kOk) << run.record.reason;
  ASSERT_EQ(run.estimate.size(), 26u);
  EXPECT_EQ(run.estimate.frame_ids.back(), 50);
  // Not exactly 0: the TUM file's quaternions make the GT's 7-digit rotations
  // orthonormal, which moves the chained positions by ~1e-8 m.
  EXPECT_LT(*run.record.scores.ate, 1e-6);

  std::ofstream(predictions / "06.txt") << "0 0 0 0 0 0 0 1\n0.5 0 0 1 0 0 0 1\n";
  const PredictionRun bad = ScorePredictions(root, method, predictions);
  EXPECT_EQ(bad.record.status, SequenceStatus::kFailed);
  EXPECT_EQ(bad.record.reason, "input: " + (predictions / "06.txt").string() +
                                   ": pose 2 has stamp 0.500000000; expected a frame index (method dpvo says "
                                   "\"stamps\": \"frame_index\")");
}

}  // namespace
}  // namespace vo
