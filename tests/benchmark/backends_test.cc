#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "benchmark/backends/classical_backend.h"
#include "benchmark/backends/oracle_backend.h"
#include "benchmark/backends/process_backend.h"
#include "benchmark/backends/shared_library_backend.h"
#include "loaders/kitti_odometry.h"
#include "util/input_error.h"
#include "metrics/protocol.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

Sequence SequenceFrom(const Trajectory& gt, const std::string& id) {
  Sequence sequence;
  sequence.dataset = "synthetic";
  sequence.id = id;
  sequence.has_gt = true;
  sequence.camera = Camera{640, 480, 500, 500, 320, 240, CameraProvenance::kCalibrated};
  for (std::size_t i = 0; i < gt.size(); ++i) {
    Frame frame;
    frame.index = static_cast<std::int64_t>(i);
    frame.t_ns = static_cast<std::int64_t>(i) * 100'000'000;
    frame.image_path = "/nonexistent/" + std::to_string(i) + ".png";
    frame.T_world_cam = gt.poses[i];
    sequence.frames.push_back(frame);
  }
  return sequence;
}

// Runs one sequence through a backend: the relative poses of frames 1..N-1.
std::vector<Rigid3d> RunSequence(Backend& backend, const Sequence& sequence, bool pass_gt) {
  SequenceBegin begin;
  begin.sequence_id = sequence.id;
  begin.width = sequence.camera.width;
  begin.height = sequence.camera.height;
  begin.rate_hz = 10;
  begin.camera = sequence.camera;
  begin.camera_height = sequence.camera_height;
  begin.sequence = pass_gt ? &sequence : nullptr;
  backend.BeginSequence(begin);
  std::vector<Rigid3d> relative;
  for (const Frame& frame : sequence.frames) {
    FrameInput input;
    input.index = frame.index;
    input.t_ns = frame.t_ns;
    input.image_path = frame.image_path;
    const std::optional<Rigid3d> pose = backend.ProcessFrame(input);
    EXPECT_EQ(pose.has_value(), frame.index != sequence.frames.front().index) << "frame " << frame.index;
    if (pose) relative.push_back(*pose);
  }
  backend.EndSequence();
  return relative;
}

double MaxDifference(const std::vector<Rigid3d>& a, const std::vector<Rigid3d>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    worst = std::max(worst, (a[i].ToMatrix3x4() - b[i].ToMatrix3x4()).cwiseAbs().maxCoeff());
  }
  return worst;
}

OracleOptions NoisyOptions() {
  OracleOptions options;
  options.seed = 20250611;
  options.rotation_sigma_rad = 0.002;
  options.translation_sigma_m = 0.03;
  options.scale = 1.07;
  options.yaw_drift_rad = 0.0005;
  return options;
}

