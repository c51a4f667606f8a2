vo_bench_add_test(cli_eval_command_test SRCS eval_command_test.cc LINK_LIBS vo_metrics nlohmann_json::nlohmann_json)
target_compile_definitions(cli_eval_command_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
add_dependencies(cli_eval_command_test vo-bench)
vo_bench_add_test(cli_datasets_command_test SRCS datasets_command_test.cc LINK_LIBS vo_metrics vo_loaders nlohmann_json::nlohmann_json)
target_compile_definitions(cli_datasets_command_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
add_dependencies(cli_datasets_command_test vo-bench)

vo_bench_add_test(cli_run_command_test SRCS run_command_test.cc LINK_LIBS vo_benchmark)
target_compile_definitions(cli_run_command_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>"
  VO_BENCH_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python" VO_EXAMPLE_PLUGIN="$<TARGET_FILE:example_oracle_plugin>")
add_dependencies(cli_run_command_test vo-bench example_oracle_plugin)

vo_bench_add_test(cli_synth_command_test SRCS synth_command_test.cc LINK_LIBS vo_gta_capture_format)
target_compile_definitions(cli_synth_command_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
add_dependencies(cli_synth_command_test vo-bench)
