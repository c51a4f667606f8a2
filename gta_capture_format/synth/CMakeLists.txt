# The built-in rendered sample (`vo-bench synth`): procedural scene, camera
# paths, CPU ray caster, condition effects, clip planning and writing.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
vo_bench_add_library(vo_gta_synth
  SRCS
    scene.cc
    camera_path.cc
    render.cc
    conditions.cc
    sample.cc
  PUBLIC_LINK_LIBS vo_gta_capture_format vo_metrics opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
target_include_directories(vo_gta_synth PUBLIC ${OpenCV_INCLUDE_DIRS})

if(VO_BENCH_BENCHMARKS)
  vo_bench_add_benchmark(vo_bench_synth_bench SRCS bench/synth_bench.cc LINK_LIBS vo_gta_synth)
endif()
