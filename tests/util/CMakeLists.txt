foreach(suite did_you_mean util)
  vo_bench_add_test(${suite}_test SRCS ${suite}_test.cc LINK_LIBS vo_util)
endforeach()
