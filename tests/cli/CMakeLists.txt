# Each suite runs the built vo-bench as a user would (VO_BENCH_EXECUTABLE).
function(vo_bench_add_cli_test suite)
  vo_bench_add_test(${suite} ${ARGN})
  target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
  add_dependencies(${VO_BENCH_TEST} vo-bench)
  set(VO_BENCH_TEST ${VO_BENCH_TEST} PARENT_SCOPE)
endfunction()

vo_bench_add_cli_test(eval_command_test SRCS eval_command_test.cc LINK_LIBS vo_metrics nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(datasets_command_test SRCS datasets_command_test.cc
  LINK_LIBS vo_metrics vo_loaders nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(run_command_test SRCS run_command_test.cc LINK_LIBS vo_benchmark)
target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python"
  VO_EXAMPLE_PLUGIN="$<TARGET_FILE:example_oracle_plugin>")
add_dependencies(${VO_BENCH_TEST} example_oracle_plugin)
vo_bench_add_cli_test(synth_command_test SRCS synth_command_test.cc LINK_LIBS vo_gta_capture_format)
vo_bench_add_cli_test(report_command_test SRCS report_command_test.cc LINK_LIBS vo_reports)
# The bad-input suite of issue 12 (docs/robustness.md); .ci/run runs it under ASan and UBSan too.
vo_bench_add_cli_test(bad_input_test SRCS bad_input_test.cc LINK_LIBS vo_benchmark vo_gta_capture_format)
