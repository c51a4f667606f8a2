// Report rendering at leaderboard scale: a store with 10 methods x 5,000
// sequences (synthetic per-sequence records with tags; small trajectories on
// the first sequences so the HTML has plots), rendered as md and html, from
// a SQLite file and (the .../postgres cases) from the PostgreSQL database of
// VO_BENCH_TEST_POSTGRES_URL, filled once with the same runs (MergeFrom);
// those cases skip without it. Target: under 2 s from PostgreSQL.
//   build/reports/vo_bench_report_bench [--benchmark_repetitions=3]
//   tests/cluster/with_postgres.sh build/reports/vo_bench_report_bench
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include <unistd.h>

#include "benchmark/results_store.h"
#include "benchmark/sequence_diagnostics.h"
#include "metrics/synthetic_drive.h"
#include "reports/report.h"

namespace {

namespace fs = std::filesystem;
constexpr int kMethods = 10;
constexpr int kSequences = 5000;

// Method m's run on nuScenes; an up-to-scale one is scored with per-frame scale.
vo::RunRecord BenchRun(int m, bool up_to_scale) {
  vo::RunRecord run;
  run.method = "method-" + std::to_string(m);
  run.method_kind = "builtin";
  run.translation_scale = up_to_scale ? "up-to-scale" : "metric";
  run.dataset = "nuscenes";
  run.dataset_root = "/data/nuscenes";
  run.protocol = "zerovo/v1";
  run.alignment = up_to_scale ? "per-frame-scale" : "none";
  run.intrinsics = "gt";
  run.config_key = run.method;
  run.tool_version = "bench";
  run.host = "bench";
  run.started_at = "2026-01-01T00:00:00Z";
  return run;
}

const fs::path& BenchStore() {
  static const fs::path db = [] {
    const fs::path dir = fs::temp_directory_path() / ("vo_bench_report_bench_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path path = dir / "bench.db";
    const auto t0 = std::chrono::steady_clock::now();
    vo::ResultsStore store(path);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const char* times[] = {"day", "night"};
    const char* weather[] = {"clear", "rain", "fog", "snow"};
    const vo::Trajectory gt = vo::RandomDrive(300, 1);
    for (int m = 0; m < kMethods; ++m) {
      const vo::RunRecord run = BenchRun(m, m == 9);
      const std::int64_t id = store.BeginRun(run);
      const vo::Trajectory est = vo::NoisyEstimate(gt, static_cast<std::uint32_t>(m + 1));
      for (int s = 0; s < kSequences; ++s) {
        vo::SequenceRecord r;
        r.run_id = id;
        char name[32];
        std::snprintf(name, sizeof name, "scene-%05d", s);
        r.sequence_id = name;
        r.frames = 300;
        r.tags = {{"time_of_day", times[s % 2]}, {"weather", weather[(s / 2) % 4]}};
        r.alignment = run.alignment;
        r.privileged = m == 9;
        if (s % 97 == 5) {
          r.status = vo::SequenceStatus::kFailed;
          r.reason = "tracking lost";
        } else {
          if (s % 3 != 0) {
            r.scores.t_err = 5 + 10 * u(rng);
            r.scores.r_err = 1 + 5 * u(rng);
            r.segments = 20;
          }
          r.scores.ate = 2 + 8 * u(rng);
          r.scores.s_err = 0.2 * u(rng);
        }
        const bool plotted = s < 12;
        store.RecordSequence(r, {}, plotted ? gt : vo::Trajectory{}, plotted ? est : vo::Trajectory{});
      }
      store.FinishRun(id, "finished");
    }
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("vo_bench_report_bench_" + std::to_string(::getpid())), ec);
    });
    std::fprintf(stderr, "bench store: %d methods x %d sequences written in %.1f s (%s)\n", kMethods, kSequences,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), path.c_str());
    return path;
  }();
  return db;
}

