// Agreement with evo and kitti-odom-eval on the real fixture pairs
// (../shared/fixtures). Where a peer published a number it is written here
// with its provenance and compared to half a unit of its last printed digit.
// Where none is published, the peer's algorithm, as read in its code, is
// re-implemented below in the plainest way (4x4 matrices, Eigen's own
// quaternion and Umeyama, a search from every start, a sorted median): slow,
// independent of metrics/, and compared to 1e-9 relative.
//
// Peers read (facts restated, no code copied):
//  evo: MichaelGrupp/evo, evo/core/metrics.py (RPE.rpe_base, APE.ape_base,
//    PE.get_statistic), evo/core/filters.py (filter_pairs_by_index / _by_path),
//    evo/core/lie_algebra.py (se3_inverse = [R^T | -R^T t], so3_log_angle via
//    scipy Rotation.from_matrix(R).as_rotvec()), evo/core/sync.py
//    (matching_time_indices), evo/core/trajectory.py (align: Umeyama on
//    positions), the version with filters.filter_by_motion (v1.36.x, the
//    snapshot 26d0953 of ../shared/research/existing-tools.md).
//  kitti-odom-eval: Huangying-Zhan/kitti-odom-eval @7ef137a kitti_odometry.py
//    (eval: re-base with np.linalg.inv, 7dof = Umeyama with scale applied to
//    every pose; compute_RPE: frame keys i and i + 1, E = inv(gt_rel) pred_rel
//    with np.linalg.inv, mean of |t(E)| and mean of acos((trace - 1) / 2)).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "metrics/protocol.h"
#include "metrics/trajectory_io.h"
#include "metrics/trajectory_pairing.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using Matrix4 = Eigen::Matrix4d;
constexpr double kDeg = 180.0 / std::numbers::pi;

// ---------------------------------------------------------------- reference

std::vector<Matrix4> ToMatrices(const Trajectory& t) {
  std::vector<Matrix4> out;
  for (const Rigid3d& p : t.poses) {
    Matrix4 m = Matrix4::Identity();
    m.topLeftCorner<3, 3>() = p.rotation;
    m.topRightCorner<3, 1>() = p.translation;
    out.push_back(m);
  }
  return out;
}

Matrix4 TransposeInverse(const Matrix4& p) {  // evo lie.se3_inverse
  Matrix4 inv = Matrix4::Identity();
  inv.topLeftCorner<3, 3>() = p.topLeftCorner<3, 3>().transpose();
  inv.topRightCorner<3, 1>() = -(inv.topLeftCorner<3, 3>() * p.topRightCorner<3, 1>());
  return inv;
}

// evo so3_log_angle: the angle of the unit quaternion of R. Eigen's
// Quaterniond(Matrix3d) takes the same trace branch for the small error
// rotations here, and AngleAxis reads 2 atan2(|v|, |w|).
double LogAngle(const Eigen::Matrix3d& r) { return Eigen::AngleAxisd(Eigen::Quaterniond(r)).angle(); }

double TraceAngle(const Eigen::Matrix3d& r) { return std::acos(std::clamp((r.trace() - 1.0) / 2.0, -1.0, 1.0)); }

struct RefStats {
  std::size_t count = 0;
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};

RefStats Stats(std::vector<double> e) {
  RefStats s;
  s.count = e.size();
  std::sort(e.begin(), e.end());
  for (double v : e) {
    s.sse += v * v;
    s.mean += v;
  }
  s.mean /= static_cast<double>(e.size());
  s.rmse = std::sqrt(s.sse / static_cast<double>(e.size()));
  for (double v : e) s.std += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(s.std / static_cast<double>(e.size()));
  s.median = e.size() % 2 ? e[e.size() / 2] : 0.5 * (e[e.size() / 2 - 1] + e[e.size() / 2]);
  s.min = e.front();
  s.max = e.back();
  return s;
}

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

std::vector<double> Accumulated(const std::vector<Matrix4>& p) {
  std::vector<double> d{0.0};
  for (std::size_t i = 1; i < p.size(); ++i) {
    d.push_back(d.back() + (p[i].topRightCorner<3, 1>() - p[i - 1].topRightCorner<3, 1>()).norm());
  }
  return d;
}

