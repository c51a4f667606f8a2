vo_bench_add_test(backends_test SRCS backends_test.cc LINK_LIBS vo_benchmark_backends)
add_dependencies(${VO_BENCH_TEST} example_oracle_plugin example_oracle_plugin_abi99 example_oracle_plugin_no_entry)
target_compile_definitions(${VO_BENCH_TEST} PRIVATE
  VO_EXAMPLE_PLUGIN="$<TARGET_FILE:example_oracle_plugin>"
  VO_EXAMPLE_PLUGIN_ABI99="$<TARGET_FILE:example_oracle_plugin_abi99>"
  VO_EXAMPLE_PLUGIN_NO_ENTRY="$<TARGET_FILE:example_oracle_plugin_no_entry>"
  VO_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python")

vo_bench_add_test(ground_scale_test SRCS ground_scale_test.cc LINK_LIBS vo_benchmark_backends)

foreach(suite runner method_manifest)
  vo_bench_add_test(${suite}_test SRCS ${suite}_test.cc LINK_LIBS vo_benchmark)
  target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
vo_bench_add_test(results_store_test SRCS results_store_test.cc LINK_LIBS vo_benchmark)

# python/xvo_backend.py without PyTorch or weights: output-to-pose conversion, set-up
# messages, import scan, protocol with a fake model (tests/python). Stdlib only.
find_program(VO_BENCH_PYTHON3 NAMES python3)
if(VO_BENCH_PYTHON3)
  add_test(NAME python_xvo_backend_test
           COMMAND ${VO_BENCH_PYTHON3} -m unittest discover -s ${PROJECT_SOURCE_DIR}/tests/python -p "test_xvo_backend.py" -v)
  # The adapter through real PyTorch (Debian's python3-torch; the script finds the
  # Python that has it) and `vo-bench run` on the 51 real KITTI 06 frames, with the
  # stand-in model package tests/python/xvo_standin. Exit 77 = skipped: no torch
  # or no ../shared/fixtures.
  add_test(NAME python_xvo_torch_test COMMAND ${VO_BENCH_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/python/test_xvo_torch.py)
  set_tests_properties(python_xvo_torch_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
    ENVIRONMENT "VO_BENCH_EXECUTABLE=$<TARGET_FILE:vo-bench>;VO_BENCH_FIXTURES=${PROJECT_SOURCE_DIR}/../shared/fixtures")
else()
  message(STATUS "python3 not found: python_xvo_backend_test and python_xvo_torch_test are not registered")
endif()

# The store's suite again, its PostgreSQL cases against a throwaway server
# (initdb + pg_ctl in a temp folder, 127.0.0.1 and a unix socket only).
add_test(NAME postgres_results_store
         COMMAND ${PROJECT_SOURCE_DIR}/tests/cluster/with_postgres.sh $<TARGET_FILE:${VO_BENCH_TEST}>
                 --gtest_filter=*postgres*:*Postgres*)
set_tests_properties(postgres_results_store PROPERTIES LABELS postgres SKIP_RETURN_CODE 77 TIMEOUT 300)