// The same runs in the PostgreSQL database, or "" without one.
std::string PostgresBenchStore() {
  static const std::string url = []() -> std::string {
    const char* env = std::getenv("VO_BENCH_TEST_POSTGRES_URL");
    if (env == nullptr || *env == '\0') return "";
    vo::ResultsStore store(env);
    if (store.Runs().empty()) {
      const auto t0 = std::chrono::steady_clock::now();
      store.MergeFrom(BenchStore().string());
      std::fprintf(stderr, "bench store copied into %s in %.1f s\n", store.description().c_str(),
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return env;
  }();
  return url;
}

void Render(benchmark::State& state, vo::reports::Format format, bool by, bool postgres = false) {
  const std::string db = postgres ? PostgresBenchStore() : BenchStore().string();
  if (db.empty()) {
    state.SkipWithError("VO_BENCH_TEST_POSTGRES_URL is not set (run through tests/cluster/with_postgres.sh)");
    return;
  }
  std::size_t bytes = 0;
  for (auto _ : state) {
    vo::ResultsStore store(db);
    vo::reports::ReportOptions options;
    options.sequences = format == vo::reports::Format::kHtml;
    if (by) options.by_tags = {"time_of_day", "weather"};
    const vo::reports::ReportDocument doc =
        vo::reports::BuildReport(store, options, format == vo::reports::Format::kHtml);
    const std::string text = vo::reports::Render(doc, format);
    bytes = text.size();
    benchmark::DoNotOptimize(text.data());
  }
  state.counters["output_MB"] = static_cast<double>(bytes) / 1e6;
}

void BM_ReportMarkdown(benchmark::State& state) { Render(state, vo::reports::Format::kMarkdown, false); }
void BM_ReportMarkdownByCondition(benchmark::State& state) { Render(state, vo::reports::Format::kMarkdown, true); }
void BM_ReportHtml(benchmark::State& state) { Render(state, vo::reports::Format::kHtml, true); }
void BM_ReportMarkdownPostgres(benchmark::State& state) { Render(state, vo::reports::Format::kMarkdown, false, true); }
void BM_ReportMarkdownByConditionPostgres(benchmark::State& state) {
  Render(state, vo::reports::Format::kMarkdown, true, true);
}
void BM_ReportHtmlPostgres(benchmark::State& state) { Render(state, vo::reports::Format::kHtml, true, true); }
// Frame-level sections: 3 methods x 300 sequences of 400 frames, every one
// with trajectories and diagnostics as a run stores them (frame tags with a
// glare burst, the drift attribution, worst spans), rendered as Markdown with
// --by-frames glare (loads and re-pairs every trajectory) and without it (the
// attribution and worst spans only).
const fs::path& FrameBenchStore() {
  static const fs::path db = [] {
    const fs::path dir = fs::temp_directory_path() / ("vo_bench_report_frames_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const fs::path path = dir / "frames.db";
    const auto t0 = std::chrono::steady_clock::now();
    vo::ResultsStore store(path);
    std::vector<std::string> glare(400, "no");
    std::vector<std::int64_t> frames(400);
    for (std::size_t i = 0; i < 400; ++i) {
      frames[i] = static_cast<std::int64_t>(i);
      if (i >= 150 && i < 210) glare[i] = "yes";
    }
    const vo::FrameTags tags = vo::MakeFrameTags("bench", frames, {{"glare", glare}});
    for (int m = 0; m < 3; ++m) {
      const std::int64_t id = store.BeginRun(BenchRun(m, false));
      for (int s = 0; s < 300; ++s) {
        vo::Trajectory gt = vo::RandomDrive(400, static_cast<std::uint32_t>(s + 1));
        vo::Trajectory est = vo::NoisyEstimate(gt, static_cast<std::uint32_t>(1000 * m + s));
        gt.frame_ids = est.frame_ids = frames;
        const vo::TrajectoryPair pair = vo::PairForScoring(gt, est, "s");
        const vo::SequenceEvaluation e = vo::EvaluateSequence(pair.gt, pair.est, vo::ZeroVoProtocol(), vo::Alignment::kNone);
        vo::SequenceRecord r;
        r.run_id = id;
        char name[32];
        std::snprintf(name, sizeof name, "scene-%05d", s);
        r.sequence_id = name;
        r.frames = 400;
        r.tags = {{"time_of_day", s % 2 == 0 ? "day" : "night"}};
        r.alignment = "none";
        r.scores = e.scores;
        r.segments = e.segments;
        vo::SequenceDiagnostics d =
            vo::ComputeDiagnostics(pair, e, vo::ZeroVoProtocol(), vo::Alignment::kNone, vo::RowFrames(gt, pair));
        d.frame_tags = tags;
        store.RecordSequence(r, e.segment_errors, gt, est, d);
      }
      store.FinishRun(id, "finished");
    }
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(fs::temp_directory_path() / ("vo_bench_report_frames_" + std::to_string(::getpid())), ec);
    });
    std::fprintf(stderr, "frame bench store: 3 methods x 300 sequences written in %.1f s (%s)\n",
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), path.c_str());
    return path;
  }();
  return db;
}

void RenderFrames(benchmark::State& state, bool by_frames) {
  for (auto _ : state) {
    vo::ResultsStore store(FrameBenchStore().string());
    vo::reports::ReportOptions options;
    options.sequences = true;
    if (by_frames) options.by_frames = {"glare"};
    const std::string text = vo::reports::Render(vo::reports::BuildReport(store, options, false),
                                                 vo::reports::Format::kMarkdown);
    benchmark::DoNotOptimize(text.data());
  }
}
void BM_ReportAttributionAndWorstSpans(benchmark::State& state) { RenderFrames(state, false); }
void BM_ReportByFrames(benchmark::State& state) { RenderFrames(state, true); }

BENCHMARK(BM_ReportMarkdown)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReportAttributionAndWorstSpans)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReportByFrames)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReportMarkdownByCondition)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReportHtml)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReportMarkdownPostgres)->Name("BM_ReportMarkdown/postgres")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ReportMarkdownByConditionPostgres)
    ->Name("BM_ReportMarkdownByCondition/postgres")
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);
BENCHMARK(BM_ReportHtmlPostgres)->Name("BM_ReportHtml/postgres")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
