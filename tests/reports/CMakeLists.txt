vo_bench_add_test(reports_escaping_test SRCS escaping_test.cc LINK_LIBS vo_reports)
vo_bench_add_test(reports_report_test SRCS report_test.cc LINK_LIBS vo_reports)

vo_bench_add_test(reports_zerovo_reference_test SRCS zerovo_reference_test.cc LINK_LIBS vo_reports)
target_compile_definitions(reports_zerovo_reference_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
add_dependencies(reports_zerovo_reference_test vo-bench)

vo_bench_add_test(reports_cli_test SRCS report_cli_test.cc LINK_LIBS vo_reports)
target_compile_definitions(reports_cli_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
add_dependencies(reports_cli_test vo-bench)
