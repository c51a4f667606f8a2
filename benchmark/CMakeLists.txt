# The harness: the backend contract and its built-in backends, method
# manifests, the runner, the results store and the importers that write to it.
find_package(SQLite3 REQUIRED)
# The PostgreSQL store (libpq, Debian's libpq-dev), beside the SQLite one.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d video)
find_package(Ceres REQUIRED)

# VO backends: the contract (backend.h), oracle, classical, shared-library
# (C ABI) and external-process. Their own library so that backend tests build
# without the runner and the store.
vo_bench_add_library(vo_benchmark_backends
  SRCS
    backend.cc
    backends/oracle_backend.cc
    backends/classical_backend.cc
    backends/ground_scale.cc
    backends/shared_library_backend.cc
    backends/process_backend.cc
  PUBLIC_LINK_LIBS vo_loaders vo_metrics vo_util nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads
  PRIVATE_LINK_LIBS Ceres::ceres ${CMAKE_DL_LIBS})
target_include_directories(vo_benchmark_backends PUBLIC ${OpenCV_INCLUDE_DIRS})

vo_bench_add_library(vo_benchmark
  SRCS
    results_store.cc
    results_json.cc
    sequence_diagnostics.cc
    store/sql_connection.cc
    store/sqlite_connection.cc
    store/postgres_connection.cc
    store/schema.cc
    store/store_location.cc
    cluster/program.cc
    cluster/slurm.cc
    results_import.cc
    method_manifest.cc
    runner.cc
    backend_factory.cc
  PUBLIC_LINK_LIBS vo_benchmark_backends vo_conditions vo_loaders vo_metrics vo_util nlohmann_json::nlohmann_json ${OpenCV_LIBS}
                   SQLite::SQLite3 Threads::Threads
  PRIVATE_LINK_LIBS PkgConfig::LIBPQ)
target_compile_definitions(vo_benchmark PRIVATE VO_BENCH_METHODS_DIR="${PROJECT_SOURCE_DIR}/methods")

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
  vo_bench_add_benchmark(vo_bench_store_bench SRCS bench/store_bench.cc LINK_LIBS vo_benchmark)
  vo_bench_add_benchmark(vo_bench_runner_bench SRCS bench/runner_bench.cc LINK_LIBS vo_benchmark)
  vo_bench_add_benchmark(vo_bench_classical_bench SRCS bench/classical_bench.cc LINK_LIBS vo_benchmark_backends vo_gta_synth)
  target_compile_definitions(vo_bench_runner_bench PRIVATE VO_BENCH_METHODS_DIR="${PROJECT_SOURCE_DIR}/methods"
                                                           VO_BENCH_DEFAULT_FIXTURES="${PROJECT_SOURCE_DIR}/../shared/fixtures")
endif()