// evo filter_pairs_by_path / filter_pairs_by_index, as written there.
Pairs EvoPairs(const std::vector<Matrix4>& p, double delta, const std::string& unit, bool all, double rel_tol) {
  Pairs pairs;
  if (unit == "f") {
    const auto d = static_cast<std::size_t>(delta);
    if (all) {
      for (std::size_t i = 0; i + d < p.size(); ++i) pairs.emplace_back(i, i + d);
    } else {
      for (std::size_t i = 0; i + d < p.size(); i += d) pairs.emplace_back(i, i + d);
    }
    return pairs;
  }
  if (all) {
    const std::vector<double> d = Accumulated(p);
    for (std::size_t i = 0; i + 1 < d.size(); ++i) {
      std::size_t best = i + 1;
      for (std::size_t k = i + 1; k < d.size(); ++k) {
        if (std::abs((d[k] - d[i]) - delta) < std::abs((d[best] - d[i]) - delta)) best = k;
      }
      if (std::abs((d[best] - d[i]) - delta) <= delta * rel_tol) pairs.emplace_back(i, best);
    }
    return pairs;
  }
  std::vector<std::size_t> ids;
  double path = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    path += (p[i].topRightCorner<3, 1>() - p[i == 0 ? 0 : i - 1].topRightCorner<3, 1>()).norm();
    if (path >= delta) {
      ids.push_back(i);
      path = 0;
    }
  }
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

struct RefRpe {
  RefStats trans, rot;
};

// evo RPE.rpe_base: E = inv(inv(Q_i) Q_j) inv(P_i) P_j with se3_inverse.
RefRpe EvoRpe(const std::vector<Matrix4>& ref, const std::vector<Matrix4>& est, const Pairs& pairs) {
  std::vector<double> t, r;
  for (const auto& [i, j] : pairs) {
    const Matrix4 q = TransposeInverse(ref[i]) * ref[j];
    const Matrix4 p = TransposeInverse(est[i]) * est[j];
    const Matrix4 e = TransposeInverse(q) * p;
    t.push_back(e.topRightCorner<3, 1>().norm());
    r.push_back(LogAngle(e.topLeftCorner<3, 3>()) * kDeg);
  }
  return {Stats(t), Stats(r)};
}

void ExpectMatches(const Statistics& s, const RefStats& ref, double rel, const std::string& what) {
  ASSERT_EQ(s.count, ref.count) << what;
  auto near = [&](double a, double b, const char* name) {
    EXPECT_NEAR(a, b, rel * std::abs(b) + 1e-15) << what << " " << name;
  };
  near(s.rmse, ref.rmse, "rmse");
  near(s.mean, ref.mean, "mean");
  near(s.median, ref.median, "median");
  near(s.std, ref.std, "std");
  near(s.min, ref.min, "min");
  near(s.max, ref.max, "max");
  near(s.sse, ref.sse, "sse");
}

// ------------------------------------------------------------------- evo_rpe

struct EvoRpeCase {
  std::string name;
  std::string estimate;
  double delta;
  std::string unit;  // evo's -u
  bool all_pairs;
};

class EvoRpeOnKitti00 : public ::testing::TestWithParam<EvoRpeCase> {};

