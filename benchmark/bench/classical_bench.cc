// The classical pipelines' own cost per frame at the sample's 640x384: one
// day clip of the built-in sample (vo-bench synth defaults, condition day,
// clip 0), rendered once at start-up, JPEG-encoded at the sample's quality
// and decoded again so the backend sees the pixels a run sees, kept in
// memory in grey. Each iteration runs the whole clip (BeginSequence, every
// frame, EndSequence). Time is the process's CPU time, so OpenCV's and Ceres'
// worker threads count: frames_per_cpu_s is the figure of the issue's "frames
// per second per core" target. Image decoding is the runner's (a prefetch
// thread), not the backend's, and is left out.
//
//   build-*/benchmark/vo_bench_classical_bench --benchmark_repetitions=3
#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/imgcodecs.hpp>

#include "benchmark/backends/classical_backend.h"
#include "gta_capture_format/capture_io.h"
#include "gta_capture_format/synth/camera_path.h"
#include "gta_capture_format/synth/sample.h"

namespace vo {
namespace {

struct DayClip {
  std::vector<cv::Mat> gray;
  Camera camera;
  double rate_hz = 0;
};

const DayClip& Clip() {
  static const DayClip clip = [] {
    synth::SynthOptions options;  // the sample's size, frames and rate
    options.clips_per_condition = 1;
    options.conditions = {"day"};
    char dir_template[] = "/tmp/vo_bench_classical_bench_XXXXXX";
    const char* dir = mkdtemp(dir_template);
    if (dir == nullptr) throw std::runtime_error("cannot create a temporary folder for the day clip");
    const std::filesystem::path root(dir);
    synth::WriteSynthDataset(root, options);  // on every core, JPEG quality 90 as the sample
    const GtaClip written = ReadGtaClip(GtaClipDir(root, "synth_day_00"));
    DayClip out;
    out.rate_hz = options.rate_hz;
    const GtaIntrinsics k = GtaIntrinsicsFromVerticalFov(options.fov_v_deg, options.width, options.height, "bench");
    out.camera = Camera{options.width, options.height, k.fx, k.fy, k.cx, k.cy, CameraProvenance::kCalibrated};
    for (const GtaFrame& frame : written.frames) {
      out.gray.push_back(cv::imread((GtaClipDir(root, "synth_day_00") / frame.image).string(), cv::IMREAD_GRAYSCALE));
    }
    std::filesystem::remove_all(root);
    return out;
  }();
  return clip;
}

void RunClip(benchmark::State& state, bool metric) {
  const DayClip& clip = Clip();
  ClassicalOptions options;
  options.metric = metric;
  auto backend = MakeClassicalBackend(options);
  SequenceBegin begin;
  begin.sequence_id = "synth_day_00";
  begin.width = clip.camera.width;
  begin.height = clip.camera.height;
  begin.rate_hz = clip.rate_hz;
  begin.camera = clip.camera;
  begin.camera_height = CameraHeight{synth::kCameraHeight, "vo-bench synth rig"};
  for (auto _ : state) {
    backend->BeginSequence(begin);
    FrameInput input;
    for (std::size_t i = 0; i < clip.gray.size(); ++i) {
      input.index = static_cast<std::int64_t>(i);
      input.t_ns = static_cast<std::int64_t>(static_cast<double>(i) * 1e9 / clip.rate_hz);
      input.image = clip.gray[i];
      benchmark::DoNotOptimize(backend->ProcessFrame(input));
    }
    backend->EndSequence();
  }
  const double frames = static_cast<double>(clip.gray.size()) * static_cast<double>(state.iterations());
  state.counters["frames_per_cpu_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.SetLabel(metric ? "classical-metric, 640x384 day clip" : "classical, 640x384 day clip");
}

void BM_ClassicalDayClip(benchmark::State& state) { RunClip(state, false); }
void BM_ClassicalMetricDayClip(benchmark::State& state) { RunClip(state, true); }
BENCHMARK(BM_ClassicalDayClip)->Unit(benchmark::kSecond)->MeasureProcessCPUTime()->Iterations(1);
BENCHMARK(BM_ClassicalMetricDayClip)->Unit(benchmark::kSecond)->MeasureProcessCPUTime()->Iterations(1);

}  // namespace
}  // namespace vo
BENCHMARK_MAIN();
