# Small helpers in the style of COLMAP's CMakeHelper: one library target per
# module folder, one test executable per suite, warnings on everywhere.

set(VO_BENCH_WARNING_FLAGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual)
# GCC 12 reports -Wrestrict on std::string concatenation at -O3, a known false
# positive in libstdc++'s inlined char_traits::copy (GCC PR 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND VO_BENCH_WARNING_FLAGS -Wno-restrict)
endif()

function(vo_bench_set_warnings target)
  target_compile_options(${target} PRIVATE ${VO_BENCH_WARNING_FLAGS})
  if(VO_BENCH_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(VO_BENCH_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

# vo_bench_add_library(NAME SRCS ... PUBLIC_LINK_LIBS ... PRIVATE_LINK_LIBS ...)
function(vo_bench_add_library name)
  cmake_parse_arguments(ARG "" "" "SRCS;PUBLIC_LINK_LIBS;PRIVATE_LINK_LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SRCS})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated)
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LINK_LIBS} PRIVATE ${ARG_PRIVATE_LINK_LIBS})
  vo_bench_set_warnings(${name})
endfunction()

# vo_bench_add_test(SUITE SRCS ... LINK_LIBS ...): the test executable
# "<folder>_<SUITE>" (tests/metrics + pose_test -> metrics_pose_test; a suite
# that already starts with the folder's name keeps it), registered with CTest
# through gtest_discover_tests so each TEST is its own CTest case. Sets
# VO_BENCH_TEST in the caller's scope to the target name.
function(vo_bench_add_test suite)
  cmake_parse_arguments(ARG "" "" "SRCS;LINK_LIBS" ${ARGN})
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  if(suite MATCHES "^${folder}_")
    set(name ${suite})
  else()
    set(name ${folder}_${suite})
  endif()
  add_executable(${name} ${ARG_SRCS})
  target_link_libraries(${name} PRIVATE ${ARG_LINK_LIBS} vo_bench_test_support GTest::gtest_main GTest::gmock)
  vo_bench_set_warnings(${name})
  include(GoogleTest)
  # XDG_CACHE_HOME: loaders keep their caches (the nuScenes index, condition
  # tags) in the user's cache folder; under CTest that is one in the build tree.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "VO_BENCH_FIXTURES=${PROJECT_SOURCE_DIR}/../shared/fixtures;XDG_CACHE_HOME=${PROJECT_BINARY_DIR}/test-cache")
  set(VO_BENCH_TEST ${name} PARENT_SCOPE)
endfunction()

function(vo_bench_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SRCS;LINK_LIBS" ${ARGN})
  add_executable(${name} ${ARG_SRCS})
  target_link_libraries(${name} PRIVATE ${ARG_LINK_LIBS} benchmark::benchmark)
  vo_bench_set_warnings(${name})
endfunction()