// `evo_rpe kitti 00.txt EST -d D -u U [--all_pairs]` (pairs on the estimate,
// not aligned), with -r trans_part and -r angle_deg. evo publishes no value
// for these: the reference above is the algorithm its code runs.
TEST_P(EvoRpeOnKitti00, EveryStatisticAndThePairCount) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const Trajectory gt = ReadTrajectory(kitti / "poses/00.txt");
  const Trajectory est = ReadTrajectory(kitti / "estimates" / GetParam().estimate);
  EvaluationOptions options;
  RpeOptions rpe = EvoProtocol().rpe;
  rpe.delta = GetParam().delta;
  rpe.unit = *ParseRpeUnit(GetParam().unit);
  rpe.pairs = GetParam().all_pairs ? RpePairs::kAll : RpePairs::kConsecutive;
  options.rpe = rpe;
  const SequenceEvaluation e = EvaluateSequence(gt, est, EvoProtocol(), options, GetParam().name);

  const std::vector<Matrix4> g = ToMatrices(gt), p = ToMatrices(est);
  const Pairs pairs = EvoPairs(p, GetParam().delta, GetParam().unit, GetParam().all_pairs, 0.1);
  ASSERT_GT(pairs.size(), 10u);
  const RefRpe ref = EvoRpe(g, p, pairs);
  ExpectMatches(e.rpe.translation_m, ref.trans, 1e-9, GetParam().name + " trans");
  ExpectMatches(e.rpe.rotation_deg, ref.rot, 1e-9, GetParam().name + " rot");
}

INSTANTIATE_TEST_SUITE_P(
    Cases, EvoRpeOnKitti00,
    ::testing::Values(EvoRpeCase{"orb_10m", "00_orbslam2.txt", 10.0, "m", false},
                      EvoRpeCase{"sptam_10m", "00_sptam.txt", 10.0, "m", false},
                      EvoRpeCase{"orb_10m_all", "00_orbslam2.txt", 10.0, "m", true},
                      EvoRpeCase{"sptam_10m_all", "00_sptam.txt", 10.0, "m", true},
                      EvoRpeCase{"orb_1f", "00_orbslam2.txt", 1.0, "f", false},
                      EvoRpeCase{"sptam_1f", "00_sptam.txt", 1.0, "f", false},
                      EvoRpeCase{"orb_1f_all", "00_orbslam2.txt", 1.0, "f", true},
                      EvoRpeCase{"orb_10f", "00_orbslam2.txt", 10.0, "f", false}),
    [](const ::testing::TestParamInfo<EvoRpeCase>& case_info) { return case_info.param.name; });

// ------------------------------------------------------------------- evo_ape

struct RefApe {
  RefStats trans, rot;
};

// evo_ape -a: Umeyama (no scale) of the estimate's positions onto the
// reference's (Eigen::umeyama here), then |p_ref - p_est| and
// so3_log_angle(inv(P_est) P_ref).
RefApe EvoApeSe3(const std::vector<Matrix4>& ref, std::vector<Matrix4> est) {
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(est.size())), dst(3, static_cast<Eigen::Index>(est.size()));
  for (std::size_t i = 0; i < est.size(); ++i) {
    src.col(static_cast<Eigen::Index>(i)) = est[i].topRightCorner<3, 1>();
    dst.col(static_cast<Eigen::Index>(i)) = ref[i].topRightCorner<3, 1>();
  }
  const Matrix4 t = Eigen::umeyama(src, dst, false);
  std::vector<double> tr, rot;
  for (std::size_t i = 0; i < est.size(); ++i) {
    est[i] = t * est[i];
    tr.push_back((ref[i].topRightCorner<3, 1>() - est[i].topRightCorner<3, 1>()).norm());
    rot.push_back(LogAngle((TransposeInverse(est[i]) * ref[i]).topLeftCorner<3, 3>()) * kDeg);
  }
  return {Stats(tr), Stats(rot)};
}

SequenceEvaluation EvoApe(const Trajectory& gt, const Trajectory& est) {
  EvaluationOptions options;
  options.alignment.mode = Alignment::kSe3;
  return EvaluateSequence(gt, est, EvoProtocol(), options);
}

