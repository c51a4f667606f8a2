// What the harness costs, measured through RunBenchmark itself (loader,
// prefetch, backend calls, chaining, scoring, the SQLite store):
//
//   BM_PlainDecodeLoop     cv::imread over the dataset's images, nothing else
//   BM_RunNoWorkBackend    a full run with a backend that does no work but
//                          receives every decoded image: frames/s must reach
//                          90 % of the plain decode loop (decoding runs in the
//                          prefetch thread, off the backend's critical path)
//   BM_RunOracle           a full run of the zero-noise oracle, which needs no
//                          pixels: the harness overhead per frame
//
// Images: the 51 real KITTI 06 frames of ../shared/fixtures (1226x370 PNG),
// repeated into several sequences; without the fixtures, generated textured
// frames of the same size.
//
//   build/benchmark/vo_bench_runner_bench --benchmark_repetitions=3
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "util/memory_tuning.h"
#include "benchmark/backend_factory.h"
#include "benchmark/runner.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kSequences = 4;
constexpr std::size_t kFramesPerSequence = 51;
constexpr std::size_t kOracleFramesPerSequence = 1000;

fs::path FixtureImages() {
  const char* env = std::getenv("VO_BENCH_FIXTURES");
  const fs::path fixtures = env != nullptr ? fs::path(env) : fs::path(VO_BENCH_DEFAULT_FIXTURES);
  return fixtures / "kitti" / "seq06_first51" / "image_l";
}

// A KITTI odometry layout of kSequences x kFramesPerSequence frames.
struct BenchDataset {
  fs::path root;
  std::vector<std::string> images;
  bool real = false;
};

const BenchDataset& Dataset() {
  static const BenchDataset dataset = [] {
    BenchDataset d;
    d.root = fs::temp_directory_path() / ("vo_bench_runner_bench_" + std::to_string(::getpid()));
    fs::remove_all(d.root);
    fs::create_directories(d.root / "poses");
    const fs::path fixture = FixtureImages();
    d.real = fs::is_directory(fixture);
    std::mt19937 rng(7);
    for (std::size_t s = 0; s < kSequences; ++s) {
      const std::string id = "0" + std::to_string(s);
      const fs::path dir = d.root / "sequences" / id;
      fs::create_directories(dir / "image_0");
      std::ofstream(dir / "calib.txt") << "P0: 707.0912 0 601.8873 0 0 707.0912 183.1104 0 0 0 1 0\n";
      std::ofstream times(dir / "times.txt");
      for (std::size_t i = 0; i < kFramesPerSequence; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.png", i);
        const fs::path image = dir / "image_0" / name;
        if (d.real) {
          fs::create_symlink(fixture / name, image);
        } else {
          cv::Mat noise(370, 1226, CV_8UC1);
          cv::randu(noise, 0, 255);
          cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
          cv::imwrite(image.string(), noise);
        }
        d.images.push_back(image.string());
        times << static_cast<double>(i) * 0.1 << "\n";
      }
      WriteTrajectory(d.root / "poses" / (id + ".txt"), RandomDrive(kFramesPerSequence, static_cast<std::uint32_t>(s + 1)),
                      TrajectoryFormat::kKitti);
    }
    return d;
  }();
  return dataset;
}

// For the oracle: long sequences whose images are never decoded (tiny files).
const fs::path& OracleDataset() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("vo_bench_runner_bench_oracle_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r / "poses");
    const cv::Mat tiny(8, 8, CV_8UC1, cv::Scalar(100));
    for (std::size_t s = 0; s < kSequences; ++s) {
      const std::string id = "0" + std::to_string(s);
      const fs::path dir = r / "sequences" / id;
      fs::create_directories(dir / "image_0");
      std::ofstream(dir / "calib.txt") << "P0: 100 0 4 0 0 100 4 0 0 0 1 0\n";
      std::ofstream times(dir / "times.txt");
      for (std::size_t i = 0; i < kOracleFramesPerSequence; ++i) {
        char name[32];
        std::snprintf(name, sizeof name, "%06zu.png", i);
        cv::imwrite((dir / "image_0" / name).string(), tiny);
        times << static_cast<double>(i) * 0.1 << "\n";
      }
      WriteTrajectory(r / "poses" / (id + ".txt"),
                      RandomDrive(kOracleFramesPerSequence, static_cast<std::uint32_t>(s + 1)), TrajectoryFormat::kKitti);
    }
    return r;
  }();
  return root;
}

