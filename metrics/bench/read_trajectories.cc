// The text-parse floor of `vo-bench eval`: reads the two files with the same
// reader (metrics/trajectory_io) and nothing else.
//   vo_bench_read_trajectories GT.txt EST.txt
#include <cstdio>
#include <exception>

#include "metrics/trajectory_io.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s GT.txt EST.txt\n", argv[0]);
    return 2;
  }
  try {
    const vo::Trajectory gt = vo::ReadTrajectory(argv[1]);
    const vo::Trajectory est = vo::ReadTrajectory(argv[2]);
    std::printf("%zu %zu poses\n", gt.size(), est.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