// Published: the APE SE(3) RMSE of evo's KITTI 00 demo files as recorded in
// ../shared/fixtures/README.md ("evo APE (SE3 alignment) RMSE: ORB 1.30345 m,
// S-PTAM 3.73849 m"); the other statistics and the rotation APE against the
// reference.
TEST(EvoApeOnKitti00, Se3AlignedEveryStatistic) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const Trajectory gt = ReadTrajectory(kitti / "poses/00.txt");
  for (const auto& [file, published_rmse] : {std::pair{"00_orbslam2.txt", 1.30345}, std::pair{"00_sptam.txt", 3.73849}}) {
    const Trajectory est = ReadTrajectory(kitti / "estimates" / file);
    const SequenceEvaluation e = EvoApe(gt, est);
    EXPECT_NEAR(e.ape.translation_m.rmse, published_rmse, 0.5e-5) << file;
    EXPECT_DOUBLE_EQ(*e.scores.ate, e.ape.translation_m.rmse);
    const RefApe ref = EvoApeSe3(ToMatrices(gt), ToMatrices(est));
    ExpectMatches(e.ape.translation_m, ref.trans, 1e-9, std::string(file) + " APE trans");
    ExpectMatches(e.ape.rotation_deg, ref.rot, 1e-9, std::string(file) + " APE rot");
  }
}

// Published: evo's doc/performance.md (MichaelGrupp/evo @f62dd37),
// `evo_ape tum fr2_desk_groundtruth.txt fr2_desk_ORB.txt --align` at evo's
// default --t_max_diff 0.01: max 0.024300, mean 0.007492, median 0.007415,
// min 0.000350, rmse 0.008119, sse 0.143305, std 0.003129 (m). The pair count
// is not printed; sse / rmse^2 = 2174.0.
TEST(EvoApeOnTumFr2Desk, Se3AlignedEveryPublishedStatistic) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path tum = testing::FixturesDir() / "tum";
  TrajectoryReadOptions read;
  read.duplicate_stamps = DuplicateStamps::kKeepFirst;
  const Trajectory gt = ReadTrajectory(tum / "fr2_desk_groundtruth.txt", read);
  const Trajectory est = ReadTrajectory(tum / "fr2_desk_ORB.txt", read);
  PairingOptions pairing;
  pairing.max_time_difference_ns = 10'000'000;
  const TrajectoryPair pair = PairTrajectories(gt, est, pairing, "gt", "est");

  // evo's association: for every stamp of the shorter trajectory (the
  // estimate) the nearest stamp of the longer, kept within 0.01 s, computed
  // in double seconds. Not one-to-one in general; here it pairs the same
  // estimate poses with the same GT poses except where two GT stamps are
  // exactly equally far from the estimate stamp (decimal stamps: a tie in
  // integer nanoseconds), which vo-bench gives to the earlier GT pose and
  // evo's double arithmetic decides by rounding.
  std::vector<std::pair<std::size_t, std::size_t>> evo_pairs;
  for (std::size_t e = 0; e < est.size(); ++e) {
    const double t = static_cast<double>(est.t_ns[e]) * 1e-9;
    std::size_t best = 0;
    for (std::size_t g = 1; g < gt.size(); ++g) {
      if (std::abs(static_cast<double>(gt.t_ns[g]) * 1e-9 - t) < std::abs(static_cast<double>(gt.t_ns[best]) * 1e-9 - t)) {
        best = g;
      }
    }
    if (std::abs(static_cast<double>(gt.t_ns[best]) * 1e-9 - t) <= 0.01) evo_pairs.emplace_back(best, e);
  }
  ASSERT_EQ(pair.matched(), evo_pairs.size());
  std::size_t ties = 0;
  for (std::size_t k = 0; k < evo_pairs.size(); ++k) {
    ASSERT_EQ(pair.est.t_ns[k], est.t_ns[evo_pairs[k].second]);
    const std::int64_t evo_gt = gt.t_ns[evo_pairs[k].first];
    if (pair.gt.t_ns[k] == evo_gt) continue;
    ASSERT_EQ(std::llabs(pair.gt.t_ns[k] - pair.est.t_ns[k]), std::llabs(evo_gt - pair.est.t_ns[k])) << k;
    ++ties;
  }

  const SequenceEvaluation e = EvoApe(pair.gt, pair.est);
  const Statistics& s = e.ape.translation_m;
  EXPECT_EQ(s.count, 2174u);
  EXPECT_NEAR(s.max, 0.024300, 0.5e-6);
  EXPECT_NEAR(s.mean, 0.007492, 0.5e-6);
  EXPECT_NEAR(s.median, 0.007415, 0.5e-6);
  EXPECT_NEAR(s.min, 0.000350, 0.5e-6);
  EXPECT_NEAR(s.rmse, 0.008119, 0.5e-6);
  EXPECT_NEAR(s.std, 0.003129, 0.5e-6);
  // sse: 0.1433035 here, 3 units of evo's last printed digit below it. Two
  // estimate stamps lie exactly halfway between two GT stamps; with the
  // second of them paired to the later GT pose instead (as the rounding of
  // the evo version that printed the table did), all seven printed values
  // are reproduced, sse included.
  EXPECT_NEAR(s.sse, 0.143305, 2e-6);
  EXPECT_LE(ties, 2u);  // the double-seconds rule above differs from vo-bench at exact ties only
  std::vector<std::size_t> tie_pairs;
  for (std::size_t k = 0; k < pair.matched(); ++k) {
    const auto gt_it = std::lower_bound(gt.t_ns.begin(), gt.t_ns.end(), pair.gt.t_ns[k]);
    const auto next = gt_it + 1;
    if (next != gt.t_ns.end() && *next - pair.est.t_ns[k] == pair.est.t_ns[k] - *gt_it) tie_pairs.push_back(k);
  }
  ASSERT_EQ(tie_pairs.size(), 2u);
  TrajectoryPair flipped = pair;
  const std::size_t k = tie_pairs[1];
  const auto gt_index = static_cast<std::size_t>(
      std::lower_bound(gt.t_ns.begin(), gt.t_ns.end(), pair.gt.t_ns[k]) - gt.t_ns.begin()) + 1;
  flipped.gt.poses[k] = gt.poses[gt_index];
  const Statistics f = EvoApe(flipped.gt, flipped.est).ape.translation_m;
  EXPECT_NEAR(f.max, 0.024300, 0.5e-6);
  EXPECT_NEAR(f.mean, 0.007492, 0.5e-6);
  EXPECT_NEAR(f.median, 0.007415, 0.5e-6);
  EXPECT_NEAR(f.min, 0.000350, 0.5e-6);
  EXPECT_NEAR(f.rmse, 0.008119, 0.5e-6);
  EXPECT_NEAR(f.sse, 0.143305, 0.5e-6);
  EXPECT_NEAR(f.std, 0.003129, 0.5e-6);

  const RefApe ref = EvoApeSe3(ToMatrices(pair.gt), ToMatrices(pair.est));
  ExpectMatches(e.ape.translation_m, ref.trans, 1e-9, "fr2_desk APE trans");
  ExpectMatches(e.ape.rotation_deg, ref.rot, 1e-9, "fr2_desk APE rot");
}

