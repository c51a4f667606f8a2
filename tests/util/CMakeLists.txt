vo_bench_add_test(util_test SRCS util_test.cc LINK_LIBS vo_util)
