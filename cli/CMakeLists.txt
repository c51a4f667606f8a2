# The vo-bench command line: one file per command (a thin RunXxx over the
# libraries below), on top of every other folder and included by none.
add_executable(vo-bench
  main.cc
  arguments.cc
  table.cc
  eval_command.cc
  simulate_command.cc
  run_command.cc
  datasets_command.cc
  validate_command.cc
  synth_command.cc
  report_command.cc
  import_command.cc
  tag_command.cc
  submit_command.cc
  third_party_log.cc)
target_include_directories(vo-bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(vo-bench PRIVATE vo_reports vo_benchmark vo_gta_synth vo_conditions vo_loaders vo_metrics vo_util
  CLI11::CLI11 nlohmann_json::nlohmann_json)
vo_bench_set_warnings(vo-bench)
