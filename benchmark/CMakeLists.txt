# The vo-bench command line. The runner, plugin interface and results store
# join this folder as the vo_benchmark library.
add_library(vo_bench_memory_tuning STATIC common/memory_tuning.cc)
target_include_directories(vo_bench_memory_tuning PUBLIC ${PROJECT_SOURCE_DIR})
vo_bench_set_warnings(vo_bench_memory_tuning)

add_executable(vo-bench
  cli/main.cc
  cli/table.cc
  cli/eval_command.cc
  cli/simulate_command.cc)
target_include_directories(vo-bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(vo-bench PRIVATE vo_metrics vo_bench_memory_tuning CLI11::CLI11 nlohmann_json::nlohmann_json)
vo_bench_set_warnings(vo-bench)

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_metrics_bench SRCS bench/metrics_bench.cc LINK_LIBS vo_metrics vo_bench_memory_tuning)
endif()

# nuScenes index benchmark: synthetic trainval-scale tables and the loader timing
# program (driven by tools/bench_nuscenes_index.sh).
if(VO_BENCH_BENCHMARKS)
  add_executable(make_nuscenes_tables tools/make_nuscenes_tables.cc)
  vo_bench_set_warnings(make_nuscenes_tables)
  add_executable(vo_bench_nuscenes_index bench/nuscenes_index_bench.cc)
  target_link_libraries(vo_bench_nuscenes_index PRIVATE vo_loaders)
  vo_bench_set_warnings(vo_bench_nuscenes_index)
endif()
