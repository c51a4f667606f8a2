// Cost of tagging one frame, single thread: read the JPEG file, check it is
// complete, decode it reduced (DCT scaling), the per-frame measures and the
// lens window, at the sizes of the built-in sample (640x384) and of nuScenes
// (1600x900). The frames are rendered by the sample's renderer (a city
// street in daylight) and written as JPEG quality 90, as `vo-bench synth`
// writes them. `Measures` alone (a decoded analysis frame in memory) shows
// how the cost splits.
//
//   build/loaders/conditions/vo_bench_conditions_bench --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>
#include <random>

#include <opencv2/imgcodecs.hpp>

#include "gta_capture_format/synth/sample.h"
#include "loaders/conditions/image_input.h"
#include "loaders/conditions/lens_contamination.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

constexpr int kFrames = 6;

// kFrames consecutive frames of the day clip at width x height, as JPEG files.
std::vector<Frame> RenderedFrames(int width, int height) {
  static std::map<std::pair<int, int>, std::vector<Frame>> cache;
  std::vector<Frame>& frames = cache[{width, height}];
  if (!frames.empty()) return frames;
  synth::SynthOptions options;
  options.clips_per_condition = 1;
  options.frames = kFrames;
  options.width = width;
  options.height = height;
  options.conditions = {"day"};
  const std::vector<synth::SynthClipPlan> plans = synth::PlanSynthDataset(options);
  const synth::Scene scene = synth::MakeSynthScene(plans[0], options);
  const synth::LensLayer lens = synth::MakeSynthLens(plans[0], options);
  const fs::path dir = fs::temp_directory_path() /
                       ("vo_bench_conditions_bench_" + std::to_string(width) + "x" + std::to_string(height) + "_" +
                        std::to_string(std::random_device{}()));
  fs::create_directories(dir);
  for (int k = 0; k < kFrames; ++k) {
    const fs::path path = dir / (std::to_string(k) + ".jpg");
    cv::imwrite(path.string(), synth::RenderSynthFrame(plans[0], scene, lens, static_cast<std::size_t>(k), options),
                {cv::IMWRITE_JPEG_QUALITY, 90});
    Frame f;
    f.index = k;
    f.image_path = path.string();
    frames.push_back(f);
  }
  return frames;
}

void BM_TagFrame(benchmark::State& state) {
  const std::vector<Frame> frames = RenderedFrames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  FrameDecoder decoder;
  LensTracker lens;
  std::size_t k = 0;
  for (auto _ : state) {
    const AnalysisFrame analysis = PrepareAnalysisFrame(decoder.Read(frames[k++ % frames.size()]).bgr);
    benchmark::DoNotOptimize(MeasureFrame(analysis));
    lens.Push(analysis);
    benchmark::DoNotOptimize(lens.TakeReady());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("frames/s = items_per_second; JPEG read + decode + measures + lens window");
}
BENCHMARK(BM_TagFrame)->Args({640, 384})->Args({1600, 900})->Unit(benchmark::kMillisecond);

void BM_Measures(benchmark::State& state) {
  const std::vector<Frame> frames = RenderedFrames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  FrameDecoder decoder;
  std::vector<AnalysisFrame> analysis;
  for (const Frame& f : frames) analysis.push_back(PrepareAnalysisFrame(decoder.Read(f).bgr));
  LensTracker lens;
  std::size_t k = 0;
  for (auto _ : state) {
    const AnalysisFrame& a = analysis[k++ % analysis.size()];
    benchmark::DoNotOptimize(MeasureFrame(a));
    lens.Push(a);
    benchmark::DoNotOptimize(lens.TakeReady());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("measures and lens window on a decoded frame");
}
BENCHMARK(BM_Measures)->Args({640, 384})->Args({1600, 900})->Unit(benchmark::kMillisecond);

void BM_Decode(benchmark::State& state) {
  const std::vector<Frame> frames = RenderedFrames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  FrameDecoder decoder;
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(PrepareAnalysisFrame(decoder.Read(frames[k++ % frames.size()]).bgr));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("JPEG read, completeness check, reduced decode, analysis frame");
}
BENCHMARK(BM_Decode)->Args({640, 384})->Args({1600, 900})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vo::conditions
BENCHMARK_MAIN();
