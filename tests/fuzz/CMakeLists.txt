# libFuzzer targets: only clang has -fsanitize=fuzzer. The reader's source is
# compiled into the target itself so that only it is instrumented and the
# target does not depend on the rest of vo_loaders. Build in its own directory:
#   CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target feather_fuzzer
#   build-fuzz/tests/fuzz/feather_fuzzer -max_total_time=300 CORPUS_DIR SEED_DIR
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_executable(feather_fuzzer feather_fuzzer.cc ${PROJECT_SOURCE_DIR}/loaders/arrow_ipc.cc)
  target_include_directories(feather_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(feather_fuzzer PRIVATE lz4 zstd)
  target_compile_options(feather_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(feather_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  vo_bench_set_warnings(feather_fuzzer)

  # build-fuzz/tests/fuzz/calib_fuzzer -max_total_time=180 CORPUS_DIR ../shared/fixtures/kitti/calib
  add_executable(calib_fuzzer calib_fuzzer.cc ${PROJECT_SOURCE_DIR}/loaders/calib_parsers.cc
                              ${PROJECT_SOURCE_DIR}/metrics/pose.cc)
  target_include_directories(calib_fuzzer PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(calib_fuzzer PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_compile_options(calib_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer)
  target_link_options(calib_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
  vo_bench_set_warnings(calib_fuzzer)
endif()
