#include "metrics/association.h"

#include <cstdlib>
#include <limits>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "util/input_error.h"
#include "metrics/trajectory_io.h"
#include "tests/support/fixtures.h"

namespace vo {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using Stamps = std::vector<std::int64_t>;

std::string ErrorOf(const Stamps& reference, const Stamps& estimate, std::int64_t max_difference) {
  try {
    AssociateByTimestamp(reference, estimate, max_difference);
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

TEST(AssociateByTimestamp, HandMadeLists) {
  // est 90 and 110 are both 10 from ref 100: ref 100 keeps the lower index (90), 110 stays unmatched;
  // ref 0 and 200 have nearest estimates (90, 110) that are taken by ref 100, so they stay unmatched.
  const Association a = AssociateByTimestamp({0, 100, 200, 300}, {90, 110, 305}, 20);
  EXPECT_THAT(a.reference_indices, ElementsAre(1, 3));
  EXPECT_THAT(a.estimate_indices, ElementsAre(0, 2));
  EXPECT_EQ(a.matched(), 2u);
  EXPECT_EQ(a.largest_gap_ns, 10);
  EXPECT_EQ(a.reference_size, 4u);
  EXPECT_EQ(a.estimate_size, 3u);
}

TEST(AssociateByTimestamp, TwoEstimatesCompeteForOneReference) {
  const Association a = AssociateByTimestamp({1000}, {990, 1003}, 50);
  EXPECT_THAT(a.reference_indices, ElementsAre(0));
  EXPECT_THAT(a.estimate_indices, ElementsAre(1));
  EXPECT_EQ(a.largest_gap_ns, 3);
  // The loser is not moved to another reference it is not nearest to.
  const Association b = AssociateByTimestamp({1000, 1100}, {990, 1003}, 200);
  EXPECT_THAT(b.reference_indices, ElementsAre(0));
  EXPECT_THAT(b.estimate_indices, ElementsAre(1));
}

TEST(AssociateByTimestamp, Offset) {
  const Stamps ref = {1000, 2000, 3000};
  const Stamps est = {0, 1000, 2000};
  const Association shifted = AssociateByTimestamp(ref, est, 10, 1000);
  EXPECT_THAT(shifted.reference_indices, ElementsAre(0, 1, 2));
  EXPECT_THAT(shifted.estimate_indices, ElementsAre(0, 1, 2));
  EXPECT_EQ(shifted.largest_gap_ns, 0);
  const Association plain = AssociateByTimestamp(ref, est, 10);
  EXPECT_THAT(plain.reference_indices, ElementsAre(0, 1));
  EXPECT_THAT(plain.estimate_indices, ElementsAre(1, 2));
  const Association back = AssociateByTimestamp(est, ref, 10, -995);
  EXPECT_THAT(back.reference_indices, ElementsAre(0, 1, 2));
  EXPECT_EQ(back.largest_gap_ns, 5);
}

TEST(AssociateByTimestamp, ToleranceEdges) {
  EXPECT_EQ(AssociateByTimestamp({100}, {120}, 20).matched(), 1u);
  EXPECT_EQ(AssociateByTimestamp({100}, {121}, 20).matched(), 0u);
  EXPECT_EQ(AssociateByTimestamp({100}, {80}, 20).matched(), 1u);
  EXPECT_EQ(AssociateByTimestamp({100}, {79}, 20).matched(), 0u);
  EXPECT_EQ(AssociateByTimestamp({100}, {100}, 0).matched(), 1u);
  EXPECT_EQ(AssociateByTimestamp({100}, {101}, 0).matched(), 0u);
  const Association empty = AssociateByTimestamp({}, {1, 2}, 5);
  EXPECT_EQ(empty.matched(), 0u);
  EXPECT_EQ(empty.estimate_size, 2u);
}

TEST(AssociateByTimestamp, NoOverflowNearInt64Limits) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
  const Association a = AssociateByTimestamp({kMin, kMax - 1}, {kMin + 10, kMax - 5}, 3, 4);
  EXPECT_THAT(a.reference_indices, ElementsAre(1));
  EXPECT_THAT(a.estimate_indices, ElementsAre(1));
  EXPECT_EQ(a.largest_gap_ns, 0);
  EXPECT_EQ(AssociateByTimestamp({kMin}, {kMax}, kMax).matched(), 0u);
}

TEST(AssociateByTimestamp, RejectsNonIncreasingInput) {
  EXPECT_THAT(ErrorOf({1, 2, 2}, {1}, 5), HasSubstr("reference timestamp at index 2 is 2 after 2 at index 1; "
                                                    "expected strictly increasing"));
  EXPECT_THAT(ErrorOf({1}, {5, 3}, 5), HasSubstr("estimate timestamp at index 1 is 3 after 5"));
  EXPECT_THAT(ErrorOf({1}, {1}, -1), HasSubstr("expected a non-negative value"));
}

// The definition, evaluated the slow way: nearest with ties to the lower index, mutual, within tolerance.
Association BruteForce(const Stamps& ref, const Stamps& est, std::int64_t max_difference, std::int64_t offset) {
  auto nearest = [](const Stamps& targets, std::int64_t query, std::int64_t shift) {
    std::size_t best = 0;
    for (std::size_t j = 1; j < targets.size(); ++j) {
      if (std::llabs(targets[j] + shift - query) < std::llabs(targets[best] + shift - query)) best = j;
    }
    return best;
  };
  Association a;
  if (ref.empty()) return a;
  for (std::size_t e = 0; e < est.size(); ++e) {
    const std::size_t r = nearest(ref, est[e] + offset, 0);
    if (nearest(est, ref[r], offset) != e) continue;
    const std::int64_t gap = std::llabs(ref[r] - (est[e] + offset));
    if (gap > max_difference) continue;
    a.reference_indices.push_back(r);
    a.estimate_indices.push_back(e);
    a.largest_gap_ns = std::max(a.largest_gap_ns, gap);
  }
  return a;
}

Stamps RandomIncreasing(std::mt19937* rng, std::size_t n, std::int64_t start, std::int64_t max_step) {
  std::uniform_int_distribution<std::int64_t> step(1, max_step);
  Stamps out;
  std::int64_t t = start;
  for (std::size_t i = 0; i < n; ++i) {
    t += step(*rng);
    out.push_back(t);
  }
  return out;
}

TEST(AssociateByTimestamp, MatchesBruteForceOnRandomLists) {
  std::mt19937 rng(12345);
  std::size_t total_matched = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::uniform_int_distribution<std::size_t> size(0, 60);
    // Small integer steps make exact ties frequent, which is where an implementation can go wrong.
    std::uniform_int_distribution<std::int64_t> step(1, 12);
    const Stamps ref = RandomIncreasing(&rng, size(rng), -50, step(rng));
    const Stamps est = RandomIncreasing(&rng, size(rng), -50, step(rng));
    const std::int64_t max_difference = std::uniform_int_distribution<std::int64_t>(0, 8)(rng);
    const std::int64_t offset = std::uniform_int_distribution<std::int64_t>(-20, 20)(rng);
    const Association fast = AssociateByTimestamp(ref, est, max_difference, offset);
    const Association slow = BruteForce(ref, est, max_difference, offset);
    ASSERT_EQ(fast.reference_indices, slow.reference_indices) << "trial " << trial;
    ASSERT_EQ(fast.estimate_indices, slow.estimate_indices) << "trial " << trial;
    ASSERT_EQ(fast.largest_gap_ns, slow.largest_gap_ns) << "trial " << trial;
    total_matched += fast.matched();
  }
  EXPECT_GT(total_matched, 10000u);  // the trials do exercise matching, not just empty results
}

TEST(AssociateByFrameId, EqualIdsPair) {
  const Association a = AssociateByFrameId({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, {2, 3, 5, 11});
  EXPECT_THAT(a.reference_indices, ElementsAre(2, 3, 5));
  EXPECT_THAT(a.estimate_indices, ElementsAre(0, 1, 2));
  EXPECT_EQ(a.largest_gap_ns, 0);
  EXPECT_EQ(a.reference_size, 11u);
  EXPECT_EQ(a.estimate_size, 4u);
  EXPECT_THROW(AssociateByFrameId({0, 2, 1}, {1}), InputError);
  EXPECT_THROW(AssociateByFrameId({0}, {3, 3}), InputError);

  Trajectory plain;
  plain.poses.resize(3);
  EXPECT_THAT(FrameIdsOrRowIndices(plain), ElementsAre(0, 1, 2));
  plain.frame_ids = {4, 7, 9};
  EXPECT_THAT(FrameIdsOrRowIndices(plain), ElementsAre(4, 7, 9));
}

TEST(AssociateByFrameId, KittiOdomEvalThirteenColumnEstimate) {
  VO_SKIP_WITHOUT_FIXTURES();
  const auto dir = vo::testing::FixturesDir() / "kitti";
  const Trajectory gt = ReadTrajectory(dir / "poses/09.txt");
  const Trajectory est = ReadTrajectory(dir / "estimates/kitti-odom-eval_example_0/09.txt");
  const Association a = AssociateByFrameId(FrameIdsOrRowIndices(gt), FrameIdsOrRowIndices(est));
  ASSERT_EQ(a.matched(), 1589u);  // frames 2..1590 of the 1591 GT poses
  EXPECT_EQ(a.reference_indices.front(), 2u);
  EXPECT_EQ(a.reference_indices.back(), 1590u);
}

const TrajectoryReadOptions kKeepFirst{TrajectoryFormat::kAuto, DuplicateStamps::kKeepFirst};

// Expected counts measured with this implementation and cross-checked with an independent Python
// script over the same files (which also reproduces the TUM associate.py greedy count, 2,223 at
// 0.02 s). Mutual nearest is stricter than greedy: 8 ORB stamps whose nearest ground-truth stamp
// prefers another ORB stamp (gaps in the 300 Hz ground truth) are left out. At 0.01 s the result
// equals evo's 2,174.
TEST(AssociateByTimestamp, TumFr2DeskOrbAgainstGroundTruth) {
  VO_SKIP_WITHOUT_FIXTURES();
  const auto dir = vo::testing::FixturesDir() / "tum";
  // The published ground truth repeats one stamp (line 10863); the repeat is dropped.
  const Trajectory gt = ReadTrajectory(dir / "fr2_desk_groundtruth.txt", kKeepFirst);
  ASSERT_EQ(gt.size(), 20956u);
  const Trajectory orb = ReadTrajectory(dir / "fr2_desk_ORB.txt");
  const Association a20 = AssociateByTimestamp(gt.t_ns, orb.t_ns, 20000000);
  EXPECT_EQ(a20.matched(), 2215u);
  EXPECT_LE(a20.largest_gap_ns, 20000000);
  const Association a10 = AssociateByTimestamp(gt.t_ns, orb.t_ns, 10000000);
  EXPECT_EQ(a10.matched(), 2174u);
}

TEST(AssociateByTimestamp, EurocV102NanosecondsAgainstTumSeconds) {
  VO_SKIP_WITHOUT_FIXTURES();
  const auto dir = vo::testing::FixturesDir() / "euroc";
  const Trajectory gt = ReadTrajectory(dir / "V102_groundtruth.csv");
  const Trajectory est = ReadTrajectory(dir / "V102.txt", kKeepFirst);  // 4 repeated stamps dropped
  ASSERT_EQ(gt.size(), 16702u);
  ASSERT_EQ(est.size(), 803u);
  const Association a = AssociateByTimestamp(gt.t_ns, est.t_ns, 10000000);
  EXPECT_EQ(a.matched(), 794u);  // of 803 estimate poses; the Python cross-check agrees
  EXPECT_LE(a.largest_gap_ns, 10000000);
}

}  // namespace
}  // namespace vo
