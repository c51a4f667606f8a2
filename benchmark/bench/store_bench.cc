// Results store writes at benchmark scale: 10,000 sequence records, each
// with 60 segment errors, one transaction per sequence as the runner writes
// them, into
//   BM_StoreWrite/sqlite     a SQLite file in the temp folder (WAL, synchronous=NORMAL)
//   BM_StoreWrite/postgres   the PostgreSQL database of VO_BENCH_TEST_POSTGRES_URL
//                            (skipped without it), each COMMIT synced by the server
// and reading the records back (BM_StoreRead, what a report does first).
//
//   build/benchmark/vo_bench_store_bench
//   VO_BENCH_TEST_POSTGRES_FSYNC=on tests/cluster/with_postgres.sh build/benchmark/vo_bench_store_bench
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "benchmark/results_store.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
constexpr int kSequences = 10000;
constexpr int kSegmentsPerSequence = 60;

std::string Location(const std::string& engine) {
  if (engine == "postgres") {
    const char* url = std::getenv("VO_BENCH_TEST_POSTGRES_URL");
    return url != nullptr ? url : "";
  }
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("vo_bench_store_bench_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("vo_bench_store_bench_" + std::to_string(::getpid())), ec);
    });
    return d;
  }();
  return (dir / "bench.db").string();
}

RunRecord BenchRun(int n) {
  RunRecord run;
  run.method = "bench-" + std::to_string(n);
  run.method_kind = "builtin";
  run.translation_scale = "metric";
  run.dataset = "nuscenes";
  run.dataset_root = "/data/nuscenes";
  run.protocol = "zerovo/v1";
  run.alignment = "none";
  run.intrinsics = "gt";
  run.config_key = run.method;
  run.tool_version = "bench";
  run.host = "bench";
  run.started_at = "2026-01-01T00:00:00Z";
  return run;
}

void Write(benchmark::State& state, const std::string& engine) {
  const std::string location = Location(engine);
  if (location.empty()) {
    state.SkipWithError("VO_BENCH_TEST_POSTGRES_URL is not set (run through tests/cluster/with_postgres.sh)");
    return;
  }
  ResultsStore store(location);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<SegmentError> segments(kSegmentsPerSequence);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    segments[i] = {i * 10, i * 10 + 100, 100.0 + 100.0 * static_cast<double>(i % 8), 0.01 * u(rng), 0.0002 * u(rng),
                   8.0};
  }
  int iteration = 0;
  for (auto _ : state) {
    const std::int64_t run = store.BeginRun(BenchRun(++iteration));
    for (int s = 0; s < kSequences; ++s) {
      SequenceRecord r;
      r.run_id = run;
      char name[32];
      std::snprintf(name, sizeof name, "scene-%05d", s);
      r.sequence_id = name;
      r.frames = 400;
      r.tags = {{"time_of_day", s % 2 ? "day" : "night"}, {"weather", "rain"}};
      r.scores.t_err = 5 + 10 * u(rng);
      r.scores.r_err = 1 + 5 * u(rng);
      r.scores.ate = 2 + 8 * u(rng);
      r.scores.s_err = 0.2 * u(rng);
      r.segments = segments.size();
      r.alignment = "none";
      store.RecordSequence(r, segments, Trajectory{}, Trajectory{});
    }
    store.FinishRun(run, "finished");
  }
  state.counters["records_per_s"] =
      benchmark::Counter(static_cast<double>(kSequences) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}

void Read(benchmark::State& state, const std::string& engine) {
  const std::string location = Location(engine);
  if (location.empty()) {
    state.SkipWithError("VO_BENCH_TEST_POSTGRES_URL is not set (run through tests/cluster/with_postgres.sh)");
    return;
  }
  ResultsStore store(location);
  const std::vector<RunRecord> runs = store.Runs();
  if (runs.empty()) {
    state.SkipWithError("no runs: BM_StoreWrite fills the store first");
    return;
  }
  std::size_t rows = 0;
  for (auto _ : state) {
    rows = store.Sequences(runs.back().id).size() + store.SegmentsOfRun(runs.back().id).size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["rows"] = static_cast<double>(rows);
}

BENCHMARK_CAPTURE(Write, sqlite, std::string("sqlite"))->Name("BM_StoreWrite/sqlite")->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(Read, sqlite, std::string("sqlite"))->Name("BM_StoreRead/sqlite")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(Write, postgres, std::string("postgres"))->Name("BM_StoreWrite/postgres")->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();
BENCHMARK_CAPTURE(Read, postgres, std::string("postgres"))->Name("BM_StoreRead/postgres")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace vo

BENCHMARK_MAIN();
