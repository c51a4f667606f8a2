# Each suite runs the built vo-bench as a user would (VO_BENCH_EXECUTABLE).
function(vo_bench_add_cli_test suite)
  vo_bench_add_test(${suite} ${ARGN})
  target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>")
  add_dependencies(${VO_BENCH_TEST} vo-bench)
  set(VO_BENCH_TEST ${VO_BENCH_TEST} PARENT_SCOPE)
endfunction()

vo_bench_add_cli_test(eval_command_test SRCS eval_command_test.cc LINK_LIBS vo_metrics nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(traj_command_test SRCS traj_command_test.cc LINK_LIBS vo_metrics nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(plot_command_test SRCS plot_command_test.cc LINK_LIBS vo_metrics)
vo_bench_add_cli_test(datasets_command_test SRCS datasets_command_test.cc
  LINK_LIBS vo_metrics vo_loaders nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(run_command_test SRCS run_command_test.cc LINK_LIBS vo_benchmark)
target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python"
  VO_EXAMPLE_PLUGIN="$<TARGET_FILE:example_oracle_plugin>")
add_dependencies(${VO_BENCH_TEST} example_oracle_plugin)
vo_bench_add_cli_test(sample_conditions_test SRCS sample_conditions_test.cc LINK_LIBS vo_benchmark nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(synth_command_test SRCS synth_command_test.cc LINK_LIBS vo_gta_capture_format)
vo_bench_add_cli_test(report_command_test SRCS report_command_test.cc LINK_LIBS vo_reports)
# The bad-input suite of issue 12 (docs/robustness.md); .ci/run runs it under ASan and UBSan too.
vo_bench_add_cli_test(bad_input_test SRCS bad_input_test.cc LINK_LIBS vo_benchmark vo_gta_capture_format)
vo_bench_add_cli_test(tag_command_test SRCS tag_command_test.cc LINK_LIBS vo_benchmark vo_loaders nlohmann_json::nlohmann_json)
vo_bench_add_cli_test(store_command_test SRCS store_command_test.cc LINK_LIBS vo_benchmark)
target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
# Its PostgreSQL cases again, against a throwaway server (CTest label `postgres`).
add_test(NAME postgres_store_commands
         COMMAND ${PROJECT_SOURCE_DIR}/tests/cluster/with_postgres.sh $<TARGET_FILE:${VO_BENCH_TEST}>
                 --gtest_filter=*Postgres*)
set_tests_properties(postgres_store_commands PROPERTIES LABELS postgres SKIP_RETURN_CODE 77 TIMEOUT 600)

# A real one-node Slurm cluster (tests/cluster/with_slurm.sh starts munged,
# slurmctld and slurmd and stops them by pid): CTest label `slurm`. Not
# discovered case by case: it only means something with the cluster up.
add_executable(cli_slurm_test slurm_test.cc)
target_link_libraries(cli_slurm_test PRIVATE vo_benchmark vo_bench_test_support GTest::gtest_main GTest::gmock)
target_compile_definitions(cli_slurm_test PRIVATE VO_BENCH_EXECUTABLE="$<TARGET_FILE:vo-bench>"
  VO_BENCH_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
add_dependencies(cli_slurm_test vo-bench)
vo_bench_set_warnings(cli_slurm_test)
add_test(NAME slurm_submit COMMAND ${PROJECT_SOURCE_DIR}/tests/cluster/with_slurm.sh $<TARGET_FILE:cli_slurm_test>)
set_tests_properties(slurm_submit PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 1800)
vo_bench_add_cli_test(new_user_test SRCS new_user_test.cc LINK_LIBS vo_benchmark nlohmann_json::nlohmann_json)
