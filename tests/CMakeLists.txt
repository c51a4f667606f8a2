add_library(vo_bench_test_support STATIC support/fixtures.cc)
target_include_directories(vo_bench_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vo_bench_test_support PUBLIC GTest::gtest)
# Fallback when a test binary is run by hand instead of through CTest.
target_compile_definitions(vo_bench_test_support PRIVATE
  VO_BENCH_DEFAULT_FIXTURES="${PROJECT_SOURCE_DIR}/../shared/fixtures")
vo_bench_set_warnings(vo_bench_test_support)

add_subdirectory(util)
add_subdirectory(metrics)
add_subdirectory(gta_capture_format)
add_subdirectory(loaders)
add_subdirectory(cli)
add_subdirectory(benchmark)
add_subdirectory(reports)
if(VO_BENCH_PYTHON_FOUND)
  add_subdirectory(python/vobench)
endif()

# Folder order is dependency order, file by file, and no include cycles.
find_program(VO_BENCH_LAYERING_PYTHON NAMES python3)
if(VO_BENCH_LAYERING_PYTHON)
  add_test(NAME architecture_layering
           COMMAND ${VO_BENCH_LAYERING_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check-layering.py ${PROJECT_SOURCE_DIR})
endif()
