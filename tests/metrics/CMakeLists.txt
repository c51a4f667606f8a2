vo_bench_add_test(metrics_pose_test SRCS pose_test.cc LINK_LIBS vo_metrics)
