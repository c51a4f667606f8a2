#include "metrics/drift_attribution.h"

#include <cmath>

#include <gtest/gtest.h>

#include "metrics/synthetic_drive.h"
#include "util/input_error.h"

namespace vo {
namespace {

// ~540 m with turns, stops and reversals: segments of 100..500 m exist.
Trajectory Drive() { return RandomDrive(600, 7); }

double Share(const DriftAttribution& a, DriftPart part) {
  EXPECT_TRUE(a.share(part).has_value()) << ToString(part);
  return a.share(part).value_or(std::nan(""));
}

// Every relative pose of the truth with its translation turned by `yaw`
// about the camera's y axis: the same step lengths and rotations, another
// direction of travel.
Trajectory WithHeadingError(const Trajectory& truth, double yaw) {
  std::vector<Rigid3d> steps = RelativePoses(truth);
  for (Rigid3d& s : steps) s.translation = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()) * s.translation;
  Trajectory est = ChainRelativePoses(steps);
  est.frame_ids = truth.frame_ids;
  return est;
}

TEST(DriftAttribution, ShapleyOfAnAdditiveErrorIsEachPartsOwnTerm) {
  // v(S) = sum of a_k over the parts not corrected: each part's contribution
  // is its own a_k, whatever the order.
  const double a[3] = {3.0, 1.5, 0.5};
  std::array<std::optional<double>, kDriftSubsets> v;
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    double e = 0;
    for (unsigned k = 0; k < 3; ++k) e += (s & (1u << k)) ? 0.0 : a[k];
    v[s] = e;
  }
  const DriftAttribution d = AttributeDrift(v);
  for (unsigned k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(*d.contributions[k], a[k]);
  EXPECT_DOUBLE_EQ(*d.shares[0], 0.6);
  EXPECT_DOUBLE_EQ(*d.shares[1], 0.3);
  EXPECT_DOUBLE_EQ(*d.shares[2], 0.1);
}

TEST(DriftAttribution, InteractionsAreSplitAndTheContributionsAddUp) {
  // Only correcting both rotation and scale removes the error (a pure
  // interaction): the two share it equally and heading gets nothing.
  std::array<std::optional<double>, kDriftSubsets> v;
  for (unsigned s = 0; s < kDriftSubsets; ++s) {
    const unsigned rs = PartBit(DriftPart::kRotation) | PartBit(DriftPart::kScale);
    v[s] = (s & rs) == rs ? 0.0 : 2.0;
  }
  const DriftAttribution d = AttributeDrift(v);
  EXPECT_DOUBLE_EQ(*d.share(DriftPart::kRotation), 0.5);
  EXPECT_DOUBLE_EQ(*d.share(DriftPart::kScale), 0.5);
  EXPECT_DOUBLE_EQ(*d.share(DriftPart::kHeading), 0.0);
  // Undefined anywhere: nothing is attributed.
  v[3] = std::nullopt;
  const DriftAttribution undefined = AttributeDrift(v);
  EXPECT_FALSE(undefined.contributions[0].has_value());
  EXPECT_FALSE(undefined.shares[0].has_value());
  EXPECT_DOUBLE_EQ(*undefined.total(), 2.0);
}

TEST(DriftAttribution, RecomposingWithEveryGroundTruthPartGivesTheGroundTruth) {
  const Trajectory gt = Drive();
  const Trajectory est = NoisyEstimate(gt, 3, {0.05, 0.004, 1.1, 0.001});
  const Trajectory back = RecomposeEstimate(gt, est, kAllDriftParts);
  ASSERT_EQ(back.size(), gt.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    EXPECT_LT((back.poses[i].translation - gt.poses[i].translation).norm(), 1e-9) << i;
    EXPECT_LT((back.poses[i].rotation - gt.poses[i].rotation).norm(), 1e-12) << i;
  }
  // Nothing from GT: the estimate re-chained.
  const Trajectory same = RecomposeEstimate(gt, est, 0);
  EXPECT_LT((same.poses.back().translation - est.poses.back().translation).norm(), 1e-9);
}

TEST(DriftAttribution, AnEstimateStartingElsewhereWithAPrintedRotationStillRecomposesToTheTruth) {
  // Estimate files start anywhere, their rotations orthonormal only to the
  // printed digits; the all-GT recomposition must still score 0.
  const Trajectory gt = Drive();
  Trajectory est = NoisyEstimate(gt, 3, {0.05, 0.004, 1.1, 0.0});
  Rigid3d offset;
  offset.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1.0, 0.1).normalized()).toRotationMatrix();
  offset.rotation(0, 1) += 3e-7;  // a 6-digit print
  offset.translation = Eigen::Vector3d(120.0, -3.0, 4500.0);
  for (Rigid3d& p : est.poses) p = offset * p;
  const SequenceDriftAttribution a = AttributeSequenceDrift(gt, est, ZeroVoProtocol(), Alignment::kNone);
  EXPECT_LT(*a.subsets[kAllDriftParts].ate, 1e-9);
  EXPECT_LT(*a.subsets[kAllDriftParts].t_err, 1e-9);
}