// Receives decoded frames and answers the identity: no work at all.
class NoWorkBackend : public Backend {
 public:
  std::string name() const override { return "no-work"; }
  TranslationScale scale() const override { return TranslationScale::kMetric; }
  void BeginSequence(const SequenceBegin&) override { first_ = true; }
  std::optional<Rigid3d> ProcessFrame(const FrameInput& frame) override {
    if (frame.image.empty()) throw BackendError(BackendFailure::kError, "no decoded image");
    if (first_) {
      first_ = false;
      return std::nullopt;
    }
    return Rigid3d{};
  }
  void EndSequence() override {}

 private:
  bool first_ = true;
};

void RunOnce(benchmark::State& state, const fs::path& root, const MethodManifest& method,
             const BackendFactory& factory) {
  const fs::path db = root / "bench.db";
  fs::remove(db);
  fs::remove(db.string() + "-wal");
  fs::remove(db.string() + "-shm");
  ResultsStore store(db);
  RunOptions o;
  o.dataset_kind = "kitti";
  o.dataset_root = root;
  o.progress_interval_s = 0;
  const RunSummary summary = RunBenchmark(o, method, factory, store);
  if (summary.scored != kSequences) state.SkipWithError("a sequence failed");
}

void SetFrames(benchmark::State& state, std::size_t frames_per_sequence) {
  const auto frames = static_cast<double>(kSequences * frames_per_sequence);
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(frames));
  state.counters["frames_per_s"] = benchmark::Counter(frames * static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
  state.counters["us_per_frame"] = benchmark::Counter(frames * static_cast<double>(state.iterations()) * 1e-6,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PlainDecodeLoop(benchmark::State& state) {
  const BenchDataset& d = Dataset();
  for (auto _ : state) {
    for (const std::string& path : d.images) {
      cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
      benchmark::DoNotOptimize(image.data);
    }
  }
  SetFrames(state, kFramesPerSequence);
  state.SetLabel(d.real ? "KITTI 06 fixture frames" : "generated frames (no fixtures)");
}
BENCHMARK(BM_PlainDecodeLoop)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RunNoWorkBackend(benchmark::State& state) {
  MethodManifest method;
  method.name = "no-work";
  method.kind = MethodKind::kBuiltin;
  method.translation = TranslationScale::kMetric;
  method.images = ImageDelivery::kDecoded;
  method.file = "/nonexistent/no-work.json";
  const BackendFactory factory = [] { return std::make_unique<NoWorkBackend>(); };
  for (auto _ : state) RunOnce(state, Dataset().root, method, factory);
  SetFrames(state, kFramesPerSequence);
  state.SetLabel(Dataset().real ? "KITTI 06 fixture frames" : "generated frames (no fixtures)");
}
BENCHMARK(BM_RunNoWorkBackend)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RunOracle(benchmark::State& state) {
  const MethodManifest method = ReadMethodManifest(fs::path(VO_BENCH_METHODS_DIR) / "oracle.json");
  const BackendFactory factory = MakeBackendFactory(method);
  for (auto _ : state) RunOnce(state, OracleDataset(), method, factory);
  SetFrames(state, kOracleFramesPerSequence);
  state.SetLabel("4 x 1000 frames, images not decoded");
}
BENCHMARK(BM_RunOracle)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace vo

int main(int argc, char** argv) {
  vo::KeepFreedMemoryInProcess();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::filesystem::remove_all(vo::Dataset().root);
  std::filesystem::remove_all(vo::OracleDataset());
  return 0;
}
