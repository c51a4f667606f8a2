cmake_minimum_required(VERSION 3.22)
project(vo_bench VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VO_BENCH_TESTS "Build the GoogleTest suites" ON)
option(VO_BENCH_BENCHMARKS "Build the Google Benchmark programs" ON)
option(VO_BENCH_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(VO_BENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VO_BENCH_FUZZ "Build the libFuzzer targets (clang only; every library instrumented, tests/fuzz)" OFF)
option(VO_BENCH_PYTHON "Build the vobench Python module (needs pybind11-dev and python3-numpy; skipped with a message when they are missing)" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(VoBenchHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

if(VO_BENCH_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
endif()
if(VO_BENCH_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Found before any library is defined: the module is a shared object that
# links every folder's static library, so all of them are compiled as PIC.
if(VO_BENCH_PYTHON)
  include(VoBenchPython)
endif()
if(VO_BENCH_PYTHON_FOUND)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Version string compiled into the tool; every stored result records it.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/vo_bench/version.h @ONLY)

# Folder order is dependency order (no arrows back, checked by
# scripts/check-layering.sh): util <- metrics <- gta_capture_format <- loaders
# <- benchmark <- reports <- cli. docs/architecture.md says what each owns.
if(VO_BENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "VO_BENCH_FUZZ needs clang (-fsanitize=fuzzer): CXX=clang++-14 CC=clang-14")
  endif()
  # Coverage for libFuzzer and ASan/UBSan in every library the targets link.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(util)
add_subdirectory(metrics)
add_subdirectory(gta_capture_format)
add_subdirectory(loaders)
add_subdirectory(benchmark)
add_subdirectory(reports)
add_subdirectory(cli)
if(VO_BENCH_PYTHON_FOUND)
  add_subdirectory(python)
endif()

if(VO_BENCH_TESTS)
  add_subdirectory(tests)
endif()
if(VO_BENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
