# The vo-bench command line. The runner, plugin interface and results store
# join this folder as the vo_benchmark library.
add_library(vo_bench_memory_tuning STATIC common/memory_tuning.cc)
target_include_directories(vo_bench_memory_tuning PUBLIC ${PROJECT_SOURCE_DIR})
vo_bench_set_warnings(vo_bench_memory_tuning)

find_package(SQLite3 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)

# The harness: results store, method manifests, runner (and, in backends/,
# the VO backends). Add backend sources to this one target.
vo_bench_add_library(vo_benchmark
  SRCS
    results_store.cc
    method_manifest.cc
    runner.cc
    backend_factory.cc
  PUBLIC_LINK_LIBS vo_loaders vo_metrics nlohmann_json::nlohmann_json ${OpenCV_LIBS} SQLite::SQLite3 Threads::Threads)
target_include_directories(vo_benchmark PUBLIC ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(vo_benchmark PRIVATE VO_BENCH_METHODS_DIR="${PROJECT_SOURCE_DIR}/methods")

add_executable(vo-bench
  cli/main.cc
  cli/table.cc
  cli/eval_command.cc
  cli/simulate_command.cc
  cli/run_command.cc
  cli/datasets_command.cc
  cli/validate_command.cc
  cli/synth_command.cc
  cli/report_command.cc
  cli/import_command.cc
  cli/third_party_log.cc)
target_include_directories(vo-bench PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(vo-bench PRIVATE vo_reports vo_benchmark vo_gta_synth vo_loaders vo_metrics vo_bench_memory_tuning
  CLI11::CLI11 nlohmann_json::nlohmann_json)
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

# VO backends: oracle, classical, shared-library (C ABI) and external-process.
# Their own library so that backend tests build without the runner; the
# harness target links it.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d video)
find_package(Ceres REQUIRED)
vo_bench_add_library(vo_benchmark_backends
  SRCS
    backends/backend_common.cc
    backends/oracle_backend.cc
    backends/classical_backend.cc
    backends/ground_scale.cc
    backends/shared_library_backend.cc
    backends/process_backend.cc
  PUBLIC_LINK_LIBS vo_loaders vo_metrics nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads
  PRIVATE_LINK_LIBS Ceres::ceres ${CMAKE_DL_LIBS})
target_include_directories(vo_benchmark_backends PUBLIC ${OpenCV_INCLUDE_DIRS})
if(TARGET vo_benchmark)
  target_link_libraries(vo_benchmark PUBLIC vo_benchmark_backends)
endif()

# The example C plugin (the oracle behind the C ABI), plus two broken builds of
# it that the backend tests load: one for another ABI version, one without
# the entry symbol.
enable_language(C)
set(VO_BENCH_C_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wstrict-prototypes)
foreach(variant example_oracle_plugin example_oracle_plugin_abi99 example_oracle_plugin_no_entry)
  add_library(${variant} MODULE plugins/example_oracle_plugin.c)
  set_target_properties(${variant} PROPERTIES PREFIX "" C_STANDARD 99 C_STANDARD_REQUIRED ON C_VISIBILITY_PRESET hidden)
  target_include_directories(${variant} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${variant} PRIVATE m)
  target_compile_options(${variant} PRIVATE ${VO_BENCH_C_WARNING_FLAGS} $<$<BOOL:${VO_BENCH_WERROR}>:-Werror>)
endforeach()
target_compile_definitions(example_oracle_plugin_abi99 PRIVATE EXAMPLE_PLUGIN_ABI_VERSION=99u)
target_compile_definitions(example_oracle_plugin_no_entry PRIVATE EXAMPLE_PLUGIN_NO_ENTRY)

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_backend_bench SRCS bench/backend_bench.cc LINK_LIBS vo_benchmark_backends)
  target_compile_definitions(vo_bench_backend_bench PRIVATE VO_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")
  vo_bench_add_benchmark(vo_bench_runner_bench SRCS bench/runner_bench.cc LINK_LIBS vo_benchmark vo_bench_memory_tuning)
  target_compile_definitions(vo_bench_runner_bench PRIVATE VO_BENCH_METHODS_DIR="${PROJECT_SOURCE_DIR}/methods"
                                                           VO_BENCH_DEFAULT_FIXTURES="${PROJECT_SOURCE_DIR}/../shared/fixtures")
endif()

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_synth_bench SRCS bench/synth_bench.cc LINK_LIBS vo_gta_synth)
endif()
