// `vo-bench synth` render cost: one 640x384 frame (ray casting, shading,
// condition effects; no JPEG) per condition, single thread.
//
//   build-*/benchmark/vo_bench_synth_bench
#include <benchmark/benchmark.h>

#include "gta_capture_format/synth/sample.h"

namespace vo::synth {
namespace {

void BM_RenderSynthFrame(benchmark::State& state) {
  SynthOptions options;
  options.clips_per_condition = 1;
  options.frames = 20;
  const std::string name = DefaultSampleConditions()[static_cast<std::size_t>(state.range(0))];
  options.conditions = {name};
  const std::vector<SynthClipPlan> plans = PlanSynthDataset(options);
  const Scene scene = MakeSynthScene(plans[0], options);
  const LensLayer lens = MakeSynthLens(plans[0], options);
  std::size_t frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(RenderSynthFrame(plans[0], scene, lens, frame, options).data);
    frame = (frame + 1) % plans[0].T_world_cam.size();
  }
  state.SetLabel(name);
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_RenderSynthFrame)->DenseRange(0, 8)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vo::synth
BENCHMARK_MAIN();
