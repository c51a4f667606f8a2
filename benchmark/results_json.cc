#include "benchmark/results_json.h"

#include "metrics/evaluation_json.h"

namespace vo {

nlohmann::json ToJson(const RunRecord& r) {
  return {{"id", r.id},
          {"method", r.method},
          {"method_kind", r.method_kind},
          {"translation_scale", r.translation_scale},
          {"dataset", r.dataset},
          {"dataset_root", r.dataset_root},
          {"protocol", r.protocol},
          {"alignment", r.alignment},
          {"intrinsics", r.intrinsics},
          {"options", r.options},
          {"config_key", r.config_key},
          {"shard", r.shard},
          {"tool_version", r.tool_version},
          {"host", r.host},
          {"started_at", r.started_at},
          {"finished_at", r.finished_at},
          {"status", r.status}};
}

nlohmann::json ToJson(const SequenceRecord& s) {
  nlohmann::json j = {{"run_id", s.run_id},
                      {"sequence", s.sequence_id},
                      {"status", ToString(s.status)},
                      {"reason", s.reason},
                      {"frames", s.frames},
                      {"segments", s.segments},
                      {"privileged", s.privileged},
                      {"alignment", s.alignment},
                      {"elapsed_s", s.elapsed_s},
                      {"frames_per_s", s.frames_per_s},
                      {"tags", s.tags},
                      {"metadata", s.metadata}};
  AddScores(j, s.scores);
  return j;
}

}  // namespace vo
