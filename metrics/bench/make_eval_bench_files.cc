// Writes a GT and an estimate trajectory in the KITTI pose format for the
// `vo-bench eval` timing (metrics/bench/bench_eval_vs_devkit.sh): a random
// drive with stops and reversals at 0.09 m a frame (KITTI's ~0.9 m at 10 Hz,
// sampled at 100 Hz), printed like the KITTI ground truth files ("%e", 7
// significant digits; rotations orthonormal to ~1e-7 as in real files).
//   make_eval_bench_files POSES GT.txt EST.txt
#include <cstdio>
#include <cstdlib>
#include <string>

#include "metrics/synthetic_drive.h"

namespace {

bool Write(const char* path, const vo::Trajectory& t) {
  std::FILE* f = std::fopen(path, "w");
  if (f == nullptr) return false;
  for (const vo::Rigid3d& p : t.poses) {
    const Eigen::Matrix3d& r = p.rotation;
    std::fprintf(f, "%e %e %e %e %e %e %e %e %e %e %e %e\n", r(0, 0), r(0, 1), r(0, 2), p.translation.x(), r(1, 0),
                 r(1, 1), r(1, 2), p.translation.y(), r(2, 0), r(2, 1), r(2, 2), p.translation.z());
  }
  return std::fclose(f) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s POSES GT.txt EST.txt\n", argv[0]);
    return 2;
  }
  const std::size_t n = std::strtoul(argv[1], nullptr, 10);
  vo::Trajectory gt = vo::RandomDrive(n, 7);
  for (vo::Rigid3d& p : gt.poses) p.translation *= 0.1;  // 100 Hz
  vo::EstimateNoise noise;
  noise.scale = 0.97;
  noise.translation_sigma_m = 0.002;
  noise.rotation_sigma_rad = 0.0002;
  const vo::Trajectory est = vo::NoisyEstimate(gt, 8, noise);
  if (!Write(argv[2], gt) || !Write(argv[3], est)) {
    std::fprintf(stderr, "cannot write the files\n");
    return 1;
  }
  return 0;
}