// ------------------------------------------------------- kitti-odom-eval

// Published (../shared/fixtures/README.md, from kitti-odom-eval's README
// result figures): example_0 with --align 7dof: 09 t_err 2.884 %, r_err 0.249
// deg/100m, ATE 8.387 m; 10: 3.298, 0.305, 6.630. Its RPE (m) and RPE (deg)
// are not published: compared to the replica of compute_RPE below.
struct KittiOdomEvalRef {
  double ate = 0, rpe_m = 0, rpe_deg = 0;
};

KittiOdomEvalRef KittiOdomEval7Dof(const Trajectory& gt_file, const Trajectory& est_file) {
  // Frame keys: the estimate's 13th-column ids; GT by row.
  std::vector<Matrix4> gt_all = ToMatrices(gt_file);
  std::vector<Matrix4> est = ToMatrices(est_file);
  const std::vector<std::int64_t>& ids = est_file.frame_ids;
  const Matrix4 gt0_inv = gt_all[static_cast<std::size_t>(ids.front())].inverse();
  const Matrix4 est0_inv = est.front().inverse();
  std::vector<Matrix4> gt;
  for (std::size_t k = 0; k < est.size(); ++k) {
    gt.push_back(gt0_inv * gt_all[static_cast<std::size_t>(ids[k])]);
    est[k] = est0_inv * est[k];
  }
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(est.size())), dst(3, static_cast<Eigen::Index>(est.size()));
  for (std::size_t k = 0; k < est.size(); ++k) {
    src.col(static_cast<Eigen::Index>(k)) = est[k].topRightCorner<3, 1>();
    dst.col(static_cast<Eigen::Index>(k)) = gt[k].topRightCorner<3, 1>();
  }
  const Matrix4 sim = Eigen::umeyama(src, dst, true);
  const double scale = std::cbrt(sim.topLeftCorner<3, 3>().determinant());
  Matrix4 rigid = Matrix4::Identity();
  rigid.topLeftCorner<3, 3>() = sim.topLeftCorner<3, 3>() / scale;
  rigid.topRightCorner<3, 1>() = sim.topRightCorner<3, 1>();
  double sum_sq = 0;
  for (std::size_t k = 0; k < est.size(); ++k) {
    est[k].topRightCorner<3, 1>() *= scale;
    est[k] = rigid * est[k];
    sum_sq += (gt[k].topRightCorner<3, 1>() - est[k].topRightCorner<3, 1>()).squaredNorm();
  }
  KittiOdomEvalRef ref;
  ref.ate = std::sqrt(sum_sq / static_cast<double>(est.size()));
  std::size_t n = 0;
  for (std::size_t k = 0; k + 1 < est.size(); ++k) {
    if (ids[k + 1] != ids[k] + 1) continue;  // compute_RPE pairs frame keys i and i + 1
    const Matrix4 gt_rel = gt[k].inverse() * gt[k + 1];
    const Matrix4 est_rel = est[k].inverse() * est[k + 1];
    const Matrix4 err = gt_rel.inverse() * est_rel;
    ref.rpe_m += err.topRightCorner<3, 1>().norm();
    ref.rpe_deg += TraceAngle(err.topLeftCorner<3, 3>()) * kDeg;
    ++n;
  }
  ref.rpe_m /= static_cast<double>(n);
  ref.rpe_deg /= static_cast<double>(n);
  return ref;
}

