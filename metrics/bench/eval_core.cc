// `vo-bench eval GT EST --protocol kitti --format json` for one pair, linked
// against the metrics library only, to split the whole-process cost of eval
// (metrics/bench/bench_eval_vs_devkit.sh) into the text-parse floor, the
// metrics, and the start-up of the vo-bench executable (which loads ~260
// shared libraries through OpenCV and Ceres before main runs).
//   vo_bench_eval_core --parse-only GT.txt EST.txt   read both files, nothing else
//   vo_bench_eval_core GT.txt EST.txt                read, pair, score, print the JSON
#include <cstdio>
#include <cstring>
#include <exception>
#include <utility>

#include "metrics/evaluation_json.h"
#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"

int main(int argc, char** argv) {
  const bool parse_only = argc == 4 && std::strcmp(argv[1], "--parse-only") == 0;
  if (argc != 3 && !parse_only) {
    std::fprintf(stderr, "usage: %s [--parse-only] GT.txt EST.txt\n", argv[0]);
    return 2;
  }
  const char* gt_path = argv[argc - 2];
  const char* est_path = argv[argc - 1];
  try {
    vo::Trajectory gt = vo::ReadTrajectory(gt_path);
    vo::Trajectory est = vo::ReadTrajectory(est_path);
    if (parse_only) {
      std::printf("%zu %zu poses\n", gt.size(), est.size());
      return 0;
    }
    vo::TrajectoryPair pair = vo::PairTrajectories(std::move(gt), std::move(est), vo::PairingOptions{}, gt_path, est_path);
    const vo::SequenceEvaluation e = vo::EvaluateSequence(std::move(pair.gt), std::move(pair.est), vo::KittiProtocol(),
                                                          vo::EvaluationOptions{}, "bench");
    std::printf("%s\n", vo::ToJson(e, false).dump(2).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