TEST(DriftAttribution, RecomposedPartsComeFromTheGroundTruth) {
  const Trajectory gt = Drive();
  const Trajectory est = NoisyEstimate(gt, 5, {0.05, 0.004, 1.2, 0.0});
  const std::vector<Rigid3d> g = RelativePoses(gt);
  for (const DriftPart part : {DriftPart::kRotation, DriftPart::kScale, DriftPart::kHeading}) {
    const std::vector<Rigid3d> e = RelativePoses(est);
    const std::vector<Rigid3d> r = RelativePoses(RecomposeEstimate(gt, est, PartBit(part)));
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double gl = g[i].translation.norm(), el = e[i].translation.norm(), rl = r[i].translation.norm();
      switch (part) {
        case DriftPart::kRotation:
          EXPECT_LT((r[i].rotation - g[i].rotation).norm(), 1e-9);
          EXPECT_LT((r[i].translation - e[i].translation).norm(), 1e-9);
          break;
        case DriftPart::kScale:
          EXPECT_LT((r[i].rotation - e[i].rotation).norm(), 1e-9);
          if (el > 0) {
            EXPECT_NEAR(rl, gl, 1e-9);
            EXPECT_LT((r[i].translation / rl - e[i].translation / el).norm(), 1e-9);
          }
          break;
        case DriftPart::kHeading:
          EXPECT_NEAR(rl, el, 1e-9);
          if (gl > 0 && rl > 0) {
            EXPECT_LT((r[i].translation / rl - g[i].translation / gl).norm(), 1e-9);
          }
          break;
      }
    }
  }
}

TEST(DriftAttribution, OnlyRotationNoiseIsAttributedToRotation) {
  const Trajectory gt = Drive();
  EstimateNoise noise;
  noise.translation_sigma_m = 0;
  noise.rotation_sigma_rad = 0.003;
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 11, noise), ZeroVoProtocol(), Alignment::kNone);
  ASSERT_GT(*a.ate.total(), 1.0);  // metres of drift to attribute
  EXPECT_GE(Share(a.ate, DriftPart::kRotation), 0.95);
  EXPECT_GE(Share(a.t_err, DriftPart::kRotation), 0.95);
  // With a little translation noise too (1 cm per step), rotation still dominates.
  noise.translation_sigma_m = 0.01;
  const SequenceDriftAttribution mixed =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 11, noise), ZeroVoProtocol(), Alignment::kNone);
  EXPECT_GE(Share(mixed.ate, DriftPart::kRotation), 0.95);
}

TEST(DriftAttribution, AnInitialOffsetScoredAsReadIsNoPartsDoing) {
  // evo scores poses as read: an estimate that is GT moved by a constant
  // 2 m has an ATE of 2 m but no drift. Recomposed from the estimate's first
  // pose every recomposition is the estimate itself: nothing to attribute.
  const Trajectory gt = Drive();
  Trajectory offset = gt;
  const Rigid3d shift(Eigen::Matrix3d::Identity(), Eigen::Vector3d(2.0, 0.0, 0.0));
  for (Rigid3d& p : offset.poses) p = shift * p;
  const SequenceDriftAttribution none = AttributeSequenceDrift(gt, offset, EvoProtocol(), Alignment::kNone);
  EXPECT_NEAR(*none.ate.total(), 2.0, 1e-9);
  EXPECT_NEAR(*none.subsets[kAllDriftParts].ate, 2.0, 1e-9);
  for (std::size_t k = 0; k < kDriftParts; ++k) EXPECT_FALSE(none.ate.shares[k].has_value());
  // Rotation noise on top: the drift is attributed to rotation, the offset
  // stays in the all-GT recomposition's error.
  EstimateNoise noise;
  noise.translation_sigma_m = 0;
  noise.rotation_sigma_rad = 0.003;
  Trajectory noisy = NoisyEstimate(gt, 11, noise);
  for (Rigid3d& p : noisy.poses) p = shift * p;
  const SequenceDriftAttribution a = AttributeSequenceDrift(gt, noisy, EvoProtocol(), Alignment::kNone);
  EXPECT_NEAR(*a.subsets[kAllDriftParts].ate, 2.0, 1e-9);
  EXPECT_GE(Share(a.ate, DriftPart::kRotation), 0.95);
  // Re-based (zerovo) the offset is gone before scoring: the same noise
  // without the shift gives the same attribution.
  const SequenceDriftAttribution rebased = AttributeSequenceDrift(gt, noisy, ZeroVoProtocol(), Alignment::kNone);
  const SequenceDriftAttribution unshifted =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 11, noise), ZeroVoProtocol(), Alignment::kNone);
  EXPECT_NEAR(*rebased.ate.total(), *unshifted.ate.total(), 1e-9);
  EXPECT_NEAR(*rebased.subsets[kAllDriftParts].ate, 0.0, 1e-9);
}

