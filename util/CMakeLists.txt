# The ground module: what every other folder may use and nothing here uses
# from them (input errors, did-you-mean suggestions, number formatting, UTC timestamps, allocator tuning).
vo_bench_add_library(vo_util
  SRCS
    did_you_mean.cc
    memory_tuning.cc
    number_format.cc
    utc_time.cc)
