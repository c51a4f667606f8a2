#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "benchmark/results_store.h"
#include "metrics/protocol.h"
#include "metrics/synthetic_drive.h"

namespace vo::testing {

struct DemoSequence {
  std::string id;
  std::size_t frames;
  nlohmann::json tags;
};

// The record the runner stores for a sequence of `frames` scored as `e`.
inline SequenceRecord ScoredRecord(std::int64_t run, const std::string& id, std::size_t frames,
                                   const SequenceEvaluation& e, Alignment alignment, const nlohmann::json& tags) {
  SequenceRecord r;
  r.run_id = run;
  r.sequence_id = id;
  r.frames = frames;
  r.tags = tags;
  r.scores = e.scores;
  r.ape = e.ape;
  r.rpe = e.rpe;
  r.segments = e.segments;
  r.privileged = e.privileged;
  r.alignment = ToString(alignment);
  return r;
}

// Scores `estimate` against `gt` the way the runner does and stores it.
inline void StoreScored(ResultsStore& store, std::int64_t run, const std::string& id, const Trajectory& gt,
                        const Trajectory& estimate, Alignment alignment, const nlohmann::json& tags) {
  const SequenceEvaluation e = EvaluateSequence(gt, estimate, ZeroVoProtocol(), alignment, id);
  store.RecordSequence(ScoredRecord(run, id, gt.size(), e, alignment, tags), e.segment_errors, gt, estimate);
}

inline RunRecord DemoRun(const std::string& method, const std::string& dataset, const std::string& alignment,
                         const std::string& kind = "builtin") {
  RunRecord run;
  run.method = method;
  run.method_kind = kind;
  run.translation_scale = alignment == "none" ? "metric" : "up-to-scale";
  run.dataset = dataset;
  run.dataset_root = "/data/" + dataset;
  run.protocol = ZeroVoProtocol().Id();
  run.alignment = alignment;
  run.intrinsics = "gt";
  run.config_key = method + "|" + dataset + "|" + alignment;
  run.tool_version = "0.1.0";
  run.host = "test";
  run.started_at = "2026-01-02T03:04:05Z";
  return run;
}

// A small store with what a report must handle: two metric methods and one
// privileged (per-frame scale) on two datasets, tags, short sequences
// without a segment, a failed sequence, a run still in progress.
inline void BuildDemoStore(const std::filesystem::path& db) {
  ResultsStore store(db);
  const std::vector<DemoSequence> kitti = {
      {"00", 1400, {{"time_of_day", "day"}, {"weather", "clear"}}},
      {"01", 1100, {{"time_of_day", "day"}, {"weather", "clear"}}},
      {"02", 1300, {{"time_of_day", "day"}, {"weather", "clear"}}}};
  const std::vector<DemoSequence> nusc = {
      {"scene-0061", 400, {{"time_of_day", "day"}, {"weather", "clear"}}},
      {"scene-0103", 420, {{"time_of_day", "day"}, {"weather", "rain"}}},
      {"scene-0553", 380, {{"time_of_day", "night"}, {"weather", "clear"}}},
      {"scene-0655", 90, {{"time_of_day", "night"}, {"weather", "rain"}}},  // < 100 m: no segment
      {"scene-0916", 410, {{"time_of_day", "day"}, {"weather", "clear"}}}};
  struct Method {
    const char* name;
    const char* alignment;
    EstimateNoise noise;
  };
  const std::vector<Method> methods = {
      {"ZeroVO+", "none", {0.02, 0.0008, 1.01, 0.0}},
      {"Classical", "none", {0.04, 0.0015, 0.97, 0.0002}},
      {"TartanVO", "per-frame-scale", {0.05, 0.0012, 1.3, 0.0}}};
  std::uint32_t seed = 1;
  for (const Method& m : methods) {
    for (const auto& [dataset, sequences] : {std::pair{"kitti", &kitti}, std::pair{"nuscenes", &nusc}}) {
      const std::int64_t run = store.BeginRun(DemoRun(m.name, dataset, m.alignment));
      const Alignment alignment = *ParseAlignment(m.alignment);
      for (const DemoSequence& s : *sequences) {
        const Trajectory gt = RandomDrive(s.frames, static_cast<std::uint32_t>(std::hash<std::string>{}(s.id) & 0xffff));
        const Trajectory est = NoisyEstimate(gt, seed++, m.noise);
        StoreScored(store, run, s.id, gt, est, alignment, s.tags);
      }
      if (std::string(m.name) == "Classical" && std::string(dataset) == "nuscenes") {
        SequenceRecord failed;
        failed.run_id = run;
        failed.sequence_id = "scene-1077";
        failed.status = SequenceStatus::kFailed;
        failed.reason = "tracking lost at frame 212: fewer than 8 inliers";
        failed.tags = {{"time_of_day", "night"}, {"weather", "rain"}};
        store.RecordSequence(failed, {}, {}, {});
        continue;  // left running: a run in progress
      }
      store.FinishRun(run, "finished");
    }
  }
}

}  // namespace vo::testing
