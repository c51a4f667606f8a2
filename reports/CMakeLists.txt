# Reports over the results store: leaderboards (the paper's Table 1 layout),
# condition breakdowns, per-sequence drill-downs and plots, in md, tex, html,
# csv and json. Reports read the results store; they never write to it.
# Figures are drawn once with cairo, which writes SVG, PDF and PNG from the
# same drawing (vo-bench plot, the HTML report's plots).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
vo_bench_add_library(vo_reports
  SRCS
    escaping.cc
    leaderboard.cc
    condition_breakdown.cc
    figures.cc
    stored_pair.cc
    frame_breakdown.cc
    attribution_report.cc
    failure_localisation.cc
    report.cc
    markdown_writer.cc
    latex_writer.cc
    html_writer.cc
    csv_writer.cc
    json_writer.cc
  PUBLIC_LINK_LIBS vo_benchmark vo_metrics vo_util nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS PkgConfig::CAIRO)

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_report_bench SRCS bench/report_bench.cc LINK_LIBS vo_reports)
endif()
