# The ground module: what every other folder may use and nothing here uses
# from them (input errors, number formatting, UTC timestamps, allocator tuning).
vo_bench_add_library(vo_util
  SRCS
    memory_tuning.cc
    number_format.cc
    utc_time.cc)
