find_package(OpenCV REQUIRED COMPONENTS core imgcodecs)
vo_bench_add_test(gta_capture_format_test SRCS gta_capture_format_test.cc
  LINK_LIBS vo_gta_capture_format ${OpenCV_LIBS})
vo_bench_add_test(gta_loader_test SRCS gta_loader_test.cc LINK_LIBS vo_loaders vo_gta_capture_format)
vo_bench_add_test(gta_synth_test SRCS synth_test.cc
  LINK_LIBS vo_gta_synth vo_loaders vo_gta_capture_format opencv_core opencv_imgproc opencv_imgcodecs)