TEST(DriftAttribution, OnlyScaleBiasIsAttributedToScale) {
  const Trajectory gt = Drive();
  EstimateNoise noise;
  noise.translation_sigma_m = 0;
  noise.rotation_sigma_rad = 0;
  noise.scale = 0.9;
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 2, noise), ZeroVoProtocol(), Alignment::kNone);
  ASSERT_GT(*a.ate.total(), 1.0);
  EXPECT_GE(Share(a.ate, DriftPart::kScale), 0.95);
  EXPECT_GE(Share(a.t_err, DriftPart::kScale), 0.95);
  // With GT step lengths the estimate is exact; with GT rotations or
  // headings it keeps all of its error.
  EXPECT_NEAR(*a.subsets[PartBit(DriftPart::kScale)].t_err, 0.0, 1e-9);
  EXPECT_NEAR(*a.subsets[PartBit(DriftPart::kRotation)].ate, *a.ate.total(), 1e-9);
  EXPECT_NEAR(*a.subsets[PartBit(DriftPart::kHeading)].ate, *a.ate.total(), 1e-9);
}

TEST(DriftAttribution, OnlyHeadingErrorIsAttributedToHeading) {
  const Trajectory gt = Drive();
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(gt, WithHeadingError(gt, 0.02), KittiProtocol(), Alignment::kNone);
  ASSERT_GT(*a.ate.total(), 1.0);
  EXPECT_GE(Share(a.ate, DriftPart::kHeading), 0.95);
  EXPECT_GE(Share(a.t_err, DriftPart::kHeading), 0.95);
}

TEST(DriftAttribution, MixedErrorsSumToTheTotal) {
  const Trajectory gt = Drive();
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 9, {0.03, 0.002, 1.05, 0.0005}), ZeroVoProtocol(), Alignment::kNone);
  for (const DriftAttribution* d : {&a.ate, &a.t_err}) {
    double sum = 0, share_sum = 0;
    for (std::size_t k = 0; k < kDriftParts; ++k) {
      sum += *d->contributions[k];
      share_sum += *d->shares[k];
    }
    EXPECT_NEAR(sum, *d->errors[0] - *d->errors[kAllDriftParts], 1e-9);
    EXPECT_NEAR(share_sum, 1.0, 1e-12);
    EXPECT_LT(*d->errors[kAllDriftParts], 1e-6);  // GT re-chained
  }
  // v({}) is the estimate's own score.
  const SequenceEvaluation own = EvaluateSequence(gt, NoisyEstimate(gt, 9, {0.03, 0.002, 1.05, 0.0005}),
                                                  ZeroVoProtocol(), Alignment::kNone);
  EXPECT_EQ(*a.ate.total(), *own.scores.ate);
  EXPECT_EQ(*a.t_err.total(), *own.scores.t_err);
}

TEST(DriftAttribution, PerFrameScaleLeavesNothingToScale) {
  // Per-frame scale gives every step the GT length: correcting lengths as
  // well changes nothing, so scale gets no share.
  const Trajectory gt = Drive();
  const SequenceDriftAttribution a = AttributeSequenceDrift(gt, NoisyEstimate(gt, 4, {0.03, 0.003, 0.5, 0.0}),
                                                            ZeroVoProtocol(), Alignment::kPerFrameScale);
  EXPECT_NEAR(*a.ate.contributions[static_cast<std::size_t>(DriftPart::kScale)], 0.0, 1e-9);
  EXPECT_NEAR(*a.t_err.contributions[static_cast<std::size_t>(DriftPart::kScale)], 0.0, 1e-9);
}

TEST(DriftAttribution, AnExactEstimateHasNothingToAttribute) {
  const Trajectory gt = Drive();
  const SequenceDriftAttribution a = AttributeSequenceDrift(gt, gt, ZeroVoProtocol(), Alignment::kNone);
  EXPECT_LT(*a.ate.total(), 1e-9);
  for (std::size_t k = 0; k < kDriftParts; ++k) EXPECT_FALSE(a.ate.shares[k].has_value());
}

