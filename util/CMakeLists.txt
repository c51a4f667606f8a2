# The ground module: what every other folder may use and nothing here uses
# from them (input errors, did-you-mean suggestions, the rules for opening
# input files and writing output files, the finite-number rule, terminal
# escaping, number formatting, UTC timestamps, allocator tuning).
vo_bench_add_library(vo_util
  SRCS
    did_you_mean.cc
    finite_number.cc
    input_file.cc
    memory_tuning.cc
    number_format.cc
    output_file.cc
    terminal_text.cc
    utc_time.cc)