TEST(KittiOdomEvalExample0, SevenDofEveryPrintedNumber) {
  VO_SKIP_WITHOUT_FIXTURES();
  const fs::path kitti = testing::FixturesDir() / "kitti";
  const fs::path dir = kitti / "estimates/kitti-odom-eval_example_0";
  struct Published {
    const char* sequence;
    double t_err, r_err, ate;
  };
  for (const Published& p : {Published{"09", 2.884, 0.249, 8.387}, Published{"10", 3.298, 0.305, 6.630}}) {
    const Trajectory gt = ReadTrajectory(kitti / "poses" / (std::string(p.sequence) + ".txt"));
    const Trajectory est = ReadTrajectory(dir / (std::string(p.sequence) + ".txt"));
    const TrajectoryPair pair = PairTrajectories(gt, est, PairingOptions{}, "gt", "est");
    EvaluationOptions options;
    options.alignment.mode = Alignment::kSim3;
    options.rpe = RpeOptions{};  // 1 frame, consecutive
    const SequenceEvaluation e = EvaluateSequence(pair.gt, pair.est, KittiProtocol(), options, p.sequence);
    EXPECT_NEAR(*e.scores.t_err, p.t_err, 0.5e-3) << p.sequence;
    EXPECT_NEAR(*e.scores.r_err, p.r_err, 0.5e-3) << p.sequence;
    EXPECT_NEAR(*e.scores.ate, p.ate, 0.5e-3) << p.sequence;
    const KittiOdomEvalRef ref = KittiOdomEval7Dof(gt, est);
    EXPECT_NEAR(*e.scores.ate, ref.ate, 1e-9 * ref.ate) << p.sequence;
    // kitti-odom-eval prints the mean of the 1-frame errors as "RPE (m)" and
    // "RPE (deg)".
    EXPECT_NEAR(e.rpe.translation_m.mean, ref.rpe_m, 1e-9 * ref.rpe_m) << p.sequence;
    EXPECT_NEAR(e.rpe.rotation_deg.mean, ref.rpe_deg, 1e-9 * ref.rpe_deg) << p.sequence;
    EXPECT_EQ(e.rpe.pairs(), pair.est.size() - 1);
  }
}

}  // namespace
}  // namespace vo
