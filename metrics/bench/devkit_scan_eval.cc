// The KITTI odometry devkit's evaluation of one sequence, as its
// evaluate_odometry.cpp computes it, for timing `vo-bench eval` against on the
// same files (metrics/bench/bench_eval_vs_devkit.sh). Written from the
// algorithm as described in ../shared/research/existing-tools.md section 2:
// poses read with fscanf into 4x4 double matrices; cumulative GT distances in
// single precision; for every 10th frame and each length 100..800 m, the end
// found by scanning forward from the start (the first frame strictly beyond);
// error pose inv(inv(E_f) E_j) inv(G_f) G_j with a general 4x4 inverse
// (Gauss-Jordan); rotation error acos of the float trace, translation norm in
// float; the pooled means. Plot files, gnuplot and the mail notifier are left
// out: only the computation the devkit's numbers come from is timed.
//   vo_bench_devkit_scan GT.txt EST.txt      prints segments, t_err [%], r_err [deg/100m]
#include <cmath>
#include <cstdio>
#include <numbers>
#include <utility>
#include <vector>

namespace {

struct Matrix4 {
  double v[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};

Matrix4 Multiply(const Matrix4& a, const Matrix4& b) {
  Matrix4 c;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a.v[i][k] * b.v[k][j];
      c.v[i][j] = s;
    }
  }
  return c;
}

// Gauss-Jordan elimination with partial pivoting, as a general matrix class
// inverts (the devkit's Matrix::inv makes no use of the rigid structure).
Matrix4 Inverse(const Matrix4& m) {
  double a[4][8];
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      a[i][j] = m.v[i][j];
      a[i][j + 4] = i == j ? 1.0 : 0.0;
    }
  }
  for (int col = 0; col < 4; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 4; ++r) {
      if (std::fabs(a[r][col]) > std::fabs(a[pivot][col])) pivot = r;
    }
    for (int j = 0; j < 8; ++j) std::swap(a[col][j], a[pivot][j]);
    const double p = a[col][col];
    for (int j = 0; j < 8; ++j) a[col][j] /= p;
    for (int r = 0; r < 4; ++r) {
      if (r == col) continue;
      const double f = a[r][col];
      for (int j = 0; j < 8; ++j) a[r][j] -= f * a[col][j];
    }
  }
  Matrix4 inv;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) inv.v[i][j] = a[i][j + 4];
  }
  return inv;
}

bool LoadPoses(const char* path, std::vector<Matrix4>& poses) {
  std::FILE* fp = std::fopen(path, "r");
  if (fp == nullptr) return false;
  Matrix4 p;
  while (std::fscanf(fp, "%lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf %lf", &p.v[0][0], &p.v[0][1], &p.v[0][2],
                     &p.v[0][3], &p.v[1][0], &p.v[1][1], &p.v[1][2], &p.v[1][3], &p.v[2][0], &p.v[2][1], &p.v[2][2],
                     &p.v[2][3]) == 12) {
    poses.push_back(p);
  }
  std::fclose(fp);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s GT.txt EST.txt\n", argv[0]);
    return 2;
  }
  std::vector<Matrix4> gt, est;
  if (!LoadPoses(argv[1], gt) || !LoadPoses(argv[2], est) || gt.size() != est.size() || gt.empty()) {
    std::fprintf(stderr, "cannot read equal-length pose files\n");
    return 1;
  }
  std::vector<float> dist{0.0f};
  for (std::size_t i = 1; i < gt.size(); ++i) {
    const double dx = gt[i - 1].v[0][3] - gt[i].v[0][3];
    const double dy = gt[i - 1].v[1][3] - gt[i].v[1][3];
    const double dz = gt[i - 1].v[2][3] - gt[i].v[2][3];
    dist.push_back(dist.back() + static_cast<float>(std::sqrt(dx * dx + dy * dy + dz * dz)));
  }
  const float lengths[] = {100, 200, 300, 400, 500, 600, 700, 800};
  double t_sum = 0, r_sum = 0;
  std::size_t segments = 0;
  for (std::size_t first = 0; first < gt.size(); first += 10) {
    for (float len : lengths) {
      long last = -1;
      for (std::size_t i = first; i < dist.size(); ++i) {
        if (dist[i] > dist[first] + len) {
          last = static_cast<long>(i);
          break;
        }
      }
      if (last < 0) continue;
      const auto l = static_cast<std::size_t>(last);
      const Matrix4 delta_gt = Multiply(Inverse(gt[first]), gt[l]);
      const Matrix4 delta_est = Multiply(Inverse(est[first]), est[l]);
      const Matrix4 error = Multiply(Inverse(delta_est), delta_gt);
      const float a = static_cast<float>(error.v[0][0]), b = static_cast<float>(error.v[1][1]),
                  c = static_cast<float>(error.v[2][2]);
      const float d = 0.5f * (a + b + c - 1.0f);
      const float r_err = std::acos(std::fmax(std::fmin(d, 1.0f), -1.0f));
      const float dx = static_cast<float>(error.v[0][3]), dy = static_cast<float>(error.v[1][3]),
                  dz = static_cast<float>(error.v[2][3]);
      const float t_err = std::sqrt(dx * dx + dy * dy + dz * dz);
      t_sum += t_err / len;
      r_sum += r_err / len;
      ++segments;
    }
  }
  if (segments == 0) {
    std::printf("segments 0\n");
    return 0;
  }
  std::printf("segments %zu t_err %.6f %% r_err %.6f deg/100m\n", segments, 100.0 * t_sum / static_cast<double>(segments),
              100.0 * 180.0 / std::numbers::pi * r_sum / static_cast<double>(segments));
  return 0;
}
