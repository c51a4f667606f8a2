# libFuzzer targets, one per parser of user files (docs/robustness.md lists
# them). Built only with -DVO_BENCH_FUZZ=ON and clang, in their own build
# directory: the top-level CMakeLists then compiles every library with
# -fsanitize=fuzzer-no-link,address,undefined, so the coverage libFuzzer
# follows includes the readers themselves.
#   CXX=clang++-14 CC=clang-14 cmake -S . -B build-fuzz -DVO_BENCH_FUZZ=ON -DVO_BENCH_TESTS=OFF \
#       -DVO_BENCH_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target vo_bench_fuzzers
#   build-fuzz/tests/fuzz/trajectory_fuzzer -max_total_time=60 NEW_CORPUS tests/fuzz/corpus/trajectory_fuzzer
# .ci/run runs each for a bounded time on a copy of its corpus (scripts/run-fuzzers.sh).
find_package(SQLite3 REQUIRED)

add_custom_target(vo_bench_fuzzers)

function(vo_bench_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SRCS;LINK_LIBS" ${ARGN})
  add_executable(${name} ${name}.cc ${ARG_SRCS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${name} PRIVATE ${ARG_LINK_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  vo_bench_set_warnings(${name})
  add_dependencies(vo_bench_fuzzers ${name})
endfunction()

vo_bench_add_fuzzer(trajectory_fuzzer LINK_LIBS vo_metrics)
vo_bench_add_fuzzer(calib_fuzzer LINK_LIBS vo_loaders)
vo_bench_add_fuzzer(feather_fuzzer LINK_LIBS vo_loaders)
vo_bench_add_fuzzer(nuscenes_tables_fuzzer LINK_LIBS vo_loaders)
vo_bench_add_fuzzer(nuscenes_index_fuzzer LINK_LIBS vo_loaders)
vo_bench_add_fuzzer(plain_fuzzer LINK_LIBS vo_loaders)
vo_bench_add_fuzzer(gta_fuzzer LINK_LIBS vo_gta_capture_format)
vo_bench_add_fuzzer(gtavision_fuzzer LINK_LIBS vo_gta_capture_format)
# The manifest reader and the importers without the backends and the runner
# (Ceres, the process backend): their sources, and the store they write into.
vo_bench_add_fuzzer(manifest_fuzzer
  SRCS ${PROJECT_SOURCE_DIR}/benchmark/method_manifest.cc ${PROJECT_SOURCE_DIR}/benchmark/backend.cc
  LINK_LIBS vo_loaders)
target_compile_definitions(manifest_fuzzer PRIVATE VO_BENCH_METHODS_DIR="${PROJECT_SOURCE_DIR}/methods")
# The store's sources, not the vo_benchmark library: that would instrument the
# method backends (Ceres, the runner) as well, which no import input reaches.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FUZZ_LIBPQ REQUIRED IMPORTED_TARGET libpq)
set(store_sources results_import.cc results_store.cc results_json.cc sequence_diagnostics.cc store/sql_connection.cc
    store/sqlite_connection.cc store/postgres_connection.cc store/schema.cc store/store_location.cc)
list(TRANSFORM store_sources PREPEND ${PROJECT_SOURCE_DIR}/benchmark/)
vo_bench_add_fuzzer(import_fuzzer
  SRCS ${store_sources}
  LINK_LIBS vo_conditions vo_loaders vo_metrics SQLite::SQLite3 PkgConfig::FUZZ_LIBPQ)
