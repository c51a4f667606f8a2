// Cost of a full evaluation and of the segment search, on generated drives.
//   vo_bench_metrics_bench --benchmark_filter=FullZerovo --benchmark_repetitions=3   (1e3..1e6 poses)
//   vo_bench_metrics_bench --benchmark_filter=Segment      (sweep vs the devkit's scan)
//   vo_bench_metrics_bench --benchmark_filter=Rpe          (RPE, all pairs by distance, 1e5 poses)
// Read the median of the repetitions: the first 1e6-pose iteration pays for
// first-touch page faults (see memory_tuning.h), later ones reuse the heap.
#include <map>

#include <benchmark/benchmark.h>

#include "util/memory_tuning.h"
#include "metrics/protocol.h"
#include "metrics/rpe.h"
#include "metrics/segment_errors.h"
#include "metrics/synthetic_drive.h"

namespace vo {
namespace {

struct Drive {
  Trajectory gt;
  Trajectory est;
};

const Drive& CachedDrive(std::size_t n) {
  static std::map<std::size_t, Drive> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    Drive d;
    d.gt = RandomDrive(n, 7);
    EstimateNoise noise;
    noise.scale = 0.97;
    d.est = NoisyEstimate(d.gt, 8, noise);
    it = cache.emplace(n, std::move(d)).first;
  }
  return it->second;
}

// Segments (t_err, r_err), ATE, s_err (both forms), RPE (1 frame and 100 m)
// after a Sim3 alignment: everything `vo-bench eval --align sim3` computes.
void BM_FullZerovoEvaluationSim3(benchmark::State& state) {
  const Drive& d = CachedDrive(static_cast<std::size_t>(state.range(0)));
  std::size_t segments = 0;
  for (auto _ : state) {
    const SequenceEvaluation e = EvaluateSequence(d.gt, d.est, ZeroVoProtocol(), Alignment::kSim3);
    segments = e.segments;
    benchmark::DoNotOptimize(e.scores.t_err);
  }
  state.counters["segments"] = static_cast<double>(segments);
  state.SetComplexityN(state.range(0));
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_FullZerovoEvaluationSim3)
    ->RangeMultiplier(10)
    ->Range(1000, 1000000)
    ->Unit(benchmark::kMillisecond)
    ->MinWarmUpTime(0.5)
    ->Complexity(benchmark::oN);

// The segment-end search alone, all eight lengths: the part of the devkit's
// algorithm that is quadratic-like (O(N F)); error poses cost the same in both.
void BM_SegmentEndsSweep(benchmark::State& state) {
  const Drive& d = CachedDrive(static_cast<std::size_t>(state.range(0)));
  const std::vector<double> distances = PathDistances(d.gt);
  const std::vector<std::size_t> starts = SegmentStarts(d.gt.size(), 10);
  for (auto _ : state) {
    for (double length : SegmentOptions{}.lengths_m) benchmark::DoNotOptimize(SegmentEnds(distances, starts, length).data());
  }
}
BENCHMARK(BM_SegmentEndsSweep)->Arg(200000)->Unit(benchmark::kMillisecond);

void BM_SegmentEndsDevkitScan(benchmark::State& state) {
  const Drive& d = CachedDrive(static_cast<std::size_t>(state.range(0)));
  const std::vector<double> distances = PathDistances(d.gt);
  const std::vector<std::size_t> starts = SegmentStarts(d.gt.size(), 10);
  for (auto _ : state) {
    for (double length : SegmentOptions{}.lengths_m) {
      benchmark::DoNotOptimize(SegmentEndsByScan(distances, starts, length).data());
    }
  }
}
BENCHMARK(BM_SegmentEndsDevkitScan)->Arg(200000)->Unit(benchmark::kMillisecond);

// RPE with all pairs by distance (evo -d 100 -u m --all_pairs
// --pairs_from_reference): pair search, error poses and both statistics.
// Target (issue 14): under 1 s on 1e5 poses; evo takes ~8 s (its search is
// quadratic). The counter seconds_per_run is the CPU time of one run.
void BM_RpeAllPairsByDistance(benchmark::State& state) {
  const Drive& d = CachedDrive(static_cast<std::size_t>(state.range(0)));
  RpeOptions options;
  options.delta = 100.0;
  options.unit = RpeUnit::kMeters;
  options.pairs = RpePairs::kAll;
  options.pairs_from = RpePairsFrom::kGroundTruth;
  std::size_t pairs = 0;
  for (auto _ : state) {
    const RpeResult rpe = RelativePoseError(d.gt, d.est, options, PoseInverse::kMatrix, RotationAngleMethod::kTrace);
    pairs = rpe.pairs();
    benchmark::DoNotOptimize(rpe.translation_m.rmse);
  }
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["seconds_per_run"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_RpeAllPairsByDistance)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_SegmentsFastSweep(benchmark::State& state) {
  const Drive& d = CachedDrive(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(ComputeSegmentErrors(d.gt, d.est).size());
}
BENCHMARK(BM_SegmentsFastSweep)->Arg(200000)->Unit(benchmark::kMillisecond);

// The devkit's algorithm: a forward scan from every start for every length.
void BM_SegmentsDevkitScan(benchmark::State& state) {
  const Drive& d = CachedDrive(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(ComputeSegmentErrorsBruteForce(d.gt, d.est).size());
}
BENCHMARK(BM_SegmentsDevkitScan)->Arg(200000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vo

int main(int argc, char** argv) {
  vo::KeepFreedMemoryInProcess();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
