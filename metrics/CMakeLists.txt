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
    synthetic_drive.cc
    axes.cc
  PUBLIC_LINK_LIBS vo_util Eigen3::Eigen nlohmann_json::nlohmann_json)

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_metrics_bench SRCS bench/metrics_bench.cc LINK_LIBS vo_metrics)
endif()