TEST(OracleNoise, SplitMix64MatchesTheReferenceSequence) {
  // The first outputs of the reference splitmix64.c seeded with 0.
  EXPECT_EQ(SplitMix64At(0, 0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(SplitMix64At(0, 1), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(SplitMix64At(0, 2), 0x06C45D188009454Full);
  // Uniform: (x >> 12 + 0.5) 2^-52.
  EXPECT_EQ(OracleUniform(0, 0), (static_cast<double>(0xE220A8397B1DCDAFull >> 12) + 0.5) / 4503599627370496.0);
}

TEST(OracleNoise, NormalsHaveUnitVarianceAndZeroMean) {
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double x = OracleNormal(7, static_cast<std::uint64_t>(k));
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);  // 4.5 sigma of the mean's spread
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

TEST(OracleBackend, ZeroNoiseChainsBackToGroundTruth) {
  const Trajectory gt = RandomDrive(300, 5);
  const Sequence sequence = SequenceFrom(gt, "drive");
  auto oracle = MakeOracleBackend(OracleOptions{});
  EXPECT_EQ(oracle->scale(), TranslationScale::kMetric);
  const Trajectory chained = ChainRelativePoses(RunSequence(*oracle, sequence, true));
  const Trajectory rebased = RebasedOnFirstFrame(gt);
  ASSERT_EQ(chained.size(), gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    ASSERT_LT((chained.poses[i].ToMatrix3x4() - rebased.poses[i].ToMatrix3x4()).cwiseAbs().maxCoeff(), 1e-9) << i;
  }
  // Zero noise is GT exactly, metric by metric.
  const SequenceEvaluation eval = EvaluateSequence(rebased, chained, ZeroVoProtocol(), Alignment::kNone);
  ASSERT_TRUE(eval.scores.t_err && eval.scores.r_err && eval.scores.ate);
  EXPECT_LT(*eval.scores.t_err, 1e-9);
  // acos near 1 floors RotationAngle at ~1e-8 rad for exact rotations: r_err cannot reach 1e-9.
  EXPECT_LT(*eval.scores.r_err, 1e-3);
  EXPECT_LT(*eval.scores.ate, 1e-9);
}

TEST(OracleBackend, ScaleBiasAndYawDriftAreExact) {
  const Trajectory gt = RandomDrive(40, 9);
  const Sequence sequence = SequenceFrom(gt, "drive");
  OracleOptions options;
  options.scale = 1.5;
  options.yaw_drift_rad = 0.01;
  auto oracle = MakeOracleBackend(options);
  const std::vector<Rigid3d> relative = RunSequence(*oracle, sequence, true);
  const std::vector<Rigid3d> truth = RelativePoses(gt);
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((relative[i].translation - 1.5 * truth[i].translation).norm(), 1e-12) << i;
    EXPECT_LT((relative[i].rotation - truth[i].rotation * yaw).cwiseAbs().maxCoeff(), 1e-12) << i;
  }
}

TEST(OracleBackend, NoiseHasTheStatedSizeAndIsDeterministic) {
  const Trajectory gt = StraightDrive(4001, 1.0);
  const Sequence sequence = SequenceFrom(gt, "straight");
  OracleOptions options;
  options.seed = 3;
  options.rotation_sigma_rad = 0.01;
  options.translation_sigma_m = 0.1;
  auto oracle = MakeOracleBackend(options);
  const std::vector<Rigid3d> relative = RunSequence(*oracle, sequence, true);
  double angle = 0, t2 = 0;
  for (const Rigid3d& pose : relative) {
    angle += RotationAngle(pose.rotation);                                // GT rotation is I
    t2 += (pose.translation - Eigen::Vector3d(0, 0, 1)).squaredNorm();  // GT step is 1 m forward
  }
  const double n = static_cast<double>(relative.size());
  // |w| of an isotropic Gaussian is sigma * chi(3): mean 2 sqrt(2/pi) sigma.
  EXPECT_NEAR(angle / n, 0.01 * 2 * std::sqrt(2 / M_PI), 0.01 * 0.05);
  EXPECT_NEAR(t2 / n, 3 * 0.1 * 0.1, 3 * 0.01 * 0.06);
  // Same seed, same numbers; another seed, other numbers.
  auto again = MakeOracleBackend(options);
  EXPECT_EQ(MaxDifference(RunSequence(*again, sequence, true), relative), 0.0);
  options.seed = 4;
  auto other = MakeOracleBackend(options);
  EXPECT_GT(MaxDifference(RunSequence(*other, sequence, true), relative), 1e-3);
}

// FNV-1a-64 test vectors (Fowler/Noll/Vo): "" -> 0xcbf29ce484222325, "a" -> 0xaf63dc4c8601ec8c.
TEST(OracleNoise, SequenceSeedIsTheSeedXorFnv1aOfTheId) {
  EXPECT_EQ(OracleSequenceSeed(0, ""), 0xcbf29ce484222325ull);
  EXPECT_EQ(OracleSequenceSeed(0, "a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(OracleSequenceSeed(5, "a"), 0xaf63dc4c8601ec8cull ^ 5u);
}

// Each sequence draws its own noise, the same whatever runs before it.
TEST(OracleBackend, NoiseDependsOnTheSequenceIdNotOnTheOrder) {
  const Trajectory gt = StraightDrive(50, 1.0);
  const Sequence a = SequenceFrom(gt, "00"), b = SequenceFrom(gt, "01");
  auto oracle = MakeOracleBackend(NoisyOptions());
  const std::vector<Rigid3d> a_first = RunSequence(*oracle, a, true);
  const std::vector<Rigid3d> b_second = RunSequence(*oracle, b, true);
  EXPECT_GT(MaxDifference(a_first, b_second), 1e-3);
  auto fresh = MakeOracleBackend(NoisyOptions());
  EXPECT_EQ(MaxDifference(RunSequence(*fresh, b, true), b_second), 0.0);
  EXPECT_EQ(MaxDifference(RunSequence(*fresh, a, true), a_first), 0.0);
}

TEST(OracleBackend, RefusesSequencesWithoutGroundTruth) {
  const Sequence sequence = SequenceFrom(StraightDrive(3, 1.0), "s");
  auto oracle = MakeOracleBackend(OracleOptions{});
  SequenceBegin begin;
  begin.sequence_id = "s";
  try {
    oracle->BeginSequence(begin);
    FAIL() << "expected BackendError";
  } catch (const BackendError& error) {
    EXPECT_EQ(error.kind(), BackendFailure::kError);
    EXPECT_NE(std::string(error.what()).find("no ground truth"), std::string::npos);
  }
}

TEST(OracleBackend, ParsesOptionsAndRejectsBadOnes) {
  const OracleOptions options = ParseOracleOptions(
      {{"seed", "18446744073709551615"}, {"rotation_sigma", "0.001"}, {"translation_sigma", "0.05"},
       {"scale", "1.1"}, {"yaw_drift", "-0.0002"}});
  EXPECT_EQ(options.seed, 18446744073709551615ull);
  EXPECT_EQ(options.rotation_sigma_rad, 0.001);
  EXPECT_EQ(options.translation_sigma_m, 0.05);
  EXPECT_EQ(options.scale, 1.1);
  EXPECT_EQ(options.yaw_drift_rad, -0.0002);
  EXPECT_THROW(ParseOracleOptions({{"sigma", "1"}}), InputError);
  EXPECT_THROW(ParseOracleOptions({{"scale", "1.1x"}}), InputError);
  EXPECT_THROW(ParseOracleOptions({{"scale", "0"}}), InputError);
  EXPECT_THROW(ParseOracleOptions({{"seed", "-1"}}), InputError);
  EXPECT_THROW(ParseOracleOptions({{"rotation_sigma", "-0.1"}}), InputError);
  try {
    ParseOracleOptions({{"rotaton_sigma", "1"}}, "methods/oracle.json");
  } catch (const InputError& error) {
    EXPECT_EQ(std::string(error.what()).rfind("methods/oracle.json: unknown oracle option 'rotaton_sigma'", 0), 0u)
        << error.what();
  }
}

TEST(BackendStrings, NamesTheKindsAsStored) {
  EXPECT_EQ(ToString(TranslationScale::kMetric), "metric");
  EXPECT_EQ(ToString(TranslationScale::kUpToScale), "up-to-scale");
  EXPECT_EQ(ToString(BackendFailure::kCrashed), "crashed");
  EXPECT_EQ(ToString(BackendFailure::kTimeout), "timeout");
  EXPECT_EQ(ToString(BackendFailure::kProtocol), "protocol");
  EXPECT_EQ(ToString(BackendFailure::kInvalidPose), "invalid_pose");
  EXPECT_EQ(ToString(BackendFailure::kError), "error");
}

// ---- shared library ----

std::filesystem::path WriteGt(const Trajectory& gt, const std::string& name) {
  const std::filesystem::path path = testing::MakeTempDir(name) / "poses.txt";
  WriteTrajectory(path, gt, TrajectoryFormat::kKitti);
  return path;
}

std::string PluginConfig(const std::filesystem::path& gt, const OracleOptions& o) {
  std::ostringstream config;
  config.precision(17);
  config << "{\"gt_path\": \"" << gt.string() << "\", \"seed\": " << o.seed << ", \"rotation_sigma\": "
         << o.rotation_sigma_rad << ", \"translation_sigma\": " << o.translation_sigma_m << ", \"scale\": " << o.scale
         << ", \"yaw_drift\": " << o.yaw_drift_rad << "}";
  return config.str();
}

TEST(SharedLibraryBackend, ExamplePluginGivesTheOraclesNumbers) {
  const Trajectory gt = RandomDrive(200, 11);
  const Sequence sequence = SequenceFrom(gt, "drive");
  const std::filesystem::path gt_path = WriteGt(gt, "plugin_gt");
  // What the plugin reads back from the file is what the oracle sees.
  const Sequence from_file = SequenceFrom(ReadTrajectory(gt_path), "drive");
  auto oracle = MakeOracleBackend(NoisyOptions());
  const std::vector<Rigid3d> expected = RunSequence(*oracle, from_file, true);

  auto plugin = LoadSharedLibraryBackend(VO_EXAMPLE_PLUGIN, PluginConfig(gt_path, NoisyOptions()));
  EXPECT_EQ(plugin->name(), "example_oracle");
  EXPECT_EQ(plugin->scale(), TranslationScale::kMetric);
  const std::vector<Rigid3d> got = RunSequence(*plugin, sequence, false);
  EXPECT_LT(MaxDifference(got, expected), 1e-12);
  // A second sequence on the same handle starts afresh.
  EXPECT_LT(MaxDifference(RunSequence(*plugin, sequence, false), expected), 1e-12);
}

template <typename Error>
std::string ErrorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(SharedLibraryBackend, ClearErrorsForBrokenLibraries) {
  const std::string missing = ErrorOf<InputError>([] { LoadSharedLibraryBackend("/nonexistent/plugin.so"); });
  EXPECT_EQ(missing, "/nonexistent/plugin.so: plugin library not found; expected a shared library file (.so)");
  const std::string no_entry = ErrorOf<InputError>([] { LoadSharedLibraryBackend(VO_EXAMPLE_PLUGIN_NO_ENTRY); });
  EXPECT_NE(no_entry.find("symbol vo_bench_plugin_v1 not found"), std::string::npos) << no_entry;
  const std::string abi = ErrorOf<InputError>([] { LoadSharedLibraryBackend(VO_EXAMPLE_PLUGIN_ABI99); });
  EXPECT_NE(abi.find("plugin ABI version 99; expected 1"), std::string::npos) << abi;
  const std::filesystem::path not_a_library = testing::MakeTempDir("plugin_text") / "plugin.so";
  std::ofstream(not_a_library) << "not an ELF file\n";
  const std::string bad = ErrorOf<InputError>([&] { LoadSharedLibraryBackend(not_a_library); });
  EXPECT_NE(bad.find("dlopen failed"), std::string::npos) << bad;
  // create() failing reports the plugin's own message.
  try {
    LoadSharedLibraryBackend(VO_EXAMPLE_PLUGIN, "{\"seed\": 1}");
    FAIL() << "expected BackendError";
  } catch (const BackendError& error) {
    EXPECT_EQ(error.kind(), BackendFailure::kError);
    EXPECT_NE(std::string(error.what()).find("config: gt_path is required"), std::string::npos) << error.what();
  }
  // A frame the plugin has no pose for: its last_error text arrives.
  const std::filesystem::path gt_path = WriteGt(StraightDrive(3, 1.0), "plugin_short");
  auto plugin = LoadSharedLibraryBackend(VO_EXAMPLE_PLUGIN, PluginConfig(gt_path, OracleOptions{}));
  const std::string frame_error = ErrorOf<BackendError>([&] {
    RunSequence(*plugin, SequenceFrom(StraightDrive(5, 1.0), "longer"), false);
  });
  EXPECT_NE(frame_error.find("frame 3 has no GT pose (the file has 3)"), std::string::npos) << frame_error;
}

// ---- external process ----

bool HavePython() { return std::system("python3 -c 'import json' > /dev/null 2>&1") == 0; }

TEST(ProcessBackend, PythonExampleGivesTheOraclesNumbers) {
  if (!HavePython()) GTEST_SKIP() << "python3 is not installed";
  const Trajectory gt = RandomDrive(200, 12);
  const std::filesystem::path gt_path = WriteGt(gt, "python_gt");
  const Sequence from_file = SequenceFrom(ReadTrajectory(gt_path), "drive");
  const OracleOptions o = NoisyOptions();
  auto oracle = MakeOracleBackend(o);
  const std::vector<Rigid3d> expected = RunSequence(*oracle, from_file, true);

  auto number = [](double value) {
    std::ostringstream s;
    s.precision(17);
    s << value;
    return s.str();
  };
  ProcessOptions options;
  std::vector<std::string> stderr_lines;
  options.on_stderr_line = [&](const std::string& line) { stderr_lines.push_back(line); };
  ProcessBackend backend({"python3", std::string(VO_PYTHON_DIR) + "/example_oracle_backend.py", gt_path.string(),
                          "--seed", std::to_string(o.seed), "--rotation-sigma", number(o.rotation_sigma_rad),
                          "--translation-sigma", number(o.translation_sigma_m), "--scale", number(o.scale),
                          "--yaw-drift", number(o.yaw_drift_rad)},
                         options);
  EXPECT_EQ(backend.name(), "example_oracle_py");
  EXPECT_EQ(backend.scale(), TranslationScale::kMetric);
  const Sequence sequence = SequenceFrom(gt, "drive");
  EXPECT_LT(MaxDifference(RunSequence(backend, sequence, false), expected), 1e-12);
  EXPECT_LT(MaxDifference(RunSequence(backend, sequence, false), expected), 1e-12);
  EXPECT_EQ(backend.stats().starts, 1u);
  EXPECT_EQ(backend.stats().frames, 400u);
}

// A /bin/sh backend that shakes hands, answers frame 0 and then does `fault`
// on frame 1.
std::vector<std::string> FaultScript(const std::string& name, const std::string& fault,
                                     const std::string& preamble = "") {
  const std::filesystem::path path = testing::MakeTempDir("fault_" + name) / (name + ".sh");
  std::ofstream(path) << preamble << "read -r hello\n"
                      << "echo '{\"type\":\"hello\",\"protocol\":1,\"name\":\"" << name
                      << "\",\"translation\":\"metric\"}'\n"
                      << "read -r begin\nread -r f0\necho '{\"type\":\"pose\",\"index\":0,\"T\":null}'\n"
                      << "read -r f1\n"
                      << fault << "\n";
  return {"/bin/sh", path.string()};
}

ProcessOptions ShortTimeouts() {
  ProcessOptions options;
  options.startup_timeout = std::chrono::milliseconds(5000);
  options.frame_timeout = std::chrono::milliseconds(300);
  options.kill_grace = std::chrono::milliseconds(200);
  return options;
}

// Runs two frames; returns the failure of frame 1.
BackendError FrameOneFailure(const std::vector<std::string>& argv, const ProcessOptions& options = ShortTimeouts()) {
  ProcessBackend backend(argv, options);
  const Sequence sequence = SequenceFrom(StraightDrive(3, 1.0), "s");
  try {
    RunSequence(backend, sequence, false);
  } catch (const BackendError& error) {
    EXPECT_EQ(backend.pid(), -1) << "the failed child must be stopped";
    return error;
  }
  ADD_FAILURE() << "expected a BackendError";
  return BackendError(BackendFailure::kError, "none");
}

TEST(ProcessBackend, CrashIsReportedWithTheSignal) {
  const BackendError error = FrameOneFailure(FaultScript("crash", "echo 'about to crash' >&2\nkill -SEGV $$"));
  EXPECT_EQ(error.kind(), BackendFailure::kCrashed);
  const std::string what = error.what();
  EXPECT_NE(what.find("crash: was killed by signal 11"), std::string::npos) << what;
  EXPECT_NE(what.find("[last stderr line: about to crash]"), std::string::npos) << what;
}

TEST(ProcessBackend, EarlyExitIsReportedWithTheStatus) {
  const BackendError error = FrameOneFailure(FaultScript("early", "exit 3"));
  EXPECT_EQ(error.kind(), BackendFailure::kCrashed);
  EXPECT_NE(std::string(error.what()).find("exited with status 3 while vo-bench waited for the reply to frame 1"),
            std::string::npos)
      << error.what();
}

TEST(ProcessBackend, HangIsStoppedByTheFrameTimeout) {
  const auto start = std::chrono::steady_clock::now();
  const BackendError error = FrameOneFailure(FaultScript("hang", "sleep 60"));
  EXPECT_EQ(error.kind(), BackendFailure::kTimeout);
  EXPECT_NE(std::string(error.what()).find("no answer to the reply to frame 1 within the timeout"), std::string::npos)
      << error.what();
  // Not a timing assertion on speed, a check that the 60 s sleep was killed, not awaited.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
}

TEST(ProcessBackend, HangIsStoppedByTheSequenceTimeout) {
  ProcessOptions options = ShortTimeouts();
  options.frame_timeout = std::chrono::milliseconds(20000);
  options.sequence_timeout = std::chrono::milliseconds(300);
  const BackendError error = FrameOneFailure(FaultScript("slow", "sleep 60"), options);
  EXPECT_EQ(error.kind(), BackendFailure::kTimeout);
  EXPECT_NE(std::string(error.what()).find("sequence timeout (300 ms)"), std::string::npos) << error.what();
}

TEST(ProcessBackend, GarbageIsAProtocolError) {
  const BackendError error = FrameOneFailure(FaultScript("garbage", "echo 'loss=0.31 step=1'\nsleep 60"));
  EXPECT_EQ(error.kind(), BackendFailure::kProtocol);
  EXPECT_NE(std::string(error.what()).find("frame 1: the reply is not JSON: 'loss=0.31 step=1'"), std::string::npos)
      << error.what();
}

TEST(ProcessBackend, NonFinitePosesAreInvalid) {
  const BackendError nan = FrameOneFailure(
      FaultScript("nan", "echo '{\"type\":\"pose\",\"index\":1,\"T\":[NaN,0,0,0,0,1,0,0,0,0,1,0]}'\nsleep 60"));
  EXPECT_EQ(nan.kind(), BackendFailure::kInvalidPose);
  EXPECT_NE(std::string(nan.what()).find("non-finite"), std::string::npos) << nan.what();
  // What python/vo_bench_backend.py sends for a NaN: null.
  const BackendError null = FrameOneFailure(
      FaultScript("null", "echo '{\"type\":\"pose\",\"index\":1,\"T\":[1,0,0,0,0,1,0,0,0,0,1,null]}'\nsleep 60"));
  EXPECT_EQ(null.kind(), BackendFailure::kInvalidPose);
  EXPECT_NE(std::string(null.what()).find("T[11] = null is not a finite number"), std::string::npos) << null.what();
  const BackendError skew = FrameOneFailure(
      FaultScript("skew", "echo '{\"type\":\"pose\",\"index\":1,\"T\":[2,0,0,0,0,1,0,0,0,0,1,0]}'\nsleep 60"));
  EXPECT_EQ(skew.kind(), BackendFailure::kInvalidPose);
  EXPECT_NE(std::string(skew.what()).find("not a rotation"), std::string::npos) << skew.what();
}

TEST(ProcessBackend, ErrorRepliesKeepTheChild) {
  ProcessBackend backend(FaultScript("error", "echo '{\"type\":\"error\",\"message\":\"CUDA out of memory\"}'\nsleep 60"),
                         ShortTimeouts());
  const int pid = backend.pid();
  try {
    RunSequence(backend, SequenceFrom(StraightDrive(3, 1.0), "s"), false);
    FAIL() << "expected BackendError";
  } catch (const BackendError& error) {
    EXPECT_EQ(error.kind(), BackendFailure::kError);
    EXPECT_EQ(std::string(error.what()), "error: frame 1: CUDA out of memory");
  }
  EXPECT_EQ(backend.pid(), pid);
}

TEST(ProcessBackend, WrongAnswersAreProtocolErrors) {
  const BackendError index = FrameOneFailure(
      FaultScript("index", "echo '{\"type\":\"pose\",\"index\":7,\"T\":[1,0,0,0,0,1,0,0,0,0,1,0]}'\nsleep 60"));
  EXPECT_EQ(index.kind(), BackendFailure::kProtocol);
  EXPECT_NE(std::string(index.what()).find("the reply's index is 7"), std::string::npos) << index.what();
  const BackendError null_t =
      FrameOneFailure(FaultScript("nullt", "echo '{\"type\":\"pose\",\"index\":1,\"T\":null}'\nsleep 60"));
  EXPECT_EQ(null_t.kind(), BackendFailure::kProtocol);
}

TEST(ProcessBackend, HandshakeFailures) {
  const std::filesystem::path dir = testing::MakeTempDir("handshake");
  std::ofstream(dir / "banner.sh") << "read -r hello\necho 'Loading checkpoint...'\nsleep 60\n";
  std::ofstream(dir / "v2.sh") << "read -r hello\necho '{\"type\":\"hello\",\"protocol\":2,\"translation\":\"metric\"}'\n"
                                  "sleep 60\n";
  std::ofstream(dir / "silent.sh") << "sleep 60\n";
  const std::string banner =
      ErrorOf<BackendError>([&] { ProcessBackend b({"/bin/sh", (dir / "banner.sh").string()}, ShortTimeouts()); });
  EXPECT_NE(banner.find("expected a hello message, got a line that is not JSON: 'Loading checkpoint...'"),
            std::string::npos)
      << banner;
  const std::string v2 =
      ErrorOf<BackendError>([&] { ProcessBackend b({"/bin/sh", (dir / "v2.sh").string()}, ShortTimeouts()); });
  EXPECT_NE(v2.find("hello speaks protocol 2; vo-bench speaks protocol 1"), std::string::npos) << v2;
  ProcessOptions quick = ShortTimeouts();
  quick.startup_timeout = std::chrono::milliseconds(300);
  try {
    ProcessBackend b({"/bin/sh", (dir / "silent.sh").string()}, quick);
    FAIL() << "expected a timeout";
  } catch (const BackendError& error) {
    EXPECT_EQ(error.kind(), BackendFailure::kTimeout);
  }
  try {
    ProcessBackend b({"/nonexistent/method"}, ShortTimeouts());
    FAIL() << "expected BackendError";
  } catch (const BackendError& error) {
    EXPECT_EQ(error.kind(), BackendFailure::kError);
    EXPECT_EQ(std::string(error.what()), "cannot start '/nonexistent/method': No such file or directory (the method's command)");
  }
}

TEST(ProcessBackend, StderrGoesToTheLogAndTheNextSequenceRestartsTheChild) {
  const std::filesystem::path log = testing::MakeTempDir("stderr_log") / "run.log";
  ProcessOptions options = ShortTimeouts();
  options.stderr_log = log;
  std::vector<std::string> lines;
  options.on_stderr_line = [&](const std::string& line) { lines.push_back(line); };
  ProcessBackend backend(FaultScript("flaky", "kill -SEGV $$", "echo 'model loaded' >&2\n"), options);
  const Sequence sequence = SequenceFrom(StraightDrive(3, 1.0), "s");
  for (int run = 0; run < 2; ++run) {
    try {
      RunSequence(backend, sequence, false);
      ADD_FAILURE() << "expected a crash";
    } catch (const BackendError& error) {
      EXPECT_EQ(error.kind(), BackendFailure::kCrashed);
    }
  }
  EXPECT_EQ(backend.stats().starts, 2u);
  EXPECT_EQ(lines, (std::vector<std::string>{"model loaded", "model loaded"}));
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  // The first child spoke at start-up, before any sequence; the restarted
  // one for sequence "s".
  EXPECT_EQ(text.str(), "model loaded\n[s] model loaded\n");
}

// ---- classical, on the real KITTI 06 frames ----

struct KittiClip {
  Sequence sequence;
  Trajectory gt;
};

KittiClip LoadKitti06Clip() {
  const std::filesystem::path dir = testing::FixturesDir() / "kitti" / "seq06_first51";
  KittiClip clip;
  clip.gt = ReadTrajectory(dir / "poses.txt", TrajectoryFormat::kKitti);
  std::ifstream calib(dir / "calib.txt");
  std::string first_line;
  std::getline(calib, first_line);
  std::istringstream p0(first_line);
  double p[12];
  for (double& value : p) p0 >> value;
  clip.sequence = SequenceFrom(clip.gt, "06");
  clip.sequence.dataset = "kitti";
  clip.sequence.camera = Camera{1226, 370, p[0], p[5], p[2], p[6], CameraProvenance::kCalibrated};
  clip.sequence.camera_height = KittiCameraHeight();  // what the KITTI loaders set
  for (Frame& frame : clip.sequence.frames) {
    char name[16];
    std::snprintf(name, sizeof(name), "%06lld.png", static_cast<long long>(frame.index));
    frame.image_path = (dir / "image_l" / name).string();
  }
  return clip;
}

struct ClassicalScore {
  double mean_rotation_error_deg = 0;
  double max_rotation_error_deg = 0;
  double t_err_percent = 0;
  double r_err_deg_per_100m = 0;
  std::size_t segments = 0;
};

ClassicalScore ScoreClassical(const KittiClip& clip, const std::vector<Rigid3d>& relative) {
  const std::vector<Rigid3d> truth = RelativePoses(clip.gt);
  ClassicalScore score;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double e = RotationAngle(relative[i].rotation.transpose() * truth[i].rotation) * 180 / M_PI;
    score.mean_rotation_error_deg += e / static_cast<double>(truth.size());
    score.max_rotation_error_deg = std::max(score.max_rotation_error_deg, e);
  }
  Protocol protocol = ZeroVoProtocol();
  protocol.name = "zerovo-short";
  protocol.segments.lengths_m = {10, 20, 30, 40};
  const SequenceEvaluation eval =
      EvaluateSequence(clip.gt, ChainRelativePoses(relative), protocol, Alignment::kPerFrameScale, "06");
  EXPECT_TRUE(eval.privileged);
  EXPECT_TRUE(eval.scores.t_err.has_value());
  score.t_err_percent = eval.scores.t_err.value_or(1e9);
  score.r_err_deg_per_100m = eval.scores.r_err.value_or(1e9);
  score.segments = eval.segments;
  return score;
}

TEST(ClassicalBackend, Kitti06First51FramesWithCalibration) {
  VO_SKIP_WITHOUT_FIXTURES();
  const KittiClip clip = LoadKitti06Clip();
  auto backend = MakeClassicalBackend();
  EXPECT_EQ(backend->scale(), TranslationScale::kUpToScale);
  const std::vector<Rigid3d> relative = RunSequence(*backend, clip.sequence, false);
  ASSERT_EQ(relative.size(), 50u);
  for (const Rigid3d& step : relative) EXPECT_NEAR(step.translation.norm(), 1.0, 1e-9);
  const ClassicalScore score = ScoreClassical(clip, relative);
  const ClassicalStats& stats = backend->stats();
  std::cout << "classical KITTI 06 (0-50), GT intrinsics: t_err " << score.t_err_percent << " %, r_err "
            << score.r_err_deg_per_100m << " deg/100m over " << score.segments << " segments (10-40 m); rotation error "
            << "per frame mean " << score.mean_rotation_error_deg << " deg, max " << score.max_rotation_error_deg
            << " deg; fallbacks " << stats.fallbacks << ", refinements " << stats.refinements << ", mean inliers "
            << stats.mean_inliers << "\n";
  EXPECT_FALSE(backend->guessed_intrinsics());
  EXPECT_EQ(stats.fallbacks, 0u);
  EXPECT_GT(stats.refinements, 40u);
  EXPECT_EQ(score.segments, 14u);
  // Measured 2026-12-14: t_err 0.76 %, r_err 2.05 deg/100 m, rotation error
  // per frame mean 0.048 deg, max 0.16 deg, no fallbacks. Bounds with margin.
  EXPECT_LT(score.t_err_percent, 2.0);
  EXPECT_LT(score.r_err_deg_per_100m, 5.0);
  EXPECT_LT(score.mean_rotation_error_deg, 0.15);
  EXPECT_LT(score.max_rotation_error_deg, 0.5);
}

TEST(ClassicalBackend, Kitti06First51FramesWithoutIntrinsics) {
  VO_SKIP_WITHOUT_FIXTURES();
  const KittiClip clip = LoadKitti06Clip();
  auto backend = MakeClassicalBackend();
  Sequence no_camera = clip.sequence;
  SequenceBegin begin;
  begin.sequence_id = "06";
  begin.width = 1226;
  begin.height = 370;
  backend->BeginSequence(begin);
  std::vector<Rigid3d> relative;
  for (const Frame& frame : no_camera.frames) {
    FrameInput input;
    input.index = frame.index;
    input.image_path = frame.image_path;
    if (auto pose = backend->ProcessFrame(input)) relative.push_back(*pose);
  }
  EXPECT_TRUE(backend->guessed_intrinsics());
  backend->EndSequence();
  ASSERT_EQ(relative.size(), 50u);
  const ClassicalScore score = ScoreClassical(clip, relative);
  std::cout << "classical KITTI 06 (0-50), guessed f = 0.8 max(W,H): t_err " << score.t_err_percent << " %, r_err "
            << score.r_err_deg_per_100m << " deg/100m; rotation error per frame mean " << score.mean_rotation_error_deg
            << " deg, max " << score.max_rotation_error_deg << " deg; fallbacks " << backend->stats().fallbacks << "\n";
  // Measured: t_err 1.37 %, r_err 2.29 deg/100 m, rotation error mean 0.050 deg
  // (f guessed 981 px against the calibrated 707 px).
  EXPECT_LT(score.t_err_percent, 4.0);
  EXPECT_LT(score.mean_rotation_error_deg, 0.15);
}

TEST(ClassicalBackend, Kitti06TwoViewOnlyWithoutTheWindowAdjustment) {
  VO_SKIP_WITHOUT_FIXTURES();
  const KittiClip clip = LoadKitti06Clip();
  ClassicalOptions options;
  options.window = 0;  // essential matrix + recoverPose only
  auto backend = MakeClassicalBackend(options);
  const std::vector<Rigid3d> relative = RunSequence(*backend, clip.sequence, false);
  ASSERT_EQ(relative.size(), 50u);
  EXPECT_EQ(backend->stats().refinements, 0u);
  const ClassicalScore score = ScoreClassical(clip, relative);
  std::cout << "classical KITTI 06 (0-50), two-view only (window 0): t_err " << score.t_err_percent << " %, r_err "
            << score.r_err_deg_per_100m << " deg/100m; rotation error per frame mean " << score.mean_rotation_error_deg
            << " deg, max " << score.max_rotation_error_deg << " deg\n";
  // Measured: t_err 0.94 %, rotation error mean 0.102 deg, max 0.27 deg: the
  // window adjustment halves the per-frame rotation error.
  EXPECT_LT(score.t_err_percent, 2.5);
  EXPECT_LT(score.mean_rotation_error_deg, 0.3);
}

// classical-metric on the same 51 real frames, scored as the zerovo
// protocol scores a metric method: no alignment at all, the trajectory in
// metres from the road plane and KITTI's documented 1.65 m camera height.
TEST(ClassicalMetricBackend, Kitti06First51FramesInMetresFromTheCameraHeight) {
  VO_SKIP_WITHOUT_FIXTURES();
  const KittiClip clip = LoadKitti06Clip();
  ClassicalOptions options;
  options.metric = true;
  auto backend = MakeClassicalBackend(options);
  EXPECT_EQ(backend->scale(), TranslationScale::kMetric);
  const std::vector<Rigid3d> relative = RunSequence(*backend, clip.sequence, false);
  ASSERT_EQ(relative.size(), 50u);
  const SequenceEvaluation eval =
      EvaluateSequence(clip.gt, ChainRelativePoses(relative), ZeroVoProtocol(), Alignment::kNone, "06");
  EXPECT_FALSE(eval.privileged);
  ASSERT_TRUE(eval.scores.ate.has_value());
  ASSERT_TRUE(eval.scores.s_err.has_value());
  double estimated_length = 0;
  for (const Rigid3d& step : relative) estimated_length += step.translation.norm();
  const ClassicalStats& stats = backend->stats();
  std::cout << "classical-metric KITTI 06 (0-50), camera height 1.65 m: ATE " << *eval.scores.ate << " m, s_err "
            << *eval.scores.s_err << ", path " << estimated_length << " m (GT 59.86 m); ground fits "
            << stats.ground_fits << ", rejected " << stats.ground_rejected << ", unscaled steps "
            << stats.unscaled_steps << ", fallbacks " << stats.fallbacks << "\n";
  EXPECT_EQ(stats.fallbacks, 0u);
  EXPECT_GE(stats.ground_fits, 40u);
  EXPECT_LE(stats.unscaled_steps, 3u);
  // Measured 2026-12-16: ATE 1.00 m, s_err 0.055, path 59.25 m (1.0 % short),
  // 48 fits, 9 gated out. Bounds:
  // - s_err < 0.08: the per-frame step-length error; ZeroVO, the paper's
  //   best metric method, scores 0.07 on KITTI (Table 1), so a baseline
  //   without learning that stays below 0.08 is in the range of the learned
  //   ones; the margin over 0.055 covers other OpenCV/Ceres builds (RANSAC
  //   draws differ).
  // - ATE < 1.5 m (2.5 % of the 60 m path): a common scale error k gives an
  //   ATE of ~k x 30 m (the mean distance from the start), so this holds the
  //   scale to ~3 % together with the rotation drift the test above bounds.
  // - the path length within 5 % of GT: no drift of the unit over the clip.
  EXPECT_LT(*eval.scores.s_err, 0.08);
  EXPECT_LT(*eval.scores.ate, 1.5);
  EXPECT_NEAR(estimated_length / 59.86, 1.0, 0.05);
}

TEST(ClassicalMetricBackend, NeedsACameraHeight) {
  VO_SKIP_WITHOUT_FIXTURES();
  KittiClip clip = LoadKitti06Clip();
  clip.sequence.camera_height.reset();
  ClassicalOptions options;
  options.metric = true;
  auto backend = MakeClassicalBackend(options);
  SequenceBegin begin;
  begin.sequence_id = "06";
  begin.width = 1226;
  begin.height = 370;
  begin.camera = clip.sequence.camera;
  try {
    backend->BeginSequence(begin);
    ADD_FAILURE() << "expected a BackendError";
  } catch (const BackendError& e) {
    EXPECT_NE(std::string(e.what()).find("camera_height_m=METRES"), std::string::npos) << e.what();
  }
  // The option stands in for the dataset's height.
  options.camera_height_m = 1.65;
  auto given = MakeClassicalBackend(options);
  EXPECT_NO_THROW(given->BeginSequence(begin));
}

TEST(ClassicalBackend, ParsesOptions) {
  const ClassicalOptions options = ParseClassicalOptions({{"window", "7"}, {"huber_px", "2.5"}});
  EXPECT_EQ(options.window, 7);
  EXPECT_EQ(options.huber_px, 2.5);
  EXPECT_THROW(ParseClassicalOptions({{"windw", "7"}}), InputError);
  EXPECT_THROW(ParseClassicalOptions({{"window", "-1"}}), InputError);
  EXPECT_THROW(ParseClassicalOptions({{"huber_px", "0"}}), InputError);
  // The metric keys exist only for classical-metric.
  EXPECT_THROW(ParseClassicalOptions({{"camera_height_m", "1.6"}}), InputError);
  const ClassicalOptions metric =
      ParseClassicalOptions({{"camera_height_m", "1.6"}, {"scale_drift", "0.01"}, {"ground_min_points", "20"}}, "m.json", true);
  EXPECT_TRUE(metric.metric);
  EXPECT_EQ(metric.camera_height_m, 1.6);
  EXPECT_EQ(metric.scale_filter.drift_per_frame, 0.01);
  EXPECT_EQ(metric.ground_fit.min_points, 20u);
  EXPECT_THROW(ParseClassicalOptions({{"camera_height_m", "12"}}, "m.json", true), InputError);
  EXPECT_THROW(ParseClassicalOptions({{"camera_height_m", "-1"}}, "m.json", true), InputError);
}

}  // namespace
}  // namespace vo
