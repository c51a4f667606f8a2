# The vo-bench command line. The runner, plugin interface and results store
# join this folder as the vo_benchmark library.
add_executable(vo-bench
  cli/main.cc
  cli/table.cc
  cli/eval_command.cc
  cli/simulate_command.cc)
target_include_directories(vo-bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(vo-bench PRIVATE vo_metrics CLI11::CLI11 nlohmann_json::nlohmann_json)
vo_bench_set_warnings(vo-bench)
