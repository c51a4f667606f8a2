# nuscenes_test reads tables through loaders/json_rows.h, so it needs simdjson's compile definitions too.
find_package(simdjson REQUIRED)
vo_bench_add_test(arrow_ipc_test SRCS arrow_ipc_test.cc LINK_LIBS vo_loaders)
# The fuzz corpus seeds it checks (and writes with VO_BENCH_WRITE_FUZZ_SEEDS=1).
target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus")
vo_bench_add_test(argoverse2_test SRCS argoverse2_test.cc LINK_LIBS vo_loaders)
vo_bench_add_test(kitti_test SRCS kitti_test.cc LINK_LIBS vo_loaders ${GeographicLib_LIBRARIES})
vo_bench_add_test(nuscenes_test SRCS nuscenes_test.cc LINK_LIBS vo_loaders simdjson::simdjson)
target_compile_definitions(${VO_BENCH_TEST} PRIVATE VO_BENCH_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/tests/fuzz/corpus")
vo_bench_add_test(youtube_test SRCS youtube_test.cc LINK_LIBS vo_loaders)
vo_bench_add_test(sequence_validation_test SRCS sequence_validation_test.cc LINK_LIBS vo_loaders)
vo_bench_add_test(gta_test SRCS gta_test.cc LINK_LIBS vo_loaders vo_gta_capture_format)
vo_bench_add_test(nuscenes_tokens_test SRCS nuscenes_tokens_test.cc LINK_LIBS vo_loaders simdjson::simdjson)
add_subdirectory(conditions)
