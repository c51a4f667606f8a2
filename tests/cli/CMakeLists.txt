vo_bench_add_test(cli_eval_command_test SRCS eval_command_test.cc LINK_LIBS vo_metrics nlohmann_json::nlohmann_json)
target_compile_definitions(cli_eval_command_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
add_dependencies(cli_eval_command_test vo-bench)
