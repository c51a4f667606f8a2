vo_bench_add_library(vo_gta_capture_format
  SRCS
    conventions.cc
    capture_io.cc
    validator.cc
    gtavision_import.cc
  PUBLIC_LINK_LIBS vo_metrics nlohmann_json::nlohmann_json)
add_subdirectory(synth)
