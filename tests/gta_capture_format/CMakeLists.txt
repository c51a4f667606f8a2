find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
vo_bench_add_test(gta_capture_format_test SRCS gta_capture_format_test.cc LINK_LIBS vo_gta_capture_format ${OpenCV_LIBS})
vo_bench_add_test(synth_test SRCS synth_test.cc LINK_LIBS vo_gta_synth vo_loaders vo_gta_capture_format ${OpenCV_LIBS})
