find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# kitti_raw: OXTS geodetic -> local ENU; youtube: video files.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgcodecs videoio)
# nuscenes: streaming parse of the 1-2 GB JSON tables.
find_package(simdjson REQUIRED)

vo_bench_add_library(vo_loaders
  SRCS
    sequence.cc
    sequence_json.cc
    frame_tags.cc
    dataset_paths.cc
    registry.cc
    image_file.cc
    arrow_ipc.cc
    argoverse2.cc
    calib_parsers.cc
    kitti_odometry.cc
    kitti_raw.cc
    youtube.cc
    gta.cc
    condition_phrases.cc
    json_rows.cc
    nuscenes_index.cc
    nuscenes_tokens.cc
    nuscenes.cc
    plain.cc
    condition_vocabulary.cc
    sequence_validation.cc
  PUBLIC_LINK_LIBS vo_metrics vo_gta_capture_format vo_util nlohmann_json::nlohmann_json ${OpenCV_LIBS}
  PRIVATE_LINK_LIBS PkgConfig::LZ4 PkgConfig::ZSTD simdjson::simdjson ${GeographicLib_LIBRARIES})

# nuScenes index benchmark: synthetic trainval-scale tables and the loader
# timing program (driven by tools/bench_nuscenes_index.sh).
if(VO_BENCH_BENCHMARKS)
  add_executable(make_nuscenes_tables tools/make_nuscenes_tables.cc)
  vo_bench_set_warnings(make_nuscenes_tables)
  add_executable(vo_bench_nuscenes_index bench/nuscenes_index_bench.cc)
  target_link_libraries(vo_bench_nuscenes_index PRIVATE vo_loaders)
  vo_bench_set_warnings(vo_bench_nuscenes_index)
endif()

# Image-derived condition tags (vo-bench tag): OpenCV measures per frame and
# over a window of frames, their cache, and how they meet dataset labels.
add_subdirectory(conditions)
