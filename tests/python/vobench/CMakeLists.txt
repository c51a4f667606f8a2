# The vobench module's tests (pytest, under the interpreter the module is built
# for): one CTest case per file so that ctest -j runs them side by side.
# Fixture-based checks skip with a message when ../shared/fixtures is absent.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE VO_BENCH_NO_PYTEST
                OUTPUT_QUIET ERROR_QUIET)
if(VO_BENCH_NO_PYTEST)
  message(STATUS "pytest not found for ${Python3_EXECUTABLE}: the vobench tests are not registered (Debian: python3-pytest)")
  return()
endif()
set(VO_BENCH_PYTEST_ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;VO_BENCH_EXECUTABLE=$<TARGET_FILE:vo-bench>;VO_BENCH_FIXTURES=${PROJECT_SOURCE_DIR}/../shared/fixtures;VO_BENCH_CMAKE=${CMAKE_COMMAND};VO_BENCH_BUILD_DIR=${PROJECT_BINARY_DIR}")
# Each case has its own --basetemp: pytest sessions that share the default
# /tmp/pytest-of-USER root prune each other's numbered folders and lock files
# (pytest-dev/pytest#5456), and ctest -j runs them side by side.
set(VO_BENCH_PYTEST ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider)
foreach(suite metrics_parity datasets_parity stores bad_input frame_pairs method_helper docs_examples install)
  add_test(NAME python_vobench_${suite}
           COMMAND ${VO_BENCH_PYTEST} --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${suite}
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py)
  set_tests_properties(python_vobench_${suite} PROPERTIES
    ENVIRONMENT "${VO_BENCH_PYTEST_ENVIRONMENT}"
    TIMEOUT 600)
endforeach()
# The store suite's PostgreSQL case against a throwaway server (initdb + pg_ctl
# in a temp folder, 127.0.0.1 and a unix socket only; skipped without Debian's
# postgresql).
add_test(NAME python_vobench_stores_postgres
         COMMAND ${PROJECT_SOURCE_DIR}/tests/cluster/with_postgres.sh
                 ${VO_BENCH_PYTEST} --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-stores_postgres
                 ${CMAKE_CURRENT_SOURCE_DIR}/test_stores.py -k postgres)
set_tests_properties(python_vobench_stores_postgres PROPERTIES LABELS postgres SKIP_RETURN_CODE 77 TIMEOUT 600
  ENVIRONMENT "${VO_BENCH_PYTEST_ENVIRONMENT}")
