find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
vo_bench_add_library(vo_conditions
  SRCS
    image_input.cc
    frame_measures.cc
    lens_contamination.cc
    sequence_tagger.cc
    tag_cache.cc
    inferred_tags.cc
    image_folder.cc
  PUBLIC_LINK_LIBS vo_loaders vo_util opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
target_include_directories(vo_conditions PUBLIC ${OpenCV_INCLUDE_DIRS})

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_conditions_bench SRCS bench/conditions_bench.cc LINK_LIBS vo_conditions vo_gta_synth)
endif()