TEST(DriftAttribution, AShortSequenceHasNoTerrToAttribute) {
  const Trajectory gt = StraightDrive(50, 1.0);  // 49 m: no segment
  EstimateNoise noise;
  noise.scale = 1.2;
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 1, noise), ZeroVoProtocol(), Alignment::kNone);
  EXPECT_FALSE(a.t_err.total().has_value());
  EXPECT_FALSE(a.t_err.shares[0].has_value());
  EXPECT_TRUE(a.ate.total().has_value());
}

TEST(DriftAttribution, DatasetFollowsTheProtocolsAggregation) {
  const Trajectory long_gt = Drive();
  const Trajectory short_gt = RandomDrive(200, 3);  // ~180 m: fewer segments
  EstimateNoise rotation_only{0.0, 0.003, 1.0, 0.0};
  EstimateNoise scale_only{0.0, 0.0, 1.1, 0.0};
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(long_gt, NoisyEstimate(long_gt, 1, rotation_only), ZeroVoProtocol(), Alignment::kNone);
  const SequenceDriftAttribution b =
      AttributeSequenceDrift(short_gt, NoisyEstimate(short_gt, 1, scale_only), ZeroVoProtocol(), Alignment::kNone);
  ASSERT_GT(a.subsets[0].segments, b.subsets[0].segments);
  ASSERT_GT(b.subsets[0].segments, 0u);

  // Per-sequence means: the Shapley value is linear, so the dataset's
  // contributions are the means of the sequences'.
  const DatasetDriftAttribution z = AttributeDatasetDrift({&a, &b}, ZeroVoProtocol());
  for (std::size_t k = 0; k < kDriftParts; ++k) {
    EXPECT_NEAR(*z.ate.contributions[k], (*a.ate.contributions[k] + *b.ate.contributions[k]) / 2, 1e-12);
    EXPECT_NEAR(*z.t_err.contributions[k], (*a.t_err.contributions[k] + *b.t_err.contributions[k]) / 2, 1e-12);
  }
  // Pooled segments: weighted by segment counts.
  const DatasetDriftAttribution k = AttributeDatasetDrift({&a, &b}, KittiProtocol());
  const double na = static_cast<double>(a.subsets[0].segments), nb = static_cast<double>(b.subsets[0].segments);
  EXPECT_NEAR(*k.t_err.total(), (na * *a.t_err.total() + nb * *b.t_err.total()) / (na + nb), 1e-12);
  EXPECT_NEAR(*k.ate.total(), *z.ate.total(), 1e-12);  // ATE is a mean over sequences in both
  EXPECT_EQ(k.subsets[0].segments, a.subsets[0].segments + b.subsets[0].segments);
}

TEST(DriftAttribution, JsonRoundTripAndBadJsonNamed) {
  const Trajectory gt = Drive();
  const SequenceDriftAttribution a =
      AttributeSequenceDrift(gt, NoisyEstimate(gt, 9, {0.03, 0.002, 1.05, 0.0005}), ZeroVoProtocol(), Alignment::kNone);
  const nlohmann::json j = ToJson(a);
  EXPECT_EQ(j["ate"]["shares"].size(), 3u);
  EXPECT_TRUE(j["subsets"].contains("rotation+scale+heading"));
  const SequenceDriftAttribution back = SequenceDriftAttributionFromJson(nlohmann::json::parse(j.dump()), "x");
  EXPECT_EQ(back.subsets, a.subsets);
  EXPECT_EQ(*back.ate.shares[1], *a.ate.shares[1]);

  nlohmann::json bad = j;
  bad["subsets"]["scale"]["ate"] = "many";
  try {
    SequenceDriftAttributionFromJson(bad, "store row 3");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("store row 3: subsets.scale"), std::string::npos) << e.what();
  }
  bad = j;
  bad["subsets"].erase("heading");
  EXPECT_THROW(SequenceDriftAttributionFromJson(bad, "x"), InputError);
  EXPECT_THROW(SequenceDriftAttributionFromJson(nlohmann::json::array(), "x"), InputError);
}

TEST(DriftAttribution, SubsetNames) {
  EXPECT_EQ(SubsetName(0), "none");
  EXPECT_EQ(SubsetName(PartBit(DriftPart::kHeading)), "heading");
  EXPECT_EQ(SubsetName(kAllDriftParts), "rotation+scale+heading");
}

}  // namespace
}  // namespace vo
