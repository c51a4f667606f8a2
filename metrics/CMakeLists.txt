vo_bench_add_library(vo_metrics
  SRCS
    pose.cc
    trajectory.cc
    trajectory_io.cc
    association.cc
    alignment.cc
    segment_errors.cc
    trajectory_errors.cc
    scores.cc
    protocol.cc
    drift_attribution.cc
    error_growth.cc
    frame_spans.cc
    trajectory_pairing.cc
    evaluation_json.cc
    evaluation_run.cc
    synthetic_drive.cc
    axes.cc
    statistics.cc
    rpe.cc
    trajectory_edit.cc
  PUBLIC_LINK_LIBS vo_util Eigen3::Eigen nlohmann_json::nlohmann_json)

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_metrics_bench SRCS bench/metrics_bench.cc LINK_LIBS vo_metrics)
  # `vo-bench eval` against the KITTI devkit's algorithm on the same files
  # (bench/bench_eval_vs_devkit.sh): the devkit's computation, the file
  # generator, and eval's parse floor and metrics without the executable's start-up.
  add_executable(vo_bench_devkit_scan bench/devkit_scan_eval.cc)
  vo_bench_set_warnings(vo_bench_devkit_scan)
  add_executable(make_eval_bench_files bench/make_eval_bench_files.cc)
  target_link_libraries(make_eval_bench_files PRIVATE vo_metrics)
  vo_bench_set_warnings(make_eval_bench_files)
  add_executable(vo_bench_eval_core bench/eval_core.cc)
  target_link_libraries(vo_bench_eval_core PRIVATE vo_metrics)
  vo_bench_set_warnings(vo_bench_eval_core)
endif()
