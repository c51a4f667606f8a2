find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)

vo_bench_add_library(vo_loaders
  SRCS
    sequence.cc
    dataset_paths.cc
    registry.cc
    arrow_ipc.cc
  PUBLIC_LINK_LIBS vo_metrics nlohmann_json::nlohmann_json
  PRIVATE_LINK_LIBS PkgConfig::LZ4 PkgConfig::ZSTD)
